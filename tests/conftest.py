"""Test-wide settings and fixtures.

Hypothesis draws fixed examples on CI, fresh ones elsewhere: CI runs with ``CI=true``; there a
property test must give the same verdict on every run, so the examples are derived from the
test itself (``derandomize``). Local runs keep exploring new examples (and hypothesis's
database replays any failure found).

:func:`tiny_monte_carlo` runs one small Monte Carlo batch through the evaluation command, for
the tests that compare its serial, multi-process and Ray forms.
"""

import json
import os

import pytest
from hypothesis import settings

settings.register_profile("ci", derandomize=True, deadline=None)
if os.environ.get("CI"):
    settings.load_profile("ci")


WALL_CLOCK = "median_control_step_us"
"""The one key of a Monte Carlo run that may differ between two runs (wall-clock time)."""
# 3 scenarios x 2 controllers, 4 s each: the mounting and some carrying (S2) in every run.
TINY_MONTE_CARLO = ["--monte-carlo", "3", "--seed-start", "4", "--time-limit", "4", "--quiet"]
TINY_MONTE_CARLO += ["--controller", "hqp", "--controller", "weighted_qp"]


@pytest.fixture
def tiny_monte_carlo(tmp_path):
    """``run(name, *options)``: the tiny batch into ``tmp_path/name``, with the options.

    Returns its report without the wall-clock step times (each checked > 0) and its table.
    """
    from baselines.evaluate import main

    def run(name: str, *options: str) -> tuple[dict, str]:
        out = tmp_path / name
        assert main([*TINY_MONTE_CARLO, *options, "--out", str(out)]) == 0
        report = json.loads((out / "monte_carlo.json").read_text())
        for entry in report["controllers"].values():
            for record in entry["runs"]:
                assert record.pop(WALL_CLOCK) > 0
        return report, (out / "monte_carlo.md").read_text()

    return run
