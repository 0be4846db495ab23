r"""Levels given as row blocks of one stacked system, the form a task-row builder produces.

A builder that writes every task's rows into one matrix, block after block (the controller's
:meth:`~hqp_env.control.team.TeamTasks.rows`), describes a stack by which blocks each level
takes: block k is ``rows[bounds[k]:bounds[k + 1]]`` with ``targets[bounds[k]:bounds[k + 1]]``,
and level j of ``plan`` is

.. math::
    \min \|R_o x - t_o\|^2 \quad \text{s.t.} \quad R_{s_1} x \le t_{s_1}, \dots

for its objective block o (or none) and its inequality blocks s_1, ... (a block without rows
is left out). :class:`BlockLevels` is a sequence of :class:`~hqp_env.hqp.problem.Level`, whose
arrays are views of the stacked rows, so it goes wherever levels go. The solver also reads
the blocks themselves (:meth:`~hqp_env.hqp.HQPSolver.solve`): it copies each level's rows
into its workspace in one compiled call, without building the levels.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator, Sequence
from typing import overload

import numpy as np

from hqp_env.hqp.problem import Level

__all__ = ["BlockLevels", "LevelBlocks"]

LevelBlocks = tuple[int | None, tuple[int, ...]]
"""A level as blocks: its objective's block index (or None) and its inequality blocks'."""


class BlockLevels(Sequence[Level]):
    """The levels of ``plan`` over the row blocks of (``rows``, ``targets``) (module docstring).

    Args:
        rows: the blocks' matrices stacked, shape (r, n_x).
        targets: their vectors stacked, shape (r,).
        bounds: block k is rows ``bounds[k]:bounds[k + 1]``; non-decreasing, from 0 to r.
        plan: per level, its objective block (or None) and its inequality blocks.

    Nothing is checked or copied here (a control loop builds one per step):
    :meth:`check_blocks` checks the bounds and the plan, and the solver calls it once per plan
    and bounds, and at every ``check=True`` solve, which checks the levels as any others.
    """

    __slots__ = ("bounds", "plan", "rows", "targets")

    def __init__(
        self,
        rows: np.ndarray,
        targets: np.ndarray,
        bounds: tuple[int, ...],
        plan: tuple[LevelBlocks, ...],
    ) -> None:
        self.rows = rows
        self.targets = targets
        self.bounds = bounds
        self.plan = plan

    def __len__(self) -> int:
        return len(self.plan)

    @overload
    def __getitem__(self, index: int) -> Level: ...

    @overload
    def __getitem__(self, index: slice) -> tuple[Level, ...]: ...

    def __getitem__(self, index: int | slice) -> Level | tuple[Level, ...]:
        if isinstance(index, slice):
            return tuple(self._level(blocks) for blocks in self.plan[index])
        return self._level(self.plan[index])

    def __iter__(self) -> Iterator[Level]:
        return (self._level(blocks) for blocks in self.plan)

    def __repr__(self) -> str:
        return f"BlockLevels(plan={self.plan}, bounds={self.bounds})"

    def check_blocks(self) -> None:
        """Raise ValueError unless the bounds cover the rows and the plan names their blocks.

        The bounds must rise from 0 to the number of rows (and targets), never falling; each
        level must name blocks 0 .. len(bounds) - 2 only.
        """
        bounds, r = self.bounds, self.rows.shape[0]
        rising = all(low <= high for low, high in itertools.pairwise(bounds))
        if not bounds or bounds[0] != 0 or bounds[-1] != r or not rising or r != len(self.targets):
            raise ValueError(
                f"BlockLevels' bounds must rise from 0 to the {r} rows (and as many targets, "
                f"got {len(self.targets)}); got {bounds}"
            )
        blocks = range(len(bounds) - 1)
        for k, (objective, sets) in enumerate(self.plan):
            named = ((objective,) if objective is not None else ()) + tuple(sets)
            if not all(isinstance(b, (int, np.integer)) and b in blocks for b in named):
                raise ValueError(
                    f"BlockLevels' level {k} names blocks {named}, but the bounds give blocks "
                    f"0..{len(bounds) - 2}"
                )

    def row_ranges(self) -> list[tuple[tuple[int, int] | None, list[tuple[int, int]]]]:
        """Per level, its objective's row range (or None) and its inequalities' non-empty ones."""
        return [self._ranges(blocks) for blocks in self.plan]

    def _ranges(self, blocks: LevelBlocks) -> tuple[tuple[int, int] | None, list[tuple[int, int]]]:
        objective, sets = blocks
        bounds = self.bounds
        spans = [(bounds[k], bounds[k + 1]) for k in sets]
        objective_span = None if objective is None else (bounds[objective], bounds[objective + 1])
        return objective_span, [(start, end) for start, end in spans if end > start]

    def _level(self, blocks: LevelBlocks) -> Level:
        objective, spans = self._ranges(blocks)
        rows, targets = self.rows, self.targets
        A = b = C = d = None
        if objective is not None:
            A, b = rows[objective[0] : objective[1]], targets[objective[0] : objective[1]]
        if len(spans) == 1:  # one set (as in Table I): views of its rows
            ((start, end),) = spans
            C, d = rows[start:end], targets[start:end]
        elif spans:
            C = np.vstack([rows[start:end] for start, end in spans])
            d = np.concatenate([targets[start:end] for start, end in spans])
        return Level(A, b, C, d)
