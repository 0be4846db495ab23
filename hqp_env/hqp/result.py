"""What a hierarchical solve returns."""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import NamedTuple

import numpy as np

from hqp_env.hqp.problem import Level

__all__ = ["ACTIVE_TOL", "HQPResult", "HQPStatus", "LevelReport", "SolveTrace"]


class HQPStatus(enum.Enum):
    """Outcome of a solve."""

    SOLVED = "solved"
    #: the hard constraints G x <= h admit no point.
    INFEASIBLE = "infeasible"
    #: piqp stopped without a solution (iteration limit, numerics), or LAPACK's SVD failed.
    FAILED = "failed"


@dataclass(frozen=True)
class LevelReport:
    """Diagnostics of one level at the returned x.

    Attributes:
        residual: ||A x - b|| (0 for a level without objective).
        violation: ||w*||, the least-squares violation of the level's inequalities
            (0 when they all hold).
        active: indices of the level's inequality rows at their (relaxed) bound.
        iterations: piqp iterations spent on this level (0 when solved in closed form).
    """

    residual: float
    violation: float
    active: np.ndarray
    iterations: int


class SolveTrace(NamedTuple):
    """What a solve leaves to compute its reports from, once they are asked for.

    Attributes:
        levels: the levels solved (validated arrays).
        violations: w* of each level.
        iterations: piqp iterations of each level.
        G, h: the hard constraints (``None`` when absent).
    """

    levels: tuple[Level, ...]
    violations: tuple[np.ndarray, ...]
    iterations: tuple[int, ...]
    G: np.ndarray | None
    h: np.ndarray | None


@dataclass(frozen=True)
class HQPResult:
    """Solution of a hierarchical QP.

    The per-level reports and the active hard rows are computed on first access (a control
    loop that only applies x does not pay for them).

    Attributes:
        x: the solution, the minimum-norm point among all optima; all NaN unless solved.
        status: see :class:`HQPStatus`.
        minimum_norm_iterations: piqp iterations of the final minimum-norm stage.
        message: why the solve failed; empty when solved.
        trace: the data the reports are computed from (``None`` unless solved).
    """

    x: np.ndarray
    status: HQPStatus
    minimum_norm_iterations: int = 0
    message: str = ""
    trace: SolveTrace | None = field(default=None, repr=False, compare=False)

    @property
    def success(self) -> bool:
        """True when ``status`` is SOLVED."""
        return self.status is HQPStatus.SOLVED

    @property
    def iterations(self) -> int:
        """Total piqp iterations over all levels and the minimum-norm stage."""
        spent = self.trace.iterations if self.trace is not None else ()
        return self.minimum_norm_iterations + sum(spent)

    @cached_property
    def levels(self) -> tuple[LevelReport, ...]:
        """One report per level, in priority order (empty unless solved)."""
        if self.trace is None:
            return ()
        t = self.trace
        return tuple(
            _report(level, self.x, w, spent)
            for level, w, spent in zip(t.levels, t.violations, t.iterations, strict=True)
        )

    @cached_property
    def active_hard(self) -> np.ndarray:
        """Indices of the hard rows of G at their bound."""
        if self.trace is None or self.trace.G is None:
            return _NO_ROWS
        return np.flatnonzero(self.trace.G @ self.x >= self.trace.h - ACTIVE_TOL)


#: A row within this of its bound is reported active.
ACTIVE_TOL = 1e-7
_NO_ROWS = np.zeros(0, dtype=np.intp)


def _report(level: Level, x: np.ndarray, w: np.ndarray, iterations: int) -> LevelReport:
    residual = 0.0
    if level.A is not None:
        r = level.A @ x - level.b
        residual = math.sqrt(r @ r)
    if level.C is None:
        return LevelReport(residual, 0.0, _NO_ROWS, iterations)
    active = np.flatnonzero(level.C @ x >= level.d + w - ACTIVE_TOL)
    return LevelReport(residual, math.sqrt(w @ w), active, iterations)
