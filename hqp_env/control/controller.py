r"""The paper's controller: Table I's stacks on the HQP solver, and the S1/S2 state machine.

With the paper's table (:data:`~hqp_env.control.table.TABLE_I`), stage S1 (forming, no
payload)::

    level 1: min ||J_f J_x u + λ_f (d - d*)||²  s.t. individual avoidance
    hard:    J_lim u <= ω_lim

Stage S2 (carrying)::

    level 1: min ||J_f J_x u + λ_f (d - d*)||²
    level 2: min ||J_n J_x u + (λ_p (p_c - p_d), λ_θ wrap(θ_c - θ_d))||²  s.t. team avoidance
    hard:    J_lim u <= ω_lim

u is the minimum-norm optimum of the last level. The controller reads the stacks from its
table, so another table gives another controller (:mod:`hqp_env.control.table`). It starts
in S1 (unless told otherwise), switches to S2 when ||d - d*|| < ``carry_threshold`` and back
to S1 when ||d - d*|| > ``reform_threshold`` (:mod:`hqp_env.control.stages`). If the solver
fails, the safe command u = 0 (stop, always within the wheel limits) is returned and
``ControlOutput.fallback`` is set.

:meth:`TransportController.track` follows an outside reference command u_ref (a learned
policy's, say) as closely as the formation allows, with the stage's obstacle rows and the
wheel limits kept: it keeps the step's levels above the navigation task and replaces the
navigation objective by min ||u - u_ref||², with the navigation level's inequalities (a stage
without navigation gets it as its last level). With Table I::

    level 1: the formation level of the step (in S1 with its individual avoidance rows)
    level 2: min ||u - u_ref||²  s.t. the step's team avoidance rows (S2)
    hard:    J_lim u <= ω_lim

The HQP's own command u is an optimum of that stack when u_ref = u (it is optimal for level 1
and meets the obstacle rows as well as any optimum can), so ``track(output, output.commands)``
returns u itself.

A step builds every task's rows in one compiled call (:meth:`TeamTasks.rows
<hqp_env.control.team.TeamTasks.rows>`) and solves the stack through the solver's public
:meth:`~hqp_env.hqp.HQPSolver.solve`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from hqp_env.common.params import ControllerParams
from hqp_env.common.proximity import Proximity
from hqp_env.control.stages import Stage
from hqp_env.control.table import TABLE_I, TaskLevel, checked_table
from hqp_env.control.team import BLOCKS, Edges, TeamController, TeamState
from hqp_env.hqp import HQPResult, HQPSolver, HQPStatus, Level

__all__ = ["ControlOutput", "Stage", "TeamState", "TransportController"]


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
        levels: the stack that was solved, highest priority first (wheel limits aside): a
            sequence of :class:`~hqp_env.hqp.Level`.
    """

    commands: np.ndarray
    stage: Stage
    formation_error: float
    result: HQPResult | None
    fallback: bool
    levels: Sequence[Level] = ()


class TransportController(TeamController):
    """The HQP controller for n robots carrying a payload pinned at their offset points.

    Args:
        shape: desired offset-point positions q_i in the formation frame [m], shape (n, 2).
        heading_weights: a_i defining the heading point, shape (n,), summing to 1, not all 1/n.
        params: geometry, limits, gains, safety distances and switching thresholds.
        edges: formation edge set, ``"complete"`` (paper), ``"minimal"`` (2n - 3 edges) or
            explicit pairs.
        stage: the starting stage (S1 by default; S2 when the payload starts mounted).
        table: each stage's levels (:mod:`hqp_env.control.table`); the paper's Table I by
            default.

    The parameters, and ``team_safety_distance`` derived from them, are read once, here.

    Raises:
        ValueError: for an invalid shape, weights, edge set or table (see the tasks and
            :func:`~hqp_env.control.table.checked_table`).
    """

    def __init__(
        self,
        shape: np.ndarray | Sequence[Sequence[float]],
        heading_weights: np.ndarray | Sequence[float],
        params: ControllerParams | None = None,
        edges: Edges = "complete",
        stage: Stage = Stage.FORMING,
        table: Mapping[Stage, Sequence[TaskLevel]] = TABLE_I,
    ) -> None:
        super().__init__(shape, heading_weights, params, edges, stage)
        self.table = checked_table(table)
        # Each stage's levels as indices of the tasks' row blocks (objective, inequality sets).
        self._plans = {
            stage: tuple(
                (
                    None if level.task is None else BLOCKS.index(level.task),
                    tuple(BLOCKS.index(name) for name in level.inequalities),
                )
                for level in levels
            )
            for stage, levels in self.table.items()
        }
        self._identity = np.eye(2 * self.n)  # the tracking level's A (read only)
        self._identity.setflags(write=False)
        self.solver = HQPSolver()

    def step(
        self,
        poses: np.ndarray,
        goal: np.ndarray | Sequence[float],
        individual: Proximity | None = None,
        team: Proximity | None = None,
    ) -> ControlOutput:
        """Update the stage and solve its stack (arguments: :meth:`TeamController.step`).

        Returns:
            The commands and diagnostics; see :class:`ControlOutput`.

        Raises:
            ValueError: for poses or goal of the wrong shape or with non-finite values, or
                readings that are not individual (with robot owners) or team ones.
        """
        rows = self.tasks.rows(poses, goal, individual, team)
        stage = self.stages.update(rows.error_norm)
        return self._solved(rows.levels(self._plans[stage]), rows.error_norm)

    def track(self, output: ControlOutput, reference: np.ndarray) -> ControlOutput:
        """The command closest to ``reference`` that keeps the step's higher levels' optima.

        Solves the stack of the module docstring: the levels of ``output``'s step above its
        navigation task, then min ||u - u_ref||² under that level's inequalities, with the
        wheel limits hard. The formation, the obstacle rows and the wheel limits are met as
        well as by the HQP's own command, whatever the reference.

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
        tasks = [level.task for level in self.table[output.stage]]
        above = tasks.index("navigation") if "navigation" in tasks else len(tasks)
        kept = output.levels[above] if above < len(tasks) else Level()
        tracking = Level(self._identity, reference.reshape(2 * self.n), kept.C, kept.d)
        return self._solved((*output.levels[:above], tracking), output.formation_error)

    def _solved(self, levels: Sequence[Level], error_norm: float) -> ControlOutput:
        """Solve ``levels`` under the wheel limits; the zero command if the solver fails."""
        result = self.solver.solve(levels, *self.wheel_limits, check=False)
        solved = result.status is HQPStatus.SOLVED
        commands = result.x.reshape(self.n, 2).copy() if solved else np.zeros((self.n, 2))
        return ControlOutput(commands, self.stage, error_norm, result, not solved, levels)
