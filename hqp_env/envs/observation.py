r"""Observations in the formation frame, normalised to order 1.

The formation frame F has its origin at the centroid p_c of the true offset points and its
yaw ψ is the formation's (docs/method.md §3), so that robot i's desired place in it is
q_i - q̄; vectors are expressed in F by R(ψ)ᵀ. Everything is taken from the true state after
the last period (the world's readout), except the HQP's command, which the controller
computes from the poses it sees (with the scenario's localisation noise). Obstacles are
sensed from the true poses with the scenario's sensor range ρ.

Per robot i (the rows of :attr:`Features.robots`):

======  =========================================================================
column  feature
======  =========================================================================
0, 1    offset-point error R(ψ)ᵀ (p_i - p_c) - (q_i - q̄), in 0.1 m
2, 3    cos, sin of the heading relative to the formation's, θ_i - (θ_0 + ψ)
4, 5    centre velocity (ẋ, ẏ) in F, in v_max = r max|ω_wheel|
6       turn rate θ̇_i, in ω_max = 2 v_max / b
7, 8    the HQP's command (v_i, ω_i), in (v_max, ω_max)
9       payload pin force F_i, in 100 N (0 before mounting)
======  =========================================================================

An obstacle slot (3 numbers) describes one sensed obstacle from a query point: with d its
signed distance and n_o the unit normal at its closest point (pointing away from it),
π = 1 - d / ρ and the slot is (π · R(ψ)ᵀ(-n_o), π): the direction towards the obstacle in F,
scaled by its proximity, then the proximity. An empty slot is (0, 0, 0), which a receding
obstacle reaches continuously at d = ρ. Slots are sorted nearest first.

The goal block (4 numbers) is the target's position R(ψ)ᵀ (p_t - p_c) in 10 m, then cos and
sin of wrap(ψ_t - ψ); the target is the goal (or a waypoint before it) being tracked, and
the goal block is zero once the last goal is reached. The stage is 1 in S2 (carrying) and 0
in S1 (forming).

Every entry is clipped to [-10, 10] (:data:`OBSERVATION_LIMIT`), far beyond its usual range.
"""

from __future__ import annotations

import math

import numpy as np

from hqp_env.control.controller import ControlOutput, Stage
from hqp_env.control.tasks import NavigationTask
from hqp_env.envs.actions import largest_speeds
from hqp_env.envs.feature_values import fill_values
from hqp_env.envs.reward import ERROR_SCALE, FORCE_SCALE
from hqp_env.scenarios import Scenario
from hqp_env.sim.simulation import Target, TransportSimulation

__all__ = [
    "GOAL_SCALE",
    "OBSERVATION_LIMIT",
    "ROBOT_FEATURES",
    "SLOT_SIZE",
    "TEAM_SCALE",
    "FeatureBuilder",
    "Features",
    "values_size",
]

OBSERVATION_LIMIT = 10.0
"""Bound of every observation entry."""
GOAL_SCALE = 10.0
"""Length unit [m] of the goal position."""
TEAM_SCALE = 2.0
"""Length unit [m] of the other robots' relative positions in a local observation."""
ROBOT_FEATURES = 10
"""Columns of the per-robot table."""
SLOT_SIZE = 3
"""Numbers per obstacle slot."""


class Features:
    """Everything the observations are made of, at one state.

    The arrays are views of :attr:`values`, made when asked for (an observation is gathered
    from :attr:`values` in one indexing and needs none of them).

    Attributes:
        values: :attr:`robots`, :attr:`robot_slots`, :attr:`team_slots`, :attr:`goal` and
            :attr:`stage` flat and in that order, (10 n + 3 k (n + 1) + 5,)
            (:func:`values_size`).
        positions: offset points in the formation frame, R(ψ)ᵀ (p_i - p_c) [m], (n, 2).
        n: the number of robots.
        slots: k, the obstacle slots per query point.
    """

    __slots__ = ("n", "positions", "slots", "values")

    def __init__(self, values: np.ndarray, positions: np.ndarray, n: int, slots: int) -> None:
        self.values = values
        self.positions = positions
        self.n = n
        self.slots = slots

    @property
    def robots(self) -> np.ndarray:
        """The per-robot table of the module doc, (n, 10)."""
        return self.values[: self.n * ROBOT_FEATURES].reshape(self.n, ROBOT_FEATURES)

    @property
    def robot_slots(self) -> np.ndarray:
        """Obstacle slots from each robot's offset point, (n, k, 3)."""
        return self._slot_table()[: self.n]

    @property
    def team_slots(self) -> np.ndarray:
        """Obstacle slots from the centroid, (k, 3)."""
        return self._slot_table()[self.n]

    @property
    def goal(self) -> np.ndarray:
        """The goal block, (4,)."""
        return self.values[-5:-1]

    @property
    def stage(self) -> float:
        """1.0 in S2, 0.0 in S1."""
        return float(self.values[-1])

    def _slot_table(self) -> np.ndarray:
        start = self.n * ROBOT_FEATURES
        size = (self.n + 1) * self.slots * SLOT_SIZE
        return self.values[start : start + size].reshape(self.n + 1, self.slots, SLOT_SIZE)


def values_size(n: int, slots: int) -> int:
    """Length of :attr:`Features.values` for n robots and k slots."""
    return n * ROBOT_FEATURES + (n + 1) * slots * SLOT_SIZE + 5


class FeatureBuilder:
    """Computes :class:`Features` for one scenario's team.

    Args:
        scenario: the episode's scenario (shape, sensor range, parameters).
        slots: obstacle slots per query point, k >= 1.
    """

    def __init__(self, scenario: Scenario, slots: int) -> None:
        params = scenario.params
        self.n = scenario.n
        self.slots = slots
        self._desired = scenario.shape - scenario.shape.mean(axis=0)
        reference = NavigationTask(scenario.heading_weights, scenario.shape).reference_heading
        speed, turn_rate = largest_speeds(params).tolist()
        self._units = np.array(
            (
                math.cos(reference),
                -math.sin(reference),
                1.0 / speed,
                1.0 / turn_rate,
                1.0 / speed,
                1.0 / turn_rate,
                1.0 / FORCE_SCALE,
                1.0 / ERROR_SCALE,
                scenario.sensor_range,
                GOAL_SCALE,
            )
        )
        self._no_command = np.zeros((self.n, 2))
        self._no_pins = np.zeros(self.n)
        self._no_target = np.zeros(4)
        self._target: Target | None = None  # the last target and its (x_t, y_t, ψ_t, 1.0)
        self._target_row = self._no_target

    def features(self, simulation: TransportSimulation, output: ControlOutput | None) -> Features:
        """The features of the simulation's current state (one compiled call).

        Args:
            simulation: the episode's simulation.
            output: the controller's output at this state; ``None`` once every goal is
                reached (the command columns are then 0).
        """
        n = self.n
        readout = simulation.world.readout
        true_points = simulation.true_points()
        readings = simulation.true_readings()
        target = simulation.target
        stage = 1.0 if simulation.controller.stage is Stage.CARRYING else 0.0
        values = np.empty(values_size(n, self.slots))
        positions = np.empty((n, 2))
        fill_values(
            true_points,
            simulation.navigation.formation_pose(true_points),
            readout.poses,
            readout.velocities,
            self._no_command if output is None else output.commands,
            self._no_pins if readout.pin_forces is None else readout.pin_forces,
            self._desired,
            self._units,
            readings.individual.distances,
            readings.individual.normals,
            readings.individual.owners,
            readings.team.distances,
            readings.team.normals,
            self._no_target if target is None else self._row_of(target),
            stage,
            self.slots,
            values,
            positions,
        )
        return Features(values, positions, n, self.slots)

    def _row_of(self, target: Target) -> np.ndarray:
        """(x_t, y_t, ψ_t, 1.0) of a target, made once while it stays the target."""
        if target is not self._target:
            self._target, self._target_row = target, np.append(target.pose, 1.0)
        return self._target_row
