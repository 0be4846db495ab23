r"""The compiled closed-form descent through the levels of a hierarchical QP.

The solver's state between levels (method.md section 6, see :mod:`hqp_env.hqp.solver`) is a
point \bar x, an orthonormal basis N (n_x, r) of the directions that keep the optima above, and
the inequalities kept so far with the bound each may reach. Level k's closed-form step is

.. math::
    M = A_k N, \quad c = b_k - A_k \bar x, \quad M = U \Sigma V^\top, \quad
    z = V_{:\rho} \Sigma_{:\rho}^{-1} U_{:\rho}^\top c, \quad x = \bar x + N z,

with \rho the number of singular values above ``RANK_TOL`` times ||A_k||_F: the minimum-norm
least-squares step. It is the level's exact optimum when x satisfies every kept inequality
(C_i x <= its bound) and the level's own rows (C_i x <= d_i + ``FEASIBILITY_TOL``); then N
becomes N V_{\rho:} and the level's rows are kept with bound d_i + ``FEASIBILITY_TOL``. The final
minimum-norm stage is the step of A = I, b = 0 (M = N, c = -\bar x).

:func:`descend` takes such steps level after level and stops where one fails, telling the
solver whether the level first needs its violation settled or its QP solved by piqp;
:func:`move` and :func:`narrow_to_null_space` are the state updates of those piqp stages, and
the next :func:`descend` finishes the level and goes on.

The problem is stacked in a few arrays: all objectives (A, b), all inequalities (C, d), hard
rows first, and a layout row per level with its row ranges (see ``A_START`` ... ``KIND``).
The state lives in arrays the caller allocates once per solve:

- ``x`` (n_x,): the point \bar x.
- ``basis`` (n_x, n_x): rows 0..r-1 hold Nᵀ (unused while N = I, see ``IDENTITY``).
- ``bounds`` (rows of C,): the bound a kept row may reach.
- ``rows`` (rows of C,) int8: ``OPEN`` (not yet kept), ``KEPT`` or ``DROPPED`` (a violated
  row, an equality now).
- ``state`` int64: the entries ``LEVEL`` ... ``RANK``.
- ``step`` (n_x, n_x): the failed step's Vᵀ (r, r), whose rows \rho..r-1 span null(M).

Products go through BLAS (numba's ``@``) and the SVD through LAPACK's dgesdd (numba's
``np.linalg.svd``), both scipy's, as the solver called them before it was compiled.
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = [
    "DONE",
    "FEASIBILITY_TOL",
    "RANK_TOL",
    "SETTLE",
    "SOLVE_QP",
    "descend",
    "move",
    "narrow_to_null_space",
]

#: An inequality row with C x - d <= this holds.
FEASIBILITY_TOL = 1e-9
#: Singular values below this fraction of a level's Frobenius norm are zero (rank decisions).
RANK_TOL = 1e-10

# Columns of a layout row: the level's rows [A_START, A_STOP) of A, [C_START, C_STOP) of C.
A_START, A_STOP, C_START, C_STOP, KIND = 0, 1, 2, 3, 4
# KIND bits: the level has an objective, has inequalities, is the final min ||x||² (A = I).
HAS_OBJECTIVE, HAS_INEQUALITIES, MINIMUM_NORM = 1, 2, 4

# Entries of ``state``.
#: the level being solved (the layout's row count once done).
LEVEL = 0
#: where the level stands: ``FRESH``, ``SETTLED`` (its violation settled by piqp, its violated
#: rows ``DROPPED``) or ``STEPPED`` (its objective solved by piqp and moved to).
PHASE = 1
#: r, the number of free directions.
FREE = 2
#: 1 while N = I (no level has fixed a direction).
IDENTITY = 3
#: 1 while x satisfies the kept rows.
FEASIBLE = 4
#: 1 while x is still the starting point 0.
AT_ORIGIN = 5
#: ρ, the rank of the last step's M (the first ρ rows of ``step`` span its row space).
RANK = 6
STATE_SIZE = 7

FRESH, SETTLED, STEPPED = 0, 1, 2
OPEN, KEPT, DROPPED = 0, 1, 2

# What :func:`descend` asks of the caller for level state[LEVEL].
DONE, SETTLE, SOLVE_QP = 0, 1, 2


@numba.njit(cache=True)
def descend(A, b, C, d, layout, x, basis, bounds, rows, state, step):
    """Solve levels state[LEVEL], ... in closed form; stop at the first that needs piqp.

    Args:
        A: every level's objective matrix, stacked (rows, n_x).
        b: their targets, stacked.
        C: every inequality row, stacked (rows, n_x): the hard rows first.
        d: their bounds.
        layout: int64 (levels, 5), per level its row ranges and ``KIND``.
        x: the point, updated.
        basis: Nᵀ in its first r rows, updated.
        bounds: the kept rows' bounds, updated.
        rows: each row's ``OPEN``, ``KEPT`` or ``DROPPED``, updated.
        state: the entries ``LEVEL`` ... ``RANK``, updated.
        step: receives each step's Vᵀ (r, r).

    Returns:
        ``DONE`` after the last level; else ``SETTLE`` when level state[LEVEL]'s open rows do
        not hold at x (piqp must settle their least-squares violation), or ``SOLVE_QP`` when
        its closed-form step breaks an inequality (piqp must solve the level's QP; ``step``
        and state[RANK] hold the step's SVD).

    Raises:
        numpy.linalg.LinAlgError: if LAPACK's SVD does not converge.
    """
    for k in range(state[LEVEL], layout.shape[0]):
        state[LEVEL] = k
        kind, c0, c1 = layout[k, KIND], layout[k, C_START], layout[k, C_STOP]
        if state[PHASE] == STEPPED:  # piqp solved the objective: narrow by the step's null(M)
            r = state[FREE]
            _narrow(basis, state, np.ascontiguousarray(step[state[RANK] : r, :r]))
        elif state[FREE] and kind & (HAS_OBJECTIVE | MINIMUM_NORM):
            if not _closed_form_step(A, b, C, d, layout[k], x, basis, bounds, rows, state, step):
                return _piqp_stage(C, d, kind, c0, c1, x, rows, state)
        elif kind & HAS_INEQUALITIES and state[PHASE] == FRESH:
            if not (state[FEASIBLE] and _open_rows_hold(C, d, c0, c1, x, rows)):
                return SETTLE
        for i in range(c0, c1):
            if rows[i] == OPEN:
                rows[i] = KEPT
                bounds[i] = d[i] + FEASIBILITY_TOL
        state[PHASE] = FRESH
    state[LEVEL] = layout.shape[0]
    return DONE


@numba.njit(cache=True)
def _piqp_stage(C, d, kind, c0, c1, x, rows, state):
    """What a level whose closed-form step failed needs from piqp.

    ``SETTLE`` first, unless its open rows hold at x (or were settled), else ``SOLVE_QP``.
    """
    if kind & HAS_INEQUALITIES and state[PHASE] == FRESH:
        if not (state[FEASIBLE] and _open_rows_hold(C, d, c0, c1, x, rows)):
            return SETTLE
    return SOLVE_QP


@numba.njit(cache=True)
def _open_rows_hold(C, d, c0, c1, x, rows):
    """Whether the open rows c0..c1-1 satisfy C_i x <= d_i + ``FEASIBILITY_TOL`` at x."""
    for i in range(c0, c1):
        if rows[i] == OPEN and C[i] @ x > d[i] + FEASIBILITY_TOL:
            return False
    return True


@numba.njit(cache=True)
def _closed_form_step(A, b, C, d, level, x, basis, bounds, rows, state, step):
    """Take the level's least-squares step (module docstring) if it breaks no inequality.

    Leaves the step's Vᵀ in ``step`` and ρ in state[RANK] either way; on success moves x,
    narrows N and returns True.
    """
    n, r = x.shape[0], state[FREE]
    identity = state[IDENTITY] == 1
    N = basis[:r].T
    if level[KIND] & MINIMUM_NORM:  # A = I, b = 0: M = N, c = -x
        M = np.eye(n) if identity else np.ascontiguousarray(N)
        c = -x
        scale = math.sqrt(n)
    else:
        Ak, bk = A[level[A_START] : level[A_STOP]], b[level[A_START] : level[A_STOP]]
        M = Ak if identity else Ak @ N
        c = bk.copy() if state[AT_ORIGIN] else bk - Ak @ x
        scale = np.linalg.norm(Ak)  # BLAS's dnrm2 scales as it sums: no overflow at 1e200
    U, s, Vt = _svd(M)
    rank = _rank(s, scale)
    z = ((c @ U)[:rank] / s[:rank]) @ Vt[:rank]
    moved = x + (z if identity else N @ z)
    step[:r, :r] = Vt
    state[RANK] = rank
    if not _admits(C, d, level[C_START], level[C_STOP], moved, bounds, rows):
        return False
    x[:] = moved
    state[FEASIBLE], state[AT_ORIGIN] = 1, 0
    _narrow(basis, state, Vt[rank:])
    return True


@numba.njit(cache=True)
def _admits(C, d, c0, c1, x, bounds, rows):
    """Whether x meets every kept bound and the open rows c0..c1-1 to the tolerance."""
    Cx = C @ x
    for i in range(Cx.shape[0]):
        if rows[i] == KEPT and Cx[i] > bounds[i]:
            return False
    for i in range(c0, c1):
        if rows[i] == OPEN and Cx[i] > d[i] + FEASIBILITY_TOL:
            return False
    return True


@numba.njit(cache=True)
def _svd(M):
    """Full SVD M = U diag(s) Vᵀ by LAPACK's dgesdd; (I, [], I) for a matrix without entries."""
    m, r = M.shape
    if m == 0 or r == 0:
        return np.eye(m).T, np.zeros(0), np.eye(r)
    U, s, Vt = np.linalg.svd(M)
    return U, s, np.ascontiguousarray(Vt)  # its rows are sliced: C order keeps them contiguous


@numba.njit(cache=True)
def _rank(s, scale):
    """How many singular values s exceed ``RANK_TOL * scale``."""
    tol = RANK_TOL * scale
    count = 0
    for value in s:
        if value > tol:
            count += 1
    return count


@numba.njit(cache=True)
def _narrow(basis, state, kernel):
    """Keep only the free directions N Kᵀ, K = ``kernel`` (r', r) with orthonormal rows."""
    r, kept = state[FREE], kernel.shape[0]
    if kept:
        basis[:kept] = kernel if state[IDENTITY] else kernel @ basis[:r]
    state[FREE], state[IDENTITY] = kept, 0


@numba.njit(cache=True)
def move(C, d, x, basis, bounds, rows, state, z):
    """Move to a point x + N z solved by piqp, which meets the kept rows to its tolerance.

    Each kept row's bound becomes max(d_i, C_i x) + ``FEASIBILITY_TOL``: a later closed-form
    step is taken when it exceeds no bound by more than the piqp point does (its round-off).
    """
    x += z if state[IDENTITY] else basis[: state[FREE]].T @ z
    Cx = C @ x
    for i in range(Cx.shape[0]):
        if rows[i] == KEPT:
            bounds[i] = max(d[i], Cx[i]) + FEASIBILITY_TOL
    state[FEASIBLE], state[AT_ORIGIN] = 1, 0


@numba.njit(cache=True)
def narrow_to_null_space(M, scale, basis, state):
    """Keep only the free directions along which M (·, r) is zero: N ← N null(M).

    Singular values of M below ``RANK_TOL * scale`` count as zero.

    Raises:
        numpy.linalg.LinAlgError: if LAPACK's SVD does not converge.
    """
    _, s, Vt = _svd(M)
    _narrow(basis, state, Vt[_rank(s, scale) :])
