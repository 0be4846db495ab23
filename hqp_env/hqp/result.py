"""What a hierarchical solve returns."""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np

__all__ = ["HQPResult", "HQPStatus", "LevelReport"]


class HQPStatus(enum.Enum):
    """Outcome of a solve."""

    SOLVED = "solved"
    #: the hard constraints G x <= h admit no point.
    INFEASIBLE = "infeasible"
    #: piqp stopped without a solution (iteration limit, numerics).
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


@dataclass(frozen=True)
class HQPResult:
    """Solution of a hierarchical QP.

    Attributes:
        x: the solution, the minimum-norm point among all optima; all NaN unless solved.
        status: see :class:`HQPStatus`.
        levels: one report per level, in priority order (empty unless solved).
        active_hard: indices of the hard rows of G at their bound.
        minimum_norm_iterations: piqp iterations of the final minimum-norm stage.
        message: why the solve failed; empty when solved.
    """

    x: np.ndarray
    status: HQPStatus
    levels: tuple[LevelReport, ...]
    active_hard: np.ndarray
    minimum_norm_iterations: int = 0
    message: str = ""

    @property
    def success(self) -> bool:
        """True when ``status`` is SOLVED."""
        return self.status is HQPStatus.SOLVED

    @property
    def iterations(self) -> int:
        """Total piqp iterations over all levels and the minimum-norm stage."""
        return self.minimum_norm_iterations + sum(report.iterations for report in self.levels)
