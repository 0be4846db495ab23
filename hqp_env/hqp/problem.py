"""The data of a hierarchical QP: its levels and their validation."""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

__all__ = ["Level", "validated_problem"]


class Level(NamedTuple):
    """One priority level: minimise ||A x - b||² subject to C x <= d (paper eq. 23).

    Either pair may be absent: a level with only (C, d) asks for its inequalities alone, a
    level with only (A, b) for its objective alone. The inequalities are soft in the sense of
    docs/method.md §6: they hold whenever the levels above and the hard constraints allow,
    and otherwise their least-squares violation is taken, before ||A x - b||² is minimised.

    Attributes:
        A: objective matrix, shape (m, n_x).
        b: objective target, shape (m,).
        C: inequality matrix, shape (k, n_x).
        d: inequality bound, shape (k,).
    """

    A: np.ndarray | None = None
    b: np.ndarray | None = None
    C: np.ndarray | None = None
    d: np.ndarray | None = None


def _pair(
    matrix: object, vector: object, names: str, where: str
) -> tuple[np.ndarray | None, np.ndarray | None]:
    if matrix is None and vector is None:
        return None, None
    if matrix is None or vector is None:
        raise ValueError(f"{where}: give both {names} or neither")
    m = np.array(matrix, dtype=float)
    v = np.array(vector, dtype=float)
    if m.ndim != 2 or v.ndim != 1 or m.shape[0] != v.shape[0]:
        raise ValueError(
            f"{where}: {names} must be a matrix (k, n_x) and a vector (k,), got shapes "
            f"{m.shape} and {v.shape}"
        )
    if not (np.isfinite(m).all() and np.isfinite(v).all()):
        raise ValueError(f"{where}: {names} contain NaN or infinite entries")
    return m, v


def validated_problem(
    levels: Sequence[Level], G: object, h: object
) -> tuple[list[Level], np.ndarray | None, np.ndarray | None, int]:
    """Check shapes and values; return float copies of the levels, G, h and the variable count.

    Copies, so that the lazily computed reports see the problem as it was solved.

    Raises:
        ValueError: naming the level and the array that is wrong.
    """
    checked: list[Level] = []
    widths: list[tuple[str, int]] = []
    for k, level in enumerate(levels):
        if not isinstance(level, Level):
            raise ValueError(f"levels[{k}] must be a Level, got {type(level).__name__}")
        A, b = _pair(level.A, level.b, "A and b", f"levels[{k}]")
        C, d = _pair(level.C, level.d, "C and d", f"levels[{k}]")
        widths += [(f"levels[{k}].A", A.shape[1])] if A is not None else []
        widths += [(f"levels[{k}].C", C.shape[1])] if C is not None else []
        checked.append(Level(A, b, C, d))
    G_, h_ = _pair(G, h, "G and h", "hard constraints")
    if G_ is not None:
        widths.append(("G", G_.shape[1]))
    if not widths:
        raise ValueError("the problem has no matrix to tell the number of variables; add a level")
    n_x = widths[0][1]
    for name, width in widths:
        if width != n_x:
            raise ValueError(
                f"{name} has {width} columns but {widths[0][0]} has {n_x}; every matrix must "
                "act on the same variable vector"
            )
    return checked, G_, h_, n_x
