"""The built-in scenarios, shipped as YAML files in ``hqp_env/scenarios/data/``.

- ``sim1``: the paper's Simulation I. Four robots, 2 m square, payload mounted from the start,
  from formation pose (0, 0, 0) to (5, 3, 0), no obstacles.
- ``sim2``: Simulation II. Six robots in the pentagon of Fig. 9 (five on a regular pentagon of
  circumradius 1.5 m, one at its centre, heading weights on the two front vertices), starting
  in S1 from a perturbed formation at (0, 0, 0), goal (12, 0, -π/2), a round obstacle, a
  square and a square rotated by 45° on alternate sides of the straight path.
- ``experiment``: the paper's experiment. Four robots, 2 m square, 20 kg payload, start in S1
  near (2.5, -2.0, 0), goals (12, -4, π/2) and back to (2.5, -2.0, 0), two round obstacles
  beside the path, localisation noise 0.034 m.
- ``u_trap``: four robots, 2 m square, payload mounted, a U-shaped obstacle across the straight
  path with its opening towards the team and the goal (12, 0, 0) behind it. A purely reactive
  controller is trapped in it (the paper's conclusion); a planner is needed.

Obstacle sizes and positions are *ours* (the paper gives none). In sim1, sim2 and experiment
the straight centroid path (start centroid, goal 1, goal 2, ...) keeps from every obstacle the
clearance the rigid team and its payload plate need,
max(R + 0.8 m, √2 (R + payload margin)) with R the team radius
(:func:`~hqp_env.scenarios.geometry.passing_clearance`), and every obstacle lies within the
3 m sensing range of that path: a reactive controller can pass them without leaving it. The
built-ins set that 3 m range explicitly (the default, derived from the team, would be 3.42 m
for the square and 3.55 m for the pentagon).

``experiment`` raises the S1/S2 switch thresholds (``carry_threshold`` 0.15 m,
``reform_threshold`` 0.35 m, *ours*): with 0.034 m of noise on every position the observed
||d - d*|| of a perfect square has median 0.11 m, so the default 0.02 m is never met.
"""

from __future__ import annotations

import os
from importlib import resources
from pathlib import Path

from hqp_env.scenarios.files import load_scenario, parse_scenario
from hqp_env.scenarios.generator import random_scenario
from hqp_env.scenarios.scenario import Scenario

__all__ = ["BUILTIN_NAMES", "builtin_scenario", "resolve_scenario"]

BUILTIN_NAMES = ("sim1", "sim2", "experiment", "u_trap")
"""Names accepted by :func:`builtin_scenario`."""


def builtin_scenario(name: str) -> Scenario:
    """A built-in scenario by name (one of :data:`BUILTIN_NAMES`).

    Raises:
        ValueError: for an unknown name; the message lists the built-ins.
    """
    if name not in BUILTIN_NAMES:
        raise ValueError(
            f"unknown built-in scenario {name!r}; built-ins: {', '.join(BUILTIN_NAMES)}"
        )
    text = resources.files("hqp_env.scenarios").joinpath("data", f"{name}.yaml").read_text("utf-8")
    return parse_scenario(text, "yaml", name, f"built-in scenario {name!r}")


def resolve_scenario(spec: str | os.PathLike[str] | Scenario) -> Scenario:
    """A scenario from a built-in name, ``"random"``, a file path or a scenario.

    Args:
        spec: one of :data:`BUILTIN_NAMES`; ``"random"`` for ``random_scenario(seed=0)``; the
            path (str or Path) of an existing .yaml, .yml or .json file; or a
            :class:`Scenario`, returned as it is.

    Raises:
        ValueError: for anything else; the message lists the accepted forms.
    """
    if isinstance(spec, Scenario):
        return spec
    if isinstance(spec, str) and spec in BUILTIN_NAMES:
        return builtin_scenario(spec)
    if isinstance(spec, str) and spec == "random":
        return random_scenario(seed=0)
    if isinstance(spec, (str, os.PathLike)) and Path(spec).is_file():
        return load_scenario(spec)
    raise ValueError(
        f"cannot resolve the scenario {spec!r}: give a built-in name "
        f"({', '.join(BUILTIN_NAMES)}), 'random', the path of an existing .yaml, .yml or "
        ".json file, or a Scenario"
    )
