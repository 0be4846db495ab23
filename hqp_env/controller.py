r"""The paper's controller: Table I's two stacks and the S1/S2 state machine.

Stage S1 (forming, no payload)::

    level 1: min ||J_f J_x u + λ_f (d - d*)||²  s.t. individual avoidance
    hard:    J_lim u <= ω_lim

Stage S2 (carrying)::

    level 1: min ||J_f J_x u + λ_f (d - d*)||²
    level 2: min ||J_n J_x u + (λ_p (p_c - p_d), λ_θ wrap(θ_c - θ_d))||²  s.t. team avoidance
    hard:    J_lim u <= ω_lim

u is the minimum-norm optimum of the last level. The controller starts in S1 (unless told
otherwise), switches to S2 when ||d - d*|| < ``carry_threshold`` and back to S1 when
||d - d*|| > ``reform_threshold``. If the solver fails, the safe command u = 0 (stop, always
within the wheel limits) is returned and ``ControlOutput.fallback`` is set.

:meth:`TransportController.track` follows an outside reference command u_ref (a learned
policy's, say) as closely as the formation allows, with the stage's obstacle rows and the
wheel limits kept: it replaces the navigation level (S2) by::

    level 1: the formation level of the step (in S1 with its individual avoidance rows)
    level 2: min ||u - u_ref||²  s.t. the step's team avoidance rows (S2)
    hard:    J_lim u <= ω_lim

The HQP's own command u is an optimum of that stack when u_ref = u (it is optimal for level 1
and meets the obstacle rows as well as any optimum can), so ``track(output, output.commands)``
returns u itself.

A step builds both stacks' rows in one compiled call
(:func:`hqp_env.control_rows.step_rows`); :meth:`TransportController.observe` and the level
methods, which the baselines use, chain the same kernels.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal, NamedTuple

import numpy as np

from hqp_env.control_rows import INVALID_OWNER, NO_OWNERS, level_rows, step_rows
from hqp_env.frozen import unchecked
from hqp_env.hqp import HQPResult, HQPSolver, HQPStatus, Level
from hqp_env.kinematics import OffsetKinematics
from hqp_env.params import ControllerParams
from hqp_env.tasks import FormationTask, NavigationTask, Proximity, wheel_limit_constraints
from hqp_env.tasks.obstacles import check_team, invalid_owners, owner_indices

__all__ = ["ControlOutput", "Stage", "TeamState", "TransportController"]


class Stage(enum.Enum):
    """Behaviour state of Table I."""

    FORMING = "S1"
    CARRYING = "S2"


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


@dataclass(frozen=True)
class ControlOutput:
    """One control step's command and diagnostics.

    Attributes:
        commands: (v, ω) per robot [m/s, rad/s], shape (n, 2).
        stage: the stage whose stack produced the command.
        formation_error: ||d - d*|| [m] at the step's state.
        result: the HQP's result (status, per-level residuals, violations, active rows);
            ``None`` from a controller that solves no HQP (a baseline).
        fallback: True when the solver failed and the safe zero command was returned.
        levels: the stack that was solved, highest priority first (wheel limits aside).
    """

    commands: np.ndarray
    stage: Stage
    formation_error: float
    result: HQPResult | None
    fallback: bool
    levels: tuple[Level, ...] = ()


class TransportController:
    """The HQP controller for n robots carrying a payload pinned at their offset points.

    Args:
        shape: desired offset-point positions q_i in the formation frame [m], shape (n, 2).
        heading_weights: a_i defining the heading point, shape (n,), summing to 1, not all 1/n.
        params: geometry, limits, gains, safety distances and switching thresholds.
        edges: formation edge set, ``"complete"`` (paper), ``"minimal"`` (2n - 3 edges) or
            explicit pairs.
        stage: the starting stage (S1 by default; S2 when the payload starts mounted).

    The parameters, and ``team_safety_distance`` derived from them, are read once, here.

    Raises:
        ValueError: for an invalid shape, weights or edge set (see the tasks).
    """

    def __init__(
        self,
        shape: np.ndarray | Sequence[Sequence[float]],
        heading_weights: np.ndarray | Sequence[float],
        params: ControllerParams | None = None,
        edges: Literal["complete", "minimal"] | Sequence[Sequence[int]] = "complete",
        stage: Stage = Stage.FORMING,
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
        # The rows of the wheel limits' G and G flattened (the solver's stacking, every step).
        self._hard = (self.wheel_limits[0].shape[0], self.wheel_limits[0].ravel())
        if p.team_safety_distance is None:
            self.team_safety_distance = self.formation.radius + p.individual_safety_distance
        else:
            self.team_safety_distance = p.team_safety_distance
        self._kinematics = OffsetKinematics(self.n, p.offset_length)
        self._pose_shape = (self.n, 3)
        # -λ per row of the formation and navigation objectives: b = -λ ⊙ e.
        self._formation_gains = np.full(self.formation.edges.shape[0], -p.formation_gain)
        self._navigation_gains = -np.array([p.position_gain, p.position_gain, p.heading_gain])
        # step_rows's arguments after the readings.
        self._step_model = (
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
        self._identity = np.eye(2 * self.n)  # the tracking level's A (read only)
        self._identity.setflags(write=False)
        self.solver = HQPSolver()
        self.stage = stage

    def reset(self, stage: Stage = Stage.FORMING) -> None:
        """Return to ``stage`` (S1 by default), as at the start of a mission."""
        self.stage = stage

    def step(
        self,
        poses: np.ndarray,
        goal: np.ndarray | Sequence[float],
        individual: Proximity | None = None,
        team: Proximity | None = None,
    ) -> ControlOutput:
        """Update the stage and compute the commands for the current state.

        Args:
            poses: robot centre poses (x, y, θ) [m, m, rad], shape (n, 3).
            goal: formation pose to reach (x, y, ψ) [m, m, rad] (used in S2).
            individual: obstacles sensed from each robot's offset point (S1).
            team: obstacles sensed from the centroid (S2).

        Returns:
            The commands and diagnostics; see :class:`ControlOutput`.

        Raises:
            ValueError: for poses or goal of the wrong shape or with non-finite values, or
                readings that are not individual (with robot owners) or team ones.
        """
        poses, goal = self._state_arrays(poses, goal)
        individual = _NO_INDIVIDUAL if individual is None else individual
        team = _NO_TEAM if team is None else team
        owners = owner_indices(individual, self.n)
        check_team(team)
        # Both levels' rows in one block each (new at every step: the solver's result and the
        # output keep them): A_f, C_i, A_n, C_t and b_f, d_i, b_n, d_t.
        m = self._formation_gains.shape[0]
        split = m + individual.distances.shape[0]
        end = split + 3 + team.distances.shape[0]
        rows, targets = np.empty((end, 2 * self.n)), np.empty(end)
        error_norm = step_rows(
            poses, goal, individual.normals, owners, individual.distances,
            team.normals, team.distances, *self._step_model, rows, targets,
        )  # fmt: skip
        if error_norm < 0.0:  # a code of step_rows: say what is wrong
            if error_norm == INVALID_OWNER:
                raise invalid_owners(self.n, owners)
            self._checked_state(poses, goal)
        self._switch_stage(error_norm)
        # The levels, and the problem stacked as the solver's descent takes it: the objectives'
        # rows (A, then b), then the inequalities' (the wheel limits first).
        G, h = self.wheel_limits
        G_rows, G_flat = self._hard
        n_x = 2 * self.n
        A_f, b_f = rows[:m], targets[:m]
        if self.stage is Stage.FORMING:
            C_i, d_i = rows[m:split], targets[m:split]
            if split == m:
                levels = (_level(A_f, b_f),)
                key = (n_x, G_rows, m, -1)
                problem = [A_f.ravel(), b_f, G_flat, h]
            else:
                levels = (_level(A_f, b_f, C_i, d_i),)
                key = (n_x, G_rows, m, split - m)
                problem = [A_f.ravel(), b_f, G_flat, C_i.ravel(), h, d_i]
        else:
            A_n, b_n = rows[split : split + 3], targets[split : split + 3]
            C_t, d_t = rows[split + 3 : end], targets[split + 3 : end]
            if end == split + 3:
                levels = (_level(A_f, b_f), _level(A_n, b_n))
                key = (n_x, G_rows, m, -1, 3, -1)
                problem = [A_f.ravel(), A_n.ravel(), b_f, b_n, G_flat, h]
            else:
                levels = (_level(A_f, b_f), _level(A_n, b_n, C_t, d_t))
                key = (n_x, G_rows, m, -1, 3, end - split - 3)
                problem = [A_f.ravel(), A_n.ravel(), b_f, b_n, G_flat, C_t.ravel(), h, d_t]
        result = self.solver._solve_stacked(levels, G, h, key, problem)
        return self._output(result, levels, error_norm)

    def observe(self, poses: np.ndarray, goal: np.ndarray | Sequence[float]) -> TeamState:
        """Check the state, evaluate the kinematics and the formation, and update the stage.

        The first half of :meth:`step`, shared with the baselines' control laws.

        Raises:
            ValueError: for poses or goal of the wrong shape or with non-finite values.
        """
        poses, goal = self._checked_state(poses, goal)
        points, jx = self._kinematics.evaluate(poses)
        formation_jacobian, formation_error, error_norm = self.formation.evaluate_with_norm(points)
        self._switch_stage(error_norm)
        return TeamState(poses, points, jx, formation_jacobian, formation_error, error_norm, goal)

    def formation_level(self, state: TeamState, individual: Proximity | None) -> Level:
        """Min ||J_f J_x u + λ_f (d - d*)||², with the individual avoidance rows in S1."""
        if self.stage is not Stage.FORMING or individual is None:
            individual = _NO_INDIVIDUAL
        return self._level(
            state.formation_jacobian, state.formation_error, self._formation_gains, state.jx,
            individual, owner_indices(individual, self.n), self.params.individual_avoidance_gain,
            self.params.individual_safety_distance,
        )  # fmt: skip

    def navigation_level(self, state: TeamState, team: Proximity | None) -> Level:
        """Min ||J_n J_x u + (λ_p (p_c - p_d), λ_θ wrap(θ_c - θ_d))||², team rows if any."""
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
        """A task's level (:func:`~hqp_env.control_rows.level_rows`) with the readings' rows."""
        split = error.shape[0]
        end = split + readings.distances.shape[0]
        rows, targets = np.empty((end, 2 * self.n)), np.empty(end)
        if not level_rows(
            jacobian, error, negated_gains, jx, readings.normals, owners, readings.distances,
            gain, safety_distance, rows[:split], targets[:split], rows[split:], targets[split:],
        ):  # fmt: skip
            raise invalid_owners(self.n, owners)
        return _block_level(rows, targets, 0, split, end)

    def track(self, output: ControlOutput, reference: np.ndarray) -> ControlOutput:
        """The command closest to ``reference`` that keeps the step's formation optimum.

        Solves the stack of the module docstring: the formation level of ``output``'s step,
        then min ||u - u_ref||² under the step's team avoidance rows (S2), with the wheel
        limits hard. The formation, the obstacle rows and the wheel limits are met as well as
        by the HQP's own command, whatever the reference.

        Args:
            output: this controller's output for the current state (from :meth:`step`).
            reference: the command to follow, (v, ω) per robot [m/s, rad/s], shape (n, 2).

        Returns:
            The tracked command and its diagnostics; ``output`` itself when the reference is
            its own command (the stack's optimum, see the module docstring).

        Raises:
            ValueError: for a reference of the wrong shape or with non-finite values, or an
                output without its stack.
        """
        reference = np.asarray(reference, dtype=float)
        finite = np.count_nonzero(np.isfinite(reference)) == reference.size  # cheaper than all()
        if reference.shape != (self.n, 2) or not finite:
            raise ValueError(
                f"reference must be a finite (v, ω) per robot, shape ({self.n}, 2); got shape "
                f"{reference.shape}"
            )
        if not output.levels:
            raise ValueError("output has no stack to track in; pass an output of step()")
        commands = output.commands
        if commands.shape == reference.shape and not np.count_nonzero(reference != commands):
            return output  # np.array_equal, at less than half its cost
        team = output.levels[1] if len(output.levels) > 1 else Level()  # S2: its team rows
        tracking = Level(self._identity, reference.reshape(2 * self.n), team.C, team.d)
        return self._solved((output.levels[0], tracking), output.formation_error)

    def _solved(self, levels: tuple[Level, ...], error_norm: float) -> ControlOutput:
        result = self.solver.solve(levels, *self.wheel_limits, check=False)
        return self._output(result, levels, error_norm)

    def _output(
        self, result: HQPResult, levels: tuple[Level, ...], error_norm: float
    ) -> ControlOutput:
        solved = result.status is HQPStatus.SOLVED
        commands = result.x.reshape(self.n, 2).copy() if solved else np.zeros((self.n, 2))
        return unchecked(
            ControlOutput,
            commands=commands,
            stage=self.stage,
            formation_error=error_norm,
            result=result,
            fallback=not solved,
            levels=levels,
        )

    def _switch_stage(self, error_norm: float) -> None:
        if self.stage is Stage.FORMING and error_norm < self.params.carry_threshold:
            self.stage = Stage.CARRYING
        elif self.stage is Stage.CARRYING and error_norm > self.params.reform_threshold:
            self.stage = Stage.FORMING

    def _state_arrays(
        self, poses: np.ndarray, goal: np.ndarray | Sequence[float]
    ) -> tuple[np.ndarray, np.ndarray]:
        """Poses and goal as float arrays of the right shapes (the kernel checks the values)."""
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

    def _checked_state(
        self, poses: np.ndarray, goal: np.ndarray | Sequence[float]
    ) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`_state_arrays`, with the values checked to be finite."""
        poses, goal = self._state_arrays(poses, goal)
        finite = np.isfinite(poses)
        if np.count_nonzero(finite) != finite.size:  # cheaper than finite.all()
            bad = np.argwhere(~finite)[0]
            raise ValueError(f"poses[{bad[0]}] is not finite: {poses[bad[0]].tolist()}")
        if not all(map(math.isfinite, goal.tolist())):  # three floats: cheaper than numpy
            raise ValueError(f"goal is not finite: {goal.tolist()}")
        return poses, goal


def _block_level(rows: np.ndarray, targets: np.ndarray, start: int, split: int, end: int) -> Level:
    """The level of rows[start:end]: the objective (A, b) up to ``split``, then (C, d) if any."""
    if split == end:
        return _level(rows[start:end], targets[start:end])
    return _level(rows[start:split], targets[start:split], rows[split:end], targets[split:end])


def _level(
    A: np.ndarray, b: np.ndarray, C: np.ndarray | None = None, d: np.ndarray | None = None
) -> Level:
    """``Level(A, b, C, d)``, without the generated __new__ (every control period)."""
    return tuple.__new__(Level, (A, b, C, d))


_NO_INDIVIDUAL = Proximity.empty(with_owners=True)
_NO_TEAM = Proximity.empty(with_owners=False)
