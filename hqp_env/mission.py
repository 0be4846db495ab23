"""The mission runner: the controller drives the physical world through a scenario.

One control period at a time: the controller sees the robot poses (with the scenario's seeded
localisation noise) and the obstacles sensed from them, and returns (v, ω) per robot; the
world applies them. The payload is mounted at the controller's S1 to S2 switch (or from the
start), its pin holes in the desired shape placed over the formation, so the pins pull the
robots into the exact shape; the goals are taken in order: a goal counts as reached when, in S2, the
true formation pose is within ``position_tolerance`` and ``heading_tolerance`` of it. The run
stops when the last goal is reached or at the scenario's duration.

Everything a step shows is recorded in a :class:`MissionLog` of arrays, which evaluation and
plots read. Nothing nondeterministic (no wall-clock time) goes into it: two runs of the same
scenario give identical logs.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from hqp_env.controller import ControlOutput, Stage, TransportController
from hqp_env.kinematics import offset_points
from hqp_env.scenarios import Scenario
from hqp_env.scenarios.geometry import placed_shape
from hqp_env.tasks import FormationTask, NavigationTask
from hqp_env.world import Readout, SensorReadings, World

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
        wheel_speeds_commanded: (ω_l, ω_r) asked for [rad/s], (T, n, 2).
        wheel_speeds_achieved: (ω_l, ω_r) applied by the wheels [rad/s], (T, n, 2).
        contacts: robot-obstacle, payload-obstacle and robot-robot contact counts, (T, 3).
        formation_errors: d - d* of every pair of true offset points after the period [m],
            (T, m), edges as in ``edges``.
        navigation_errors: true (p_c - p_d, wrap(ψ - ψ_d)) after the period, (T, 3).
        nearest_obstacle: smallest signed distance [m] of a sensed obstacle to an offset point,
            from the noisy poses the controller saw (inf when nothing was in range), (T,).
        solver_iterations: piqp iterations of the step, (T,).
        fallbacks: steps where the solver failed and the zero command was sent, (T,).
        edges: the formation edges (i, j) of ``formation_errors``, (m, 2).
        goals: the scenario's goals, (k, 3).
        goal_times: time each goal was reached [s], NaN if it was not, (k,).
        mount_time: time the payload was mounted [s] (0 if mounted from the start, NaN if
            never).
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
    wheel_speeds_commanded: np.ndarray
    wheel_speeds_achieved: np.ndarray
    contacts: np.ndarray
    formation_errors: np.ndarray
    navigation_errors: np.ndarray
    nearest_obstacle: np.ndarray
    solver_iterations: np.ndarray
    fallbacks: np.ndarray
    edges: np.ndarray
    goals: np.ndarray
    goal_times: np.ndarray
    mount_time: float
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


_STAGE_CODE = {Stage.FORMING: 1, Stage.CARRYING: 2}


def run_mission(
    scenario: Scenario,
    *,
    dt: float = 0.05,
    position_tolerance: float = 0.05,
    heading_tolerance: float = np.radians(2.0),
    controller: TransportController | None = None,
) -> MissionLog:
    """Run the scenario's mission in the physical world and record it.

    Args:
        scenario: robots, shape, goals, obstacles, payload, noise and disturbances.
        dt: control period [s].
        position_tolerance: distance [m] of the centroid to a goal that counts as reached.
        heading_tolerance: heading error [rad] that counts as reached. *Ours*: 2°.
        controller: the controller to run (the HQP controller built from the scenario by
            default); anything with :class:`TransportController`'s ``step`` and ``reset``.
            It is reset to the scenario's starting stage. The errors in the log are measured
            by the runner's own tasks (every pair of robots), whatever the controller.

    Returns:
        The mission's log.
    """
    if not (position_tolerance > 0 and heading_tolerance > 0):
        raise ValueError(
            f"goal tolerances must be > 0, got {position_tolerance} m and {heading_tolerance} rad"
        )
    params = scenario.params
    start = Stage.CARRYING if scenario.payload_mounted else Stage.FORMING
    if controller is None:
        controller = TransportController(scenario.shape, scenario.heading_weights, params)
    controller.reset(start)
    formation = FormationTask(scenario.shape)
    navigation = NavigationTask(scenario.heading_weights, scenario.shape)
    world = World(
        scenario.robots,
        obstacles=scenario.obstacles,
        params=params,
        payload=scenario.payload,
        disturbances=scenario.disturbances,
        dt=dt,
    )

    def mount() -> None:
        # The plate's holes are made for the desired shape: placed over the formation, they
        # pull the robots into it exactly (what is left of ||d - d*|| at the switch).
        points = offset_points(world.readout.poses, params.offset_length)
        pose = navigation.formation_pose(points)
        world.mount_payload(placed_shape(scenario.shape, pose))

    if scenario.payload_mounted:
        mount()
    rng = np.random.default_rng(scenario.seed)
    noise = scenario.noise
    noisy = noise.position_std > 0 or noise.heading_std > 0
    goals = np.asarray(scenario.goals, dtype=float)
    goal_times = np.full(goals.shape[0], np.nan)
    mount_time = 0.0 if scenario.payload_mounted else float("nan")
    rows: dict[str, list] = {name: [] for name in _ROW_FIELDS}
    goal = 0
    readout = world.readout
    for _ in range(round(scenario.duration / dt)):
        seen = (
            world.observed_poses(rng, noise.position_std, noise.heading_std)
            if noisy
            else readout.poses
        )
        readings = world.sense(scenario.sensor_range, poses=seen)
        output = controller.step(seen, goals[goal], readings.individual, readings.team)
        if output.stage is Stage.CARRYING and not world.payload_mounted:
            mount()
            mount_time = readout.time
        rows["times"].append(readout.time)
        readout = world.step(output.commands)
        points = offset_points(readout.poses, params.offset_length)
        navigation_error = navigation.evaluate(points, goals[goal])[1]
        formation_error = formation.evaluate(points)[1]
        _record(rows, readout, output, goal, formation_error, navigation_error, readings)
        if (
            output.stage is Stage.CARRYING
            and np.hypot(navigation_error[0], navigation_error[1]) < position_tolerance
            and abs(navigation_error[2]) < heading_tolerance
        ):
            goal_times[goal] = readout.time
            goal += 1
            if goal == goals.shape[0]:
                break
    return MissionLog(
        **{name: np.array(values) for name, values in rows.items()},
        edges=formation.edges.copy(),
        goals=goals.copy(),
        goal_times=goal_times,
        mount_time=mount_time,
        dt=dt,
    )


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
    "wheel_speeds_commanded",
    "wheel_speeds_achieved",
    "contacts",
    "formation_errors",
    "navigation_errors",
    "nearest_obstacle",
    "solver_iterations",
    "fallbacks",
)


def _record(
    rows: dict[str, list],
    readout: Readout,
    output: ControlOutput,
    goal: int,
    formation_error: np.ndarray,
    navigation_error: np.ndarray,
    readings: SensorReadings,
) -> None:
    """Append one period's row of every time series."""
    n = readout.poses.shape[0]
    rows["stages"].append(_STAGE_CODE[output.stage])
    rows["goal_index"].append(goal)
    rows["commands"].append(output.commands)
    rows["poses"].append(readout.poses)
    rows["velocities"].append(readout.velocities)
    rows["payload_poses"].append(
        np.full(3, np.nan) if readout.payload_pose is None else readout.payload_pose
    )
    rows["pin_forces"].append(
        np.full(n, np.nan) if readout.pin_forces is None else readout.pin_forces
    )
    rows["lateral_slip"].append(readout.lateral_slip)
    rows["wheel_speeds_commanded"].append(readout.wheel_speeds_commanded)
    rows["wheel_speeds_achieved"].append(readout.wheel_speeds_achieved)
    contacts = readout.contacts
    rows["contacts"].append(
        (len(contacts.robot_obstacle), len(contacts.payload_obstacle), len(contacts.robot_robot))
    )
    rows["formation_errors"].append(formation_error)
    rows["navigation_errors"].append(navigation_error)
    distances = readings.individual.distances
    rows["nearest_obstacle"].append(float(distances.min()) if distances.size else np.inf)
    rows["solver_iterations"].append(output.result.iterations)
    rows["fallbacks"].append(output.fallback)
