"""The simulation core: a scenario's world and controller, one control period at a time.

Every period has two halves, so that a caller (the mission runner, the RL environments) can
look at the controller's command before choosing what to send:

1. :meth:`TransportSimulation.control`: the controller sees the robot poses (with the
   scenario's seeded localisation noise) and the obstacles sensed from them, and returns its
   command (v, ω) per robot. At the controller's S1 to S2 switch the payload is mounted, its
   pin holes in the desired shape placed over the formation, so that the pins pull the robots
   into the exact shape.
2. :meth:`TransportSimulation.advance`: the world applies a command (the controller's by
   default) for one period; the true formation and navigation errors are measured with the
   simulation's own tasks (every pair of robots, whatever the controller), and the target
   moves on when it is reached.

The targets are the scenario's goals in order, each optionally preceded by waypoints (from a
planner). A goal counts as reached when, in S2, the true formation pose is within
``position_tolerance`` and ``heading_tolerance`` of it; a waypoint when the centroid is within
``waypoint_tolerance`` of it (its heading is the next goal's). With a ``settle_time``, the last
goal stays the target for that long after it is reached (to measure the steady state), and
only then is the simulation done.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from hqp_env.common.unicycle import offset_points
from hqp_env.control.controller import ControlOutput, Stage, TransportController
from hqp_env.control.tasks import FormationTask, NavigationTask
from hqp_env.control.team import TeamController
from hqp_env.scenarios import Scenario
from hqp_env.scenarios.geometry import placed_shape
from hqp_env.world import Readout, SensorReadings, World

__all__ = ["PeriodRecord", "Target", "TransportSimulation"]


@dataclass(frozen=True)
class Target:
    """A pose the navigation task tracks.

    Attributes:
        pose: formation pose (x, y, ψ) [m, m, rad].
        goal_index: index of the scenario goal this target belongs to.
        is_goal: True for the goal itself, False for a waypoint before it.
    """

    pose: np.ndarray
    goal_index: int
    is_goal: bool


class PeriodRecord(NamedTuple):
    """What one control period showed (a named tuple: cheap to build, once per period).

    Attributes:
        time: time at the start of the period [s].
        output: the controller's output at the start of the period.
        commands: the (v, ω) per robot sent to the world [m/s, rad/s], (n, 2).
        readings: the obstacle readings the controller saw.
        readout: the world's readout at the end of the period.
        formation_error: d - d* of every pair of true offset points at the end [m], (m,).
        navigation_error: true (p_c - p_t, wrap(ψ - ψ_t)) at the end, for the period's
            target t, (3,).
        target: the target tracked during the period.
        goal_reached: whether the period ended with the target goal reached.
    """

    time: float
    output: ControlOutput
    commands: np.ndarray
    readings: SensorReadings
    readout: Readout
    formation_error: np.ndarray
    navigation_error: np.ndarray
    target: Target
    goal_reached: bool


class TransportSimulation:
    """A scenario's world and controller, stepped one control period at a time.

    Args:
        scenario: robots, shape, goals, obstacles, payload, noise and disturbances.
        dt: control period [s].
        controller: the controller to run (the HQP controller built from the scenario by
            default) or a baseline (:class:`~hqp_env.control.team.TeamController`); anything
            with its ``step`` and ``reset``. It is reset to the scenario's starting stage.
        rng: source of the localisation noise; ``numpy.random.default_rng(scenario.seed)``
            by default.
        waypoints: per goal, positions (x, y) [m] to pass through before it, shape (k_i, 2)
            (from a planner); none by default.
        position_tolerance: distance [m] of the centroid to a goal that counts as reached.
        heading_tolerance: heading error [rad] that counts as reached. *Ours*: 2°.
        waypoint_tolerance: distance [m] of the centroid to a waypoint that counts as
            passed. *Ours*: 0.3 m.
        settle_time: how long [s] the last goal stays the target after it is reached, >= 0.

    Raises:
        ValueError: for non-positive tolerances or waypoints that do not match the goals.
    """

    def __init__(
        self,
        scenario: Scenario,
        *,
        dt: float = 0.05,
        controller: TeamController | None = None,
        rng: np.random.Generator | None = None,
        waypoints: Sequence[ArrayLike] | None = None,
        position_tolerance: float = 0.05,
        heading_tolerance: float = math.radians(2.0),
        waypoint_tolerance: float = 0.3,
        settle_time: float = 0.0,
    ) -> None:
        if not (math.isfinite(settle_time) and settle_time >= 0):
            raise ValueError(f"settle_time must be a finite time >= 0 s, got {settle_time!r}")
        if not (position_tolerance > 0 and heading_tolerance > 0 and waypoint_tolerance > 0):
            raise ValueError(
                "goal and waypoint tolerances must be > 0, got "
                f"{position_tolerance} m, {heading_tolerance} rad and {waypoint_tolerance} m"
            )
        self.scenario = scenario
        self.params = scenario.params
        self.position_tolerance = float(position_tolerance)
        self.heading_tolerance = float(heading_tolerance)
        self.waypoint_tolerance = float(waypoint_tolerance)
        self.settle_time = float(settle_time)
        self._settle_end: float | None = None
        start = Stage.CARRYING if scenario.payload_mounted else Stage.FORMING
        if controller is None:
            controller = TransportController(scenario.shape, scenario.heading_weights, self.params)
        controller.reset(start)
        self.controller = controller
        self.formation = FormationTask(scenario.shape)
        self.navigation = NavigationTask(scenario.heading_weights, scenario.shape)
        self.world = World(
            scenario.robots,
            obstacles=scenario.obstacles,
            params=self.params,
            payload=scenario.payload,
            disturbances=scenario.disturbances,
            dt=dt,
        )
        self.goals = np.asarray(scenario.goals, dtype=float)
        self.targets = _targets(self.goals, waypoints)
        self.goal_times = np.full(self.goals.shape[0], np.nan)
        self.mount_time = float("nan")
        self._rng = rng if rng is not None else np.random.default_rng(scenario.seed)
        noise = scenario.noise
        self._noisy = noise.position_std > 0 or noise.heading_std > 0
        self._target = 0
        self._pending: tuple[ControlOutput, SensorReadings] | None = None
        self._points: np.ndarray | None = None
        self._points_of: np.ndarray | None = None  # the poses array _points was computed from
        if scenario.payload_mounted:
            self._mount()
            self.mount_time = 0.0

    @property
    def target(self) -> Target | None:
        """The target tracked now; ``None`` once every goal is reached."""
        return self.targets[self._target] if self._target < len(self.targets) else None

    @property
    def done(self) -> bool:
        """Whether every goal has been reached."""
        return self._target >= len(self.targets)

    @property
    def time(self) -> float:
        """Simulated time [s]."""
        return self.world.readout.time

    def true_points(self) -> np.ndarray:
        """The true offset points p_i [m] of the current state, (n, 2), read-only.

        Computed once per state and shared by the simulation's errors, the payload mounting
        and the environments' reward and observations. The readout's poses are read-only, so
        the identity of the poses array identifies the state.
        """
        poses = self.world.readout.poses
        if self._points_of is not poses:
            points = offset_points(poses, self.params.offset_length)
            points.setflags(write=False)
            self._points, self._points_of = points, poses
        assert self._points is not None
        return self._points

    def true_readings(self) -> SensorReadings:
        """The obstacles sensed from the true poses now, within the scenario's sensor range.

        Without localisation noise these are the readings the controller saw at this state,
        and they are reused rather than sensed again.
        """
        if self._pending is not None and not self._noisy:
            return self._pending[1]
        return self.world.sense(self.scenario.sensor_range)

    def control(self) -> ControlOutput:
        """The controller's output at the current state (computed once per period).

        Mounts the payload when the controller has just switched to S2.

        Raises:
            RuntimeError: once every goal is reached (there is nothing left to track).
        """
        if self._pending is not None:
            return self._pending[0]
        target = self.target
        if target is None:
            raise RuntimeError("every goal is reached; check TransportSimulation.done")
        world, noise = self.world, self.scenario.noise
        seen = (
            world.observed_poses(self._rng, noise.position_std, noise.heading_std)
            if self._noisy
            else world.readout.poses
        )
        # Without noise the world senses from its own poses, which it need not check again.
        readings = world.sense(self.scenario.sensor_range, poses=seen if self._noisy else None)
        output = self.controller.step(seen, target.pose, readings.individual, readings.team)
        if output.stage is Stage.CARRYING and not world.payload_mounted:
            self._mount()
            self.mount_time = world.readout.time
        self._pending = (output, readings)
        return output

    def advance(self, commands: ArrayLike | None = None) -> PeriodRecord:
        """Apply ``commands`` (the controller's by default) for one period and measure.

        Args:
            commands: (v [m/s], ω [rad/s]) per robot, shape (n, 2); saturated at the wheels.

        Returns:
            The period's record.
        """
        output = self.control()
        readings = self._pending[1]
        target = self.target
        sent = output.commands if commands is None else np.asarray(commands, dtype=float)
        start_time = self.world.readout.time
        readout = self.world.step(sent)
        self._pending = None
        points = self.true_points()
        navigation_error = self.navigation.error(points, target.pose)
        formation_error = self.formation.error(points)
        if self._settle_end is not None:  # holding the last goal, already reached
            reached = False
            if readout.time >= self._settle_end - 1e-9:
                self._target += 1
        else:
            reached = self._reached(output.stage, target, navigation_error)
        if reached:
            if target.is_goal:
                self.goal_times[target.goal_index] = readout.time
            if self.settle_time > 0 and self._target == len(self.targets) - 1:
                self._settle_end = readout.time + self.settle_time
            else:
                self._target += 1
        return PeriodRecord(
            time=start_time,
            output=output,
            commands=sent,
            readings=readings,
            readout=readout,
            formation_error=formation_error,
            navigation_error=navigation_error,
            target=target,
            goal_reached=reached and target.is_goal,
        )

    def _reached(self, stage: Stage, target: Target, navigation_error: np.ndarray) -> bool:
        if stage is not Stage.CARRYING:
            return False
        x, y, heading = navigation_error.tolist()  # Python floats: plain bools, and cheaper
        distance = math.hypot(x, y)
        if not target.is_goal:
            return distance < self.waypoint_tolerance
        return distance < self.position_tolerance and abs(heading) < self.heading_tolerance

    def _mount(self) -> None:
        # The plate's holes are made for the desired shape: placed over the formation, they
        # pull the robots into it exactly (what is left of ||d - d*|| at the switch).
        pose = self.navigation.formation_pose(self.true_points())
        self.world.mount_payload(placed_shape(self.scenario.shape, pose), yaw=float(pose[2]))


def _targets(goals: np.ndarray, waypoints: Sequence[ArrayLike] | None) -> tuple[Target, ...]:
    """The goals in order, each preceded by its waypoints (heading: the goal's)."""
    if waypoints is not None and len(waypoints) != goals.shape[0]:
        raise ValueError(
            f"waypoints must give one array per goal ({goals.shape[0]}), got {len(waypoints)}"
        )
    targets: list[Target] = []
    for index, goal in enumerate(goals):
        if waypoints is not None:
            points = np.asarray(waypoints[index], dtype=float)
            if points.size and (
                points.ndim != 2 or points.shape[1] != 2 or not np.isfinite(points).all()
            ):
                raise ValueError(
                    f"waypoints for goal {index} must be finite (x, y) rows, shape (k, 2); got "
                    f"{points.tolist()}"
                )
            for point in points.reshape(-1, 2):
                targets.append(Target(np.array([*point, goal[2]]), index, False))
        targets.append(Target(goal.copy(), index, True))
    return tuple(targets)
