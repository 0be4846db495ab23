r"""Observations in the formation frame, normalised to order 1.

The formation frame F has its origin at the centroid p_c of the true offset points and its
yaw ψ is the formation's (method.md section 3), so that robot i's desired place in it is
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
from typing import NamedTuple

import numpy as np

from hqp_env.controller import ControlOutput, Stage
from hqp_env.envs.actions import largest_speeds
from hqp_env.envs.reward import ERROR_SCALE, FORCE_SCALE
from hqp_env.scenarios import Scenario
from hqp_env.simulation import TransportSimulation
from hqp_env.tasks import NavigationTask
from hqp_env.world import Readout, SensorReadings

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

_AS_COMPLEX = np.array([1.0, 1j])  # (x, y) rows @ this = x + iy


class Features(NamedTuple):
    """Everything the observations are made of, at one state (a named tuple: cheap to build).

    Attributes:
        robots: the per-robot table of the module doc, (n, 10).
        positions: offset points in the formation frame, R(ψ)ᵀ (p_i - p_c) [m], (n, 2).
        robot_slots: obstacle slots from each robot's offset point, (n, k, 3).
        team_slots: obstacle slots from the centroid, (k, 3).
        goal: the goal block, (4,).
        stage: 1.0 in S2, 0.0 in S1.
        values: ``robots``, ``robot_slots``, ``team_slots``, ``goal`` and ``stage`` flat and
            in that order, (10 n + 3 k (n + 1) + 5,): the arrays above are views of it, so
            that an observation is gathered from it in one indexing
            (:func:`values_size`).
    """

    robots: np.ndarray
    positions: np.ndarray
    robot_slots: np.ndarray
    team_slots: np.ndarray
    goal: np.ndarray
    stage: float
    values: np.ndarray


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
        self._range = scenario.sensor_range
        self._desired = ((scenario.shape - scenario.shape.mean(axis=0)) @ _AS_COMPLEX).tolist()
        reference = NavigationTask(scenario.heading_weights, scenario.shape).reference_heading
        formation_heading = complex(math.cos(reference), -math.sin(reference))
        speed, turn_rate = largest_speeds(params).tolist()
        # Units of the table's real columns 6 to 9: turn rate, command (v, ω), pin force.
        self._units = (1.0 / turn_rate, 1.0 / speed, 1.0 / turn_rate, 1.0 / FORCE_SCALE)
        self._row_factors = np.array([1.0, formation_heading, 1.0 / speed])
        # Where each part of Features.values starts and ends.
        self._table_end = self.n * ROBOT_FEATURES
        self._goal_start = self._table_end + (self.n + 1) * slots * SLOT_SIZE

    def features(self, simulation: TransportSimulation, output: ControlOutput | None) -> Features:
        """The features of the simulation's current state.

        Planar vectors are complex numbers x + iy here, so that R(ψ)ᵀ v is v e^{-iψ}. The
        rotations into F are numpy's complex products; what follows them (differences,
        scalings by a real unit, the slots) is a few Python floats per robot, cheaper than
        numpy calls at these sizes, and the whole of :attr:`Features.values` becomes one
        array at the end.

        Args:
            simulation: the episode's simulation.
            output: the controller's output at this state; ``None`` once every goal is
                reached (the command columns are then 0).
        """
        n = self.n
        readout = simulation.world.readout
        true_points = simulation.true_points()
        x_c, y_c, psi = simulation.navigation.formation_pose(true_points).tolist()
        to_frame = complex(math.cos(psi), -math.sin(psi))
        # Rows: p_i - p_c [m], the heading e^{iθ_i}, the velocity [v_max], all into F below.
        vectors = np.empty((3, n), dtype=complex)
        points = true_points.view(complex)[:, 0]  # the rows (x, y) as x + iy
        np.subtract(points, complex(x_c, y_c), out=vectors[0])
        np.exp(1j * readout.poses[:, 2], out=vectors[1])
        np.matmul(readout.velocities[:, :2], _AS_COMPLEX, out=vectors[2])
        vectors *= (to_frame * self._row_factors)[:, None]
        flat = self._table(vectors, readout, output)
        flat += self._slots(simulation.true_readings(), to_frame)
        target = simulation.target
        if target is None:
            flat += (0.0, 0.0, 0.0, 0.0)
        else:
            x, y, goal_psi = target.pose.tolist()
            along = (complex(x, y) - complex(x_c, y_c)) * to_frame / GOAL_SCALE
            heading_error = goal_psi - psi
            flat += (along.real, along.imag, math.cos(heading_error), math.sin(heading_error))
        stage = 1.0 if simulation.controller.stage is Stage.CARRYING else 0.0
        flat.append(stage)
        values = np.fromiter(flat, np.float64, len(flat))  # np.array(flat)'s values, faster
        slots = values[self._table_end : self._goal_start].reshape(n + 1, self.slots, SLOT_SIZE)
        return Features(
            robots=values[: self._table_end].reshape(n, ROBOT_FEATURES),
            positions=_planar(vectors[0]),
            robot_slots=slots[:n],
            team_slots=slots[n],
            goal=values[self._goal_start : -1],
            stage=stage,
            values=values,
        )

    def _table(
        self, vectors: np.ndarray, readout: Readout, output: ControlOutput | None
    ) -> list[float]:
        """The per-robot table, row after row, from the rows of ``vectors`` (already in F).

        A complex number times a real unit is its two parts times the unit: the values of
        numpy's complex product with a real scalar.
        """
        offsets, headings, velocities = vectors.tolist()
        turn_rates = readout.velocities[:, 2].tolist()
        commands = [(0.0, 0.0)] * self.n if output is None else output.commands.tolist()
        pins = [0.0] * self.n if readout.pin_forces is None else readout.pin_forces.tolist()
        turn_unit, speed_unit, rate_unit, force_unit = self._units
        error_unit = 1.0 / ERROR_SCALE
        table: list[float] = []
        for offset, desired, heading, velocity, turn_rate, (speed, rate), pin in zip(
            offsets, self._desired, headings, velocities, turn_rates, commands, pins, strict=True
        ):
            error = offset - desired
            table += (
                error.real * error_unit,
                error.imag * error_unit,
                heading.real,
                heading.imag,
                velocity.real,
                velocity.imag,
                turn_rate * turn_unit,
                speed * speed_unit,
                rate * rate_unit,
                pin * force_unit,
            )
        return table

    def _slots(self, readings: SensorReadings, to_frame: complex) -> list[float]:
        """The k nearest readings of each robot, then of the centroid, as (n + 1) k slots.

        A handful of readings per step: plain Python on their lists is cheaper than numpy.
        The centroid's readings are those of a query point n after the robots' 0 to n - 1.
        """
        flat = [0.0] * ((self.n + 1) * self.slots * SLOT_SIZE)
        filled = [0] * (self.n + 1)
        for proximity, query_point in ((readings.individual, None), (readings.team, self.n)):
            distances = proximity.distances.tolist()
            count = len(distances)
            if not count:
                continue
            normals = proximity.normals.tolist()
            owners = proximity.owners.tolist() if query_point is None else [query_point] * count
            # Nearest first; each query point's first k in that order are its k nearest.
            for index in sorted(range(count), key=distances.__getitem__):
                query = owners[index]
                rank = filled[query]
                if rank == self.slots:
                    continue
                filled[query] = rank + 1
                nearness = 1.0 - distances[index] / self._range
                normal_x, normal_y = normals[index]
                towards = complex(-normal_x, -normal_y) * to_frame * nearness
                start = (query * self.slots + rank) * SLOT_SIZE
                flat[start : start + SLOT_SIZE] = (towards.real, towards.imag, nearness)
        return flat


def _planar(values: np.ndarray) -> np.ndarray:
    """Complex numbers (m,) as rows (x, y), (m, 2)."""
    return values.view(np.float64).reshape(-1, 2)
