"""One evaluation run: a scenario, a controller, optionally the planner's waypoints.

:func:`execute` runs the mission with the controller wrapped in a
:class:`~baselines.timing.TimedController` and computes its metrics; :func:`write_run` writes
``metrics.json`` and the figures to the run's folder. ``execute(spec, on_period=callback)``
hands ``callback`` to :func:`~hqp_env.sim.mission.run_mission`, which calls it with the simulation
after every period (how ``--video`` draws a run, :mod:`baselines.video`).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from baselines.figures import save_figures
from baselines.metrics import mission_metrics
from baselines.registry import make_controller
from baselines.timing import TimedController
from hqp_env.planning import plan_waypoints
from hqp_env.scenarios import Scenario
from hqp_env.sim.mission import MissionLog, run_mission
from hqp_env.sim.simulation import TransportSimulation

__all__ = [
    "GOAL_HEADING_TOLERANCE",
    "SETTLE_TIME",
    "RunResult",
    "RunSpec",
    "execute",
    "write_run",
]

GOAL_HEADING_TOLERANCE = math.radians(0.5)
"""Heading error [rad] at which the evaluation counts a goal as reached. *Ours*: 0.5°, tighter
than the mission runner's 2°."""
SETTLE_TIME = 2.0
"""How long [s] a run keeps tracking the last goal once it is reached. *Ours*: the final
errors (``final_heading_error_deg``, ``final_position_error_m``) are measured at the end of
this hold, as the controller's steady state, not at the instant the tolerance is met."""


@dataclass(frozen=True)
class RunSpec:
    """What to run.

    Attributes:
        scenario: the mission.
        controller: a name of :data:`~baselines.registry.CONTROLLER_NAMES`.
        planner: whether the navigation tracks the planner's waypoints before each goal.
    """

    scenario: Scenario
    controller: str
    planner: bool = False

    @property
    def name(self) -> str:
        """The run's folder name: ``<scenario>_<controller>[_planner]``."""
        return f"{self.scenario.name}_{self.controller}" + ("_planner" if self.planner else "")


@dataclass(frozen=True)
class RunResult:
    """A finished run: its spec, log and metrics (see :mod:`baselines.metrics`)."""

    spec: RunSpec
    log: MissionLog
    metrics: dict[str, Any]


def execute(
    spec: RunSpec,
    *,
    dt: float = 0.05,
    on_period: Callable[[TransportSimulation], None] | None = None,
) -> RunResult:
    """Run the mission of ``spec`` and compute its metrics.

    Args:
        spec: what to run.
        dt: control period [s].
        on_period: called with the simulation after every period
            (:func:`~hqp_env.sim.mission.run_mission`); ``None`` by default.

    Raises:
        ValueError: for an unknown controller name, or with ``planner`` on when a leg has no
            path (:func:`~hqp_env.planning.plan_waypoints`).
    """
    timed = TimedController(make_controller(spec.controller, spec.scenario))
    waypoints = plan_waypoints(spec.scenario) if spec.planner else None
    log = run_mission(
        spec.scenario,
        dt=dt,
        controller=timed,
        waypoints=waypoints,
        heading_tolerance=GOAL_HEADING_TOLERANCE,
        settle_time=SETTLE_TIME,
        on_period=on_period,
    )
    return RunResult(spec, log, mission_metrics(log, spec.scenario, timed.median_us))


def write_run(result: RunResult, out_dir: Path, *, figures: bool = True) -> Path:
    """Write ``metrics.json`` (and the figures) to ``out_dir / result.spec.name``.

    Returns:
        The run's folder.
    """
    folder = Path(out_dir) / result.spec.name
    folder.mkdir(parents=True, exist_ok=True)
    record = {
        "scenario": result.spec.scenario.name,
        "controller": result.spec.controller,
        "planner": result.spec.planner,
        **result.metrics,
    }
    (folder / "metrics.json").write_text(json.dumps(record, indent=2) + "\n", encoding="utf-8")
    if figures:
        save_figures(result.log, result.spec.scenario, folder, title=result.spec.name)
    return folder
