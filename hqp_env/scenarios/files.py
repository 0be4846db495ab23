"""Scenario files: YAML (``.yaml``, ``.yml``) or JSON (``.json``), chosen by the suffix."""

from __future__ import annotations

import json
import os
from pathlib import Path

import yaml

from hqp_env.scenarios.scenario import Scenario

__all__ = ["SUFFIXES", "load_scenario", "parse_scenario", "save_scenario"]

SUFFIXES = {".yaml": "yaml", ".yml": "yaml", ".json": "json"}
"""File suffix to format."""


def _file_format(path: Path) -> str:
    suffix = path.suffix.lower()
    if suffix not in SUFFIXES:
        raise ValueError(
            f"scenario file {str(path)!r} has the suffix {suffix or '(none)'!r}; name it "
            f"{', '.join(SUFFIXES)} to choose YAML or JSON"
        )
    return SUFFIXES[suffix]


def parse_scenario(text: str, file_format: str, name: str, source: str) -> Scenario:
    """A scenario from the text of a file.

    Args:
        text: the file's contents.
        file_format: ``"yaml"`` or ``"json"``.
        name: the scenario's name if the text gives none.
        source: where the text comes from, prefixed to every message.
    """
    try:
        data = yaml.safe_load(text) if file_format == "yaml" else json.loads(text)
    except (yaml.YAMLError, json.JSONDecodeError) as error:
        raise ValueError(f"{source} is not valid {file_format.upper()}: {error}") from error
    try:
        return Scenario.from_dict(data, name=name)
    except ValueError as error:
        raise ValueError(f"{source}: {error}") from error


def load_scenario(path: str | os.PathLike[str]) -> Scenario:
    """Read and validate a scenario file; its name defaults to the file's stem.

    Raises:
        ValueError: for a suffix other than .yaml, .yml or .json, a missing file, a file that
            does not parse, or an invalid scenario (the message names the file and the key).
    """
    path = Path(path)
    file_format = _file_format(path)
    if not path.is_file():
        raise ValueError(f"scenario file {str(path)!r} does not exist")
    return parse_scenario(path.read_text(encoding="utf-8"), file_format, path.stem, str(path))


def save_scenario(scenario: Scenario, path: str | os.PathLike[str]) -> None:
    """Write a scenario to a YAML or JSON file (by the suffix); loading it gives it back.

    Raises:
        ValueError: for a suffix other than .yaml, .yml or .json, or if ``scenario`` is not a
            :class:`Scenario`.
    """
    path = Path(path)
    file_format = _file_format(path)
    if not isinstance(scenario, Scenario):
        raise ValueError(f"save_scenario needs a Scenario, got {type(scenario).__name__}")
    data = scenario.to_dict()
    if file_format == "yaml":
        text = yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=100)
    else:
        text = json.dumps(data, indent=2) + "\n"
    path.write_text(text, encoding="utf-8")
