"""The mission runner: the controller drives the physical world through a scenario.

The loop of :class:`~hqp_env.sim.simulation.TransportSimulation` (S1 without the payload,
mounting at the switch, S2 over the goals, each optionally preceded by a planner's
waypoints), run until the last goal is reached or for the scenario's duration. Everything a
period shows is recorded in a :class:`MissionLog` of arrays, which evaluation and plots read.
Nothing nondeterministic (no wall-clock time) goes into it: two runs of the same scenario give
identical logs.

``run_mission(..., on_period=callback)`` calls ``callback(simulation)`` after every period,
once the period is recorded: to draw the simulation (``baselines.evaluate --video``) or watch it
without changing the run (it must not step the simulation). By default nothing is called.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, fields

import numpy as np
from numpy.typing import ArrayLike

from hqp_env.control.controller import Stage
from hqp_env.control.team import TeamController
from hqp_env.scenarios import Scenario
from hqp_env.sim.simulation import PeriodRecord, TransportSimulation

__all__ = ["MissionLog", "run_mission"]


@dataclass(frozen=True)
class MissionLog:
    """Time series of a mission, one row per control period (T rows, n robots, m edges).

    Attributes:
        times: time at the start of each period [s], (T,).
        stages: 1 for S1 (forming), 2 for S2 (carrying), (T,).
        goal_index: index of the goal being tracked, (T,).
        commands: (v, ω) sent [m/s, rad/s], (T, n, 2).
        poses: robot centre poses after the period [m, m, rad], (T, n, 3).
        velocities: robot centre velocities after the period [m/s, m/s, rad/s], (T, n, 3).
        payload_poses: payload pose after the period, NaN before mounting, (T, 3).
        pin_forces: pin force per robot [N], NaN before mounting, (T, n).
        lateral_slip: lateral velocity of each robot centre [m/s], (T, n).
        wheel_slip: longitudinal slip speed of each wheel, (left, right) [m/s], (T, n, 2):
            rim speed minus the ground speed of its contact point (``Readout.wheel_slip``).
        wheel_speeds_commanded: (ω_l, ω_r) asked for [rad/s], (T, n, 2).
        wheel_speeds_achieved: (ω_l, ω_r) applied by the wheels [rad/s], (T, n, 2).
        contacts: robot-obstacle, payload-obstacle and robot-robot contact counts, (T, 3).
        formation_errors: d - d* of every pair of true offset points after the period [m],
            (T, m), edges as in ``edges``.
        navigation_errors: true (p_c - p_t, wrap(ψ - ψ_t)) after the period, for the
            period's target t (a goal or a waypoint before it), (T, 3).
        targets: the formation pose tracked during the period, (T, 3).
        nearest_obstacle: smallest signed distance [m] of a sensed obstacle to an offset point,
            from the noisy poses the controller saw (inf when nothing was in range), (T,).
        solver_iterations: piqp iterations of the step (0 for a controller without an HQP),
            (T,).
        fallbacks: steps where the solver failed and the zero command was sent, (T,).
        edges: the formation edges (i, j) of ``formation_errors``, (m, 2).
        goals: the scenario's goals, (k, 3).
        goal_times: time each goal was reached [s], NaN if it was not, (k,).
        mount_time: time the payload was mounted [s] (0 if mounted from the start, NaN if
            never).
        payload_size: the plate's (length, width) [m], centred on its pose (NaN if never
            mounted), (2,).
        dt: control period [s].
    """

    times: np.ndarray
    stages: np.ndarray
    goal_index: np.ndarray
    commands: np.ndarray
    poses: np.ndarray
    velocities: np.ndarray
    payload_poses: np.ndarray
    pin_forces: np.ndarray
    lateral_slip: np.ndarray
    wheel_slip: np.ndarray
    wheel_speeds_commanded: np.ndarray
    wheel_speeds_achieved: np.ndarray
    contacts: np.ndarray
    formation_errors: np.ndarray
    navigation_errors: np.ndarray
    targets: np.ndarray
    nearest_obstacle: np.ndarray
    solver_iterations: np.ndarray
    fallbacks: np.ndarray
    edges: np.ndarray
    goals: np.ndarray
    goal_times: np.ndarray
    mount_time: float
    payload_size: np.ndarray
    dt: float

    @property
    def reached_all_goals(self) -> bool:
        """Whether every goal was reached."""
        return bool(np.isfinite(self.goal_times).all())

    @property
    def collision_steps(self) -> int:
        """Periods in which a robot or the payload touched an obstacle."""
        return int(np.count_nonzero(self.contacts[:, :2].sum(axis=1)))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, MissionLog):
            return NotImplemented
        return all(
            np.array_equal(getattr(self, f.name), getattr(other, f.name), equal_nan=True)
            for f in fields(self)
        )

    __hash__ = None  # type: ignore[assignment]


def run_mission(
    scenario: Scenario,
    *,
    dt: float = 0.05,
    position_tolerance: float = 0.05,
    heading_tolerance: float = math.radians(2.0),
    controller: TeamController | None = None,
    waypoints: Sequence[ArrayLike] | None = None,
    settle_time: float = 0.0,
    on_period: Callable[[TransportSimulation], None] | None = None,
) -> MissionLog:
    """Run the scenario's mission in the physical world and record it.

    Args:
        scenario: robots, shape, goals, obstacles, payload, noise and disturbances.
        dt: control period [s].
        position_tolerance: distance [m] of the centroid to a goal that counts as reached.
        heading_tolerance: heading error [rad] that counts as reached. *Ours*: 2°.
        controller: the controller to run (the HQP controller built from the scenario by
            default) or a baseline; anything with :class:`~hqp_env.control.team.TeamController`'s
            ``step`` and ``reset``.
            It is reset to the scenario's starting stage. The errors in the log are measured
            by the runner's own tasks (every pair of robots), whatever the controller.
        waypoints: per goal, positions (x, y) [m] to pass through before it (a planner's).
        settle_time: how long [s] to keep tracking the last goal once it is reached, so that
            the last rows show the steady state (the scenario's duration still bounds the run).
        on_period: called with the simulation after every period (once per row of the log,
            after the row is recorded), e.g. to draw it; it must not step the simulation.
            ``None`` (the default) calls nothing.

    Returns:
        The mission's log.
    """
    simulation = TransportSimulation(
        scenario,
        dt=dt,
        controller=controller,
        waypoints=waypoints,
        position_tolerance=position_tolerance,
        heading_tolerance=heading_tolerance,
        settle_time=settle_time,
    )
    rows: dict[str, list] = {name: [] for name in _ROW_FIELDS}
    for _ in range(round(scenario.duration / dt)):
        _record(rows, simulation.advance())
        if on_period is not None:
            on_period(simulation)
        if simulation.done:
            break
    return MissionLog(
        **{name: np.array(values) for name, values in rows.items()},
        edges=simulation.formation.edges.copy(),
        goals=simulation.goals.copy(),
        goal_times=simulation.goal_times.copy(),
        mount_time=simulation.mount_time,
        payload_size=(
            np.full(2, np.nan)
            if simulation.world.payload_size is None
            else simulation.world.payload_size.copy()
        ),
        dt=dt,
    )


_STAGE_CODE = {Stage.FORMING: 1, Stage.CARRYING: 2}

_ROW_FIELDS = (
    "times",
    "stages",
    "goal_index",
    "commands",
    "poses",
    "velocities",
    "payload_poses",
    "pin_forces",
    "lateral_slip",
    "wheel_slip",
    "wheel_speeds_commanded",
    "wheel_speeds_achieved",
    "contacts",
    "formation_errors",
    "navigation_errors",
    "targets",
    "nearest_obstacle",
    "solver_iterations",
    "fallbacks",
)


def _record(rows: dict[str, list], period: PeriodRecord) -> None:
    """Append one period's row of every time series."""
    readout, output = period.readout, period.output
    n = readout.poses.shape[0]
    rows["times"].append(period.time)
    rows["stages"].append(_STAGE_CODE[output.stage])
    rows["goal_index"].append(period.target.goal_index)
    rows["commands"].append(period.commands)
    rows["poses"].append(readout.poses)
    rows["velocities"].append(readout.velocities)
    rows["payload_poses"].append(
        np.full(3, np.nan) if readout.payload_pose is None else readout.payload_pose
    )
    rows["pin_forces"].append(
        np.full(n, np.nan) if readout.pin_forces is None else readout.pin_forces
    )
    rows["lateral_slip"].append(readout.lateral_slip)
    rows["wheel_slip"].append(readout.wheel_slip)
    rows["wheel_speeds_commanded"].append(readout.wheel_speeds_commanded)
    rows["wheel_speeds_achieved"].append(readout.wheel_speeds_achieved)
    contacts = readout.contacts
    rows["contacts"].append(
        (len(contacts.robot_obstacle), len(contacts.payload_obstacle), len(contacts.robot_robot))
    )
    rows["formation_errors"].append(period.formation_error)
    rows["navigation_errors"].append(period.navigation_error)
    rows["targets"].append(period.target.pose)
    distances = period.readings.individual.distances
    rows["nearest_obstacle"].append(float(distances.min()) if distances.size else np.inf)
    rows["solver_iterations"].append(0 if output.result is None else output.result.iterations)
    rows["fallbacks"].append(output.fallback)
