r"""A team's tasks as rows in command space, and the base of every team controller.

:class:`TeamTasks` turns a state (robot poses, goal, obstacle readings) into the rows of the
paper's tasks on the stacked command u = (v_1, ω_1, ..., v_n, ω_n), with ṗ = J_x u:

- ``"formation"``: A_f = J_f J_x, b_f = -λ_f (d - d*);
- ``"navigation"``: A_n = J_n J_x, b_n = -(λ_p (p_c - p_d), λ_θ wrap(θ_c - θ_d));
- ``"individual"``: C_i J_x u <= d_i, each robot's avoidance rows;
- ``"team"``: C_t J_x u <= d_t, the centroid's avoidance rows;

and the wheel limits J_lim u <= ω_lim. :meth:`TeamTasks.rows` gives all four blocks of a step
(:data:`BLOCKS`) in one compiled call (:func:`hqp_env.control.rows.step_rows`);
:meth:`TeamTasks.observe` and the level methods give the same rows one task at a time, for
control laws of their own.

:class:`TeamController` holds the tasks and the S1/S2 state machine
(:class:`~hqp_env.control.stages.StageMachine`) that every controller of the team shares: the
HQP controller (:class:`~hqp_env.control.controller.TransportController`) and the baselines.
"""

from __future__ import annotations

import abc
import math
from collections.abc import Sequence
from typing import Literal, NamedTuple

import numpy as np

from hqp_env.common.params import ControllerParams
from hqp_env.common.proximity import Proximity
from hqp_env.control.kinematics import OffsetKinematics
from hqp_env.control.rows import NO_OWNERS, RowsStatus, level_rows, step_rows
from hqp_env.control.stages import Stage, StageMachine
from hqp_env.control.tasks import FormationTask, NavigationTask, wheel_limit_constraints
from hqp_env.control.tasks.obstacles import check_team, invalid_owners, owner_indices
from hqp_env.hqp import BlockLevels, Level, LevelBlocks

__all__ = ["BLOCKS", "StepRows", "TeamController", "TeamState", "TeamTasks"]

Edges = Literal["complete", "minimal"] | Sequence[Sequence[int]]


class TeamState(NamedTuple):
    """The quantities of one control step that every control law needs.

    Attributes:
        poses: robot centre poses (x, y, θ) [m, m, rad], shape (n, 3).
        points: offset points p_i [m], shape (n, 2).
        jx: J_x = blockdiag(B(θ_i)), shape (2n, 2n), with ṗ = J_x u.
        formation_jacobian: J_f, shape (m, 2n), with ḋ = J_f ṗ.
        formation_error: d - d* [m], shape (m,).
        error_norm: ||d - d*|| [m].
        goal: formation pose to reach (x, y, ψ) [m, m, rad].
    """

    poses: np.ndarray
    points: np.ndarray
    jx: np.ndarray
    formation_jacobian: np.ndarray
    formation_error: np.ndarray
    error_norm: float
    goal: np.ndarray


BLOCKS = ("formation", "individual", "navigation", "team")
"""The blocks of :class:`StepRows`, in their order: two objectives (A, b), two sets (C, d)."""


class StepRows(NamedTuple):
    """Every task's rows at one state (:meth:`TeamTasks.rows`), block after block.

    Attributes:
        error_norm: ||d - d*|| [m].
        rows: the blocks' matrices stacked, in the order of :data:`BLOCKS`: A_f, C_i, A_n,
            C_t, shape (m + k_i + 3 + k_t, 2n).
        targets: their vectors stacked: b_f, d_i, b_n, d_t.
        bounds: block k is ``rows[bounds[k]:bounds[k + 1]]``; a set has no rows when
            nothing is sensed.
    """

    error_norm: float
    rows: np.ndarray
    targets: np.ndarray
    bounds: tuple[int, int, int, int, int]

    def levels(self, plan: tuple[LevelBlocks, ...]) -> BlockLevels:
        """The levels of ``plan``: per level, its objective block (or None) and inequality blocks.

        Their arrays are views of the stacked rows (:class:`~hqp_env.hqp.BlockLevels`).
        """
        return BlockLevels(self.rows, self.targets, self.bounds, plan)


class TeamTasks:
    """The formation, navigation, avoidance and wheel-limit rows of n robots (module doc).

    Args:
        shape: desired offset-point positions q_i in the formation frame [m], shape (n, 2).
        heading_weights: a_i defining the heading point, shape (n,), summing to 1, not all 1/n.
        params: geometry, limits, gains and safety distances.
        edges: formation edge set, ``"complete"`` (paper), ``"minimal"`` (2n - 3 edges) or
            explicit pairs.

    Attributes:
        params: the parameters, read once, here.
        formation: the formation task.
        navigation: the navigation task.
        n: number of robots.
        wheel_limits: (G, h) of the wheel limits G u <= h, read only.
        team_safety_distance: d_s of the team rows [m]: the parameter's, or the formation's
            radius plus the individual safety distance.

    Raises:
        ValueError: for an invalid shape, weights or edge set (see the tasks).
    """

    def __init__(
        self,
        shape: np.ndarray | Sequence[Sequence[float]],
        heading_weights: np.ndarray | Sequence[float],
        params: ControllerParams | None = None,
        edges: Edges = "complete",
    ) -> None:
        self.params = params if params is not None else ControllerParams()
        self.formation = FormationTask(shape, edges)
        self.navigation = NavigationTask(heading_weights, self.formation.shape)
        self.n = self.formation.n
        p = self.params
        self.wheel_limits = wheel_limit_constraints(
            self.n, p.wheel_radius, p.track_width, p.wheel_speed_min, p.wheel_speed_max
        )
        for array in self.wheel_limits:
            array.setflags(write=False)
        if p.team_safety_distance is None:
            self.team_safety_distance = self.formation.radius + p.individual_safety_distance
        else:
            self.team_safety_distance = p.team_safety_distance
        self.kinematics = OffsetKinematics(self.n, p.offset_length)
        self._pose_shape = (self.n, 3)
        # -λ per row of the formation and navigation objectives: b = -λ ⊙ e.
        self._formation_gains = np.full(self.formation.edges.shape[0], -p.formation_gain)
        self._navigation_gains = -np.array([p.position_gain, p.position_gain, p.heading_gain])
        # step_rows's arguments after the readings.
        self._model = (
            self.formation.edges,
            self.formation.desired_distances,
            self.navigation.centred_weights,
            self.navigation.reference_heading,
            p.offset_length,
            self._formation_gains,
            self._navigation_gains,
            p.individual_avoidance_gain,
            p.individual_safety_distance,
            p.team_avoidance_gain,
            self.team_safety_distance,
        )

    def rows(
        self,
        poses: np.ndarray,
        goal: np.ndarray | Sequence[float],
        individual: Proximity | None = None,
        team: Proximity | None = None,
    ) -> StepRows:
        """Every task's rows at a state, in one compiled call.

        Args:
            poses: robot centre poses (x, y, θ) [m, m, rad], shape (n, 3).
            goal: formation pose to reach (x, y, ψ) [m, m, rad].
            individual: obstacles sensed from each robot's offset point.
            team: obstacles sensed from the centroid.

        Raises:
            ValueError: for poses or goal of the wrong shape or with non-finite values, or
                readings that are not individual (with robot owners) or team ones.
        """
        array_poses, array_goal = self._state_arrays(poses, goal)
        individual = _NO_INDIVIDUAL if individual is None else individual
        team = _NO_TEAM if team is None else team
        owners = owner_indices(individual, self.n)
        check_team(team)
        # New arrays at every step: the solver's result and the controller's output keep them.
        m = self._formation_gains.shape[0]
        split = m + individual.distances.shape[0]
        end = split + 3 + team.distances.shape[0]
        rows, targets = np.empty((end, 2 * self.n)), np.empty(end)
        error_norm, status = step_rows(
            array_poses, array_goal, individual.normals, owners, individual.distances,
            team.normals, team.distances, *self._model, rows, targets,
        )  # fmt: skip
        if status != RowsStatus.BUILT:
            if status == RowsStatus.INVALID_OWNER:
                raise invalid_owners(self.n, owners)
            self.checked_state(poses, goal)  # raises, saying which value
        return StepRows(error_norm, rows, targets, (0, m, split, split + 3, end))

    def observe(self, poses: np.ndarray, goal: np.ndarray | Sequence[float]) -> TeamState:
        """Check the state; evaluate the offset points, J_x and the formation.

        Raises:
            ValueError: for poses or goal of the wrong shape or with non-finite values.
        """
        poses, goal = self.checked_state(poses, goal)
        points, jx = self.kinematics.evaluate(poses)
        formation_jacobian, formation_error, error_norm = self.formation.evaluate_with_norm(points)
        return TeamState(poses, points, jx, formation_jacobian, formation_error, error_norm, goal)

    def formation_level(self, state: TeamState, individual: Proximity | None = None) -> Level:
        """Min ||J_f J_x u + λ_f (d - d*)||², with the individual avoidance rows if given."""
        individual = _NO_INDIVIDUAL if individual is None else individual
        return self._level(
            state.formation_jacobian, state.formation_error, self._formation_gains, state.jx,
            individual, owner_indices(individual, self.n), self.params.individual_avoidance_gain,
            self.params.individual_safety_distance,
        )  # fmt: skip

    def navigation_level(self, state: TeamState, team: Proximity | None = None) -> Level:
        """Min ||J_n J_x u + (λ_p (p_c - p_d), λ_θ wrap(θ_c - θ_d))||², team rows if given."""
        team = _NO_TEAM if team is None else team
        check_team(team)
        jacobian, error = self.navigation.evaluate(state.points, state.goal)
        return self._level(
            jacobian, error, self._navigation_gains, state.jx, team, NO_OWNERS,
            self.params.team_avoidance_gain, self.team_safety_distance,
        )  # fmt: skip

    def _level(
        self,
        jacobian: np.ndarray,
        error: np.ndarray,
        negated_gains: np.ndarray,
        jx: np.ndarray,
        readings: Proximity,
        owners: np.ndarray,
        gain: float,
        safety_distance: float,
    ) -> Level:
        """A task's level (:func:`~hqp_env.control.rows.level_rows`) with the readings' rows."""
        split = error.shape[0]
        end = split + readings.distances.shape[0]
        rows, targets = np.empty((end, 2 * self.n)), np.empty(end)
        if not level_rows(
            jacobian, error, negated_gains, jx, readings.normals, owners, readings.distances,
            gain, safety_distance, rows[:split], targets[:split], rows[split:], targets[split:],
        ):  # fmt: skip
            raise invalid_owners(self.n, owners)
        if split == end:
            return Level(rows, targets)
        return Level(rows[:split], targets[:split], rows[split:], targets[split:])

    def checked_state(
        self, poses: np.ndarray, goal: np.ndarray | Sequence[float]
    ) -> tuple[np.ndarray, np.ndarray]:
        """Poses (n, 3) and goal (3,) as float arrays, checked to be finite.

        Raises:
            ValueError: for a wrong shape or a non-finite value, saying which.
        """
        poses, goal = self._state_arrays(poses, goal)
        finite = np.isfinite(poses)
        if np.count_nonzero(finite) != finite.size:  # cheaper than finite.all()
            bad = np.argwhere(~finite)[0]
            raise ValueError(f"poses[{bad[0]}] is not finite: {poses[bad[0]].tolist()}")
        if not all(map(math.isfinite, goal.tolist())):  # three floats: cheaper than numpy
            raise ValueError(f"goal is not finite: {goal.tolist()}")
        return poses, goal

    def _state_arrays(
        self, poses: np.ndarray, goal: np.ndarray | Sequence[float]
    ) -> tuple[np.ndarray, np.ndarray]:
        """Poses and goal as float arrays of the right shapes (the values are not checked)."""
        poses = np.asarray(poses, dtype=float)
        goal = np.asarray(goal, dtype=float)
        if poses.shape != self._pose_shape:
            raise ValueError(
                f"poses must have shape ({self.n}, 3) for the {self.n} robots of the shape, "
                f"got {poses.shape}"
            )
        if goal.shape != (3,):
            raise ValueError(f"goal must be a formation pose (x, y, psi), got shape {goal.shape}")
        return poses, goal


class TeamController(abc.ABC):
    """What every controller of the team holds: its tasks and its S1/S2 state machine.

    Args:
        shape: desired offset-point positions q_i in the formation frame [m], shape (n, 2).
        heading_weights: a_i defining the heading point, shape (n,), summing to 1, not all 1/n.
        params: geometry, limits, gains, safety distances and switching thresholds.
        edges: formation edge set, ``"complete"`` (paper), ``"minimal"`` or explicit pairs.
        stage: the starting stage (S1 by default; S2 when the payload starts mounted).

    Attributes:
        tasks: the team's tasks (:class:`TeamTasks`).
        stages: the stage machine.
        params, formation, navigation, n, wheel_limits, team_safety_distance: the tasks'.

    Raises:
        ValueError: for an invalid shape, weights or edge set (see the tasks).
    """

    def __init__(
        self,
        shape: np.ndarray | Sequence[Sequence[float]],
        heading_weights: np.ndarray | Sequence[float],
        params: ControllerParams | None = None,
        edges: Edges = "complete",
        stage: Stage = Stage.FORMING,
    ) -> None:
        self.tasks = TeamTasks(shape, heading_weights, params, edges)
        self.stages = StageMachine(self.tasks.params, stage)
        self.params = self.tasks.params
        self.formation = self.tasks.formation
        self.navigation = self.tasks.navigation
        self.n = self.tasks.n
        self.wheel_limits = self.tasks.wheel_limits
        self.team_safety_distance = self.tasks.team_safety_distance

    @property
    def stage(self) -> Stage:
        """The current stage."""
        return self.stages.stage

    def reset(self, stage: Stage = Stage.FORMING) -> None:
        """Return to ``stage`` (S1 by default), as at the start of a mission."""
        self.stages.reset(stage)

    @abc.abstractmethod
    def step(
        self,
        poses: np.ndarray,
        goal: np.ndarray | Sequence[float],
        individual: Proximity | None = None,
        team: Proximity | None = None,
    ) -> object:
        """Update the stage and compute the commands for the current state.

        Args:
            poses: robot centre poses (x, y, θ) [m, m, rad], shape (n, 3).
            goal: formation pose to reach (x, y, ψ) [m, m, rad] (used in S2).
            individual: obstacles sensed from each robot's offset point (S1).
            team: obstacles sensed from the centroid (S2).

        Returns:
            The commands and diagnostics (:class:`~hqp_env.control.controller.ControlOutput`).
        """


_NO_INDIVIDUAL = Proximity.empty(with_owners=True)
_NO_TEAM = Proximity.empty(with_owners=False)
