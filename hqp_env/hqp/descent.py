r"""The compiled closed-form descent through the levels of a hierarchical QP.

The solver's state between levels (docs/method.md §6, see :mod:`hqp_env.hqp.solver`) is a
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
solver whether the level first needs its violation settled or its QP solved by piqp.
:func:`violation_qp` and :func:`objective_qp` give those QPs in the free coordinates,
:func:`take_violation_point` and :func:`take_objective_point` move to their solutions, and the
next :func:`descend` finishes the level and goes on.

The problem is stacked: all objectives (A, b), all inequalities (C, d), hard rows first, and a
layout row per level with its row ranges (see ``A_START`` ... ``KIND``). One float array
``data`` holds the state's float arrays and then the problem's (see :func:`views`), so that each
call takes four arrays, ``data``, ``layout``, ``rows`` and ``state`` (numba's dispatch costs per
argument). The state:

- ``x`` (n_x,): the point \bar x.
- ``basis`` (n_x, n_x): rows 0..r-1 hold Nᵀ (unused while N = I, see ``IDENTITY``).
- ``bounds`` (rows of C,): the bound a kept row may reach.
- ``rows`` (rows of C,) int8: ``OPEN`` (not yet kept), ``KEPT`` or ``DROPPED`` (a violated
  row, an equality now).
- ``state`` int64: the entries ``LEVEL`` ... ``STARTED``; a zero state with ``HARD_ROWS``
  set starts a solve.
- ``step`` (n_x, n_x): the failed step's Vᵀ (r, r), whose rows \rho..r-1 span null(M).

The linear algebra is at the end: LAPACK's dgesdd (numba's ``np.linalg.svd``, scipy's LAPACK,
as the solver called it before it was compiled), and the products of the small matrices as
plain loops, summed in index order (a BLAS call costs more than the product at these sizes). It
lives in this module because numba's on-disk cache tracks a kernel's own source file only: a
kernel calling kernels of another module would keep running their old code after an edit.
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
    "combination",
    "copy_block",
    "copy_row",
    "data_size",
    "descend",
    "dot",
    "frobenius_norm",
    "load_rows",
    "objective_qp",
    "product",
    "rank",
    "svd",
    "take_objective_point",
    "take_violation_point",
    "times",
    "times_transposed",
    "views",
    "violation_qp",
]

#: An inequality row with C x - d <= this holds.
FEASIBILITY_TOL = 1e-9
#: Least slack [units of d] a level gets on every bound kept from above: a set narrower than
#: piqp's tolerance stalls it.
KEEP_SLACK = 1e-8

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
#: the number of hard rows (the first rows of C), set by the caller.
HARD_ROWS = 7
#: n_x, set by the caller.
VARIABLES = 8
#: 0 until :func:`descend` has set the state up (x = 0, N = I, the hard rows kept).
STARTED = 9
STATE_SIZE = 10

FRESH, SETTLED, STEPPED = 0, 1, 2
OPEN, KEPT, DROPPED = 0, 1, 2

# What :func:`descend` asks of the caller for level state[LEVEL].
DONE, SETTLE, SOLVE_QP = 0, 1, 2


def data_size(n_x, objective_rows, inequality_rows):
    """The length of the ``data`` array of a problem of these sizes (see :func:`views`)."""
    n, a, c = n_x, objective_rows, inequality_rows
    return n + 2 * n * n + c + a * n + a + c * n + c


@numba.njit(cache=True)
def views(data, layout, state):
    """The arrays in ``data``: x, basis, step, bounds (the state), then A, b, C, d (the problem).

    Sizes: n_x = state[VARIABLES], the objective and inequality rows the layout's last
    (A_STOP, C_STOP).
    """
    n, a, c = state[VARIABLES], layout[-1, A_STOP], layout[-1, C_STOP]
    x, start = data[:n], n
    basis, start = data[start : start + n * n].reshape((n, n)), start + n * n
    step, start = data[start : start + n * n].reshape((n, n)), start + n * n
    bounds, start = data[start : start + c], start + c
    A, start = data[start : start + a * n].reshape((a, n)), start + a * n
    b, start = data[start : start + a], start + a
    C, start = data[start : start + c * n].reshape((c, n)), start + c * n
    return x, basis, step, bounds, A, b, C, data[start : start + c]


@numba.njit(cache=True)
def load_rows(data, start, matrix, vector, order, objective_rows, G, h):
    """Stack a problem given as rows of one system into data[start:] (the A, b, C, d of views).

    The objectives' rows are ``matrix[order[:objective_rows]]`` (with ``vector``'s entries), the
    inequalities' are G's and then ``matrix[order[objective_rows:]]``: the solver's copy of
    a :class:`~hqp_env.hqp.blocks.BlockLevels`, in one call.
    """
    n = matrix.shape[1]
    at = start
    for k in range(objective_rows):
        copy_row(data, at, matrix[order[k]])
        at += n
    for k in range(objective_rows):
        data[at] = vector[order[k]]
        at += 1
    for i in range(G.shape[0]):
        copy_row(data, at, G[i])
        at += n
    for k in range(objective_rows, order.shape[0]):
        copy_row(data, at, matrix[order[k]])
        at += n
    for i in range(h.shape[0]):
        data[at] = h[i]
        at += 1
    for k in range(objective_rows, order.shape[0]):
        data[at] = vector[order[k]]
        at += 1


@numba.njit(cache=True)
def copy_row(data, at, row):
    """data[at : at + len(row)] = row, in a loop."""
    for j in range(row.shape[0]):
        data[at + j] = row[j]


@numba.njit(cache=True)
def descend(data, layout, rows, state):
    """Solve levels state[LEVEL], ... in closed form; stop at the first that needs piqp.

    Args:
        data: the state and the stacked problem (see :func:`views`): x, N, the step, the
            bounds (updated); A, b (every level's objective rows, stacked), C, d (every
            inequality row, stacked, the hard rows first).
        layout: int64 (levels, 5), per level its row ranges and ``KIND``.
        rows: each row's ``OPEN``, ``KEPT`` or ``DROPPED``, updated.
        state: the entries ``LEVEL`` ... ``STARTED``, updated.

    Returns:
        ``DONE`` after the last level; else ``SETTLE`` when level state[LEVEL]'s open rows do
        not hold at x (piqp must settle their least-squares violation), or ``SOLVE_QP`` when
        its closed-form step breaks an inequality (piqp must solve the level's QP; ``step``
        and state[RANK] hold the step's SVD).

    Raises:
        numpy.linalg.LinAlgError: if LAPACK's SVD does not converge.
    """
    x, basis, step, bounds, A, b, C, d = views(data, layout, state)
    if not state[STARTED]:
        _start(d, x, bounds, rows, state)
    for k in range(state[LEVEL], layout.shape[0]):
        state[LEVEL] = k
        kind, c0, c1 = layout[k, KIND], layout[k, C_START], layout[k, C_STOP]
        if state[PHASE] == STEPPED:  # piqp solved the objective: narrow by the step's null(M)
            r = state[FREE]
            kernel = np.empty((r - state[RANK], r))
            copy_block(kernel, step[state[RANK] : r, :r])
            _narrow(basis, state, kernel)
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
def _start(d, x, bounds, rows, state):
    """The state before the first level: x = 0, N = I, only the hard rows kept.

    The hard rows G x <= h may be reached up to ``FEASIBILITY_TOL``; x = 0 is feasible when
    every h_i >= -``FEASIBILITY_TOL``.
    """
    for i in range(x.shape[0]):
        x[i] = 0.0
    for i in range(rows.shape[0]):
        rows[i] = OPEN
    feasible = 1
    for i in range(state[HARD_ROWS]):
        rows[i] = KEPT
        bounds[i] = d[i] + FEASIBILITY_TOL
        if d[i] < -FEASIBILITY_TOL:
            feasible = 0
    state[LEVEL], state[PHASE], state[FREE], state[IDENTITY] = 0, FRESH, x.shape[0], 1
    state[FEASIBLE], state[AT_ORIGIN], state[STARTED] = feasible, 1, 1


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
        if rows[i] == OPEN and dot(C[i], x) > d[i] + FEASIBILITY_TOL:
            return False
    return True


@numba.njit(cache=True)
def _closed_form_step(A, b, C, d, level, x, basis, bounds, rows, state, step):
    """Take the level's least-squares step (module docstring) if it breaks no inequality.

    On success moves x, narrows N and returns True; else leaves the step's Vᵀ in ``step`` and
    ρ in state[RANK] (for the null space of the step piqp takes over) and returns False.
    """
    r = state[FREE]
    M, c, scale = _free_objective(A, b, level, x, basis, state)
    U, s, Vt = svd(M)
    rho = rank(s, scale)
    y = times(U.T[:rho], c)  # Uᵀc / σ on the first ρ singular directions
    for i in range(rho):
        y[i] /= s[i]
    z = combination(y, Vt[:rho])
    moved = _plus(x, z if state[IDENTITY] else combination(z, basis[:r]), 1.0)
    if not _admits(C, d, level[C_START], level[C_STOP], moved, bounds, rows):
        copy_block(step, Vt)
        state[RANK] = rho
        return False
    for i in range(x.shape[0]):
        x[i] = moved[i]
    state[FEASIBLE], state[AT_ORIGIN] = 1, 0
    _narrow(basis, state, Vt[rho:])
    return True


@numba.njit(cache=True)
def _admits(C, d, c0, c1, x, bounds, rows):
    """Whether x meets every kept bound and the open rows c0..c1-1 to the tolerance."""
    Cx = times(C, x)
    for i in range(Cx.shape[0]):
        if rows[i] == KEPT and Cx[i] > bounds[i]:
            return False
    for i in range(c0, c1):
        if rows[i] == OPEN and Cx[i] > d[i] + FEASIBILITY_TOL:
            return False
    return True


@numba.njit(cache=True)
def _narrow(basis, state, kernel):
    """Keep only the free directions N Kᵀ, K = ``kernel`` (r', r) with orthonormal rows."""
    r, kept = state[FREE], kernel.shape[0]
    if kept:
        copy_block(basis, kernel if state[IDENTITY] else product(kernel, basis[:r]))
    state[FREE], state[IDENTITY] = kept, 0


@numba.njit(cache=True)
def _free_objective(A, b, level, x, basis, state):
    """A level's objective in the free coordinates and the scale of its rank decisions.

    (M, c, ||A_k||_F) = (A_k N, b_k - A_k x, ||A_k||_F); (N, -x, ||I||_F) for the minimum norm.
    """
    n, r = x.shape[0], state[FREE]
    identity = state[IDENTITY] == 1
    if level[KIND] & MINIMUM_NORM:  # A = I, b = 0
        M = np.eye(n) if identity else _transposed(basis[:r])
        c = np.empty(n)
        for i in range(n):
            c[i] = -x[i]
        return M, c, math.sqrt(n)
    Ak, bk = A[level[A_START] : level[A_STOP]], b[level[A_START] : level[A_STOP]]
    M = Ak if identity else times_transposed(Ak, basis[:r])
    c = bk if state[AT_ORIGIN] else _plus(bk, times(Ak, x), -1.0)
    return M, c, frobenius_norm(Ak)


@numba.njit(cache=True)
def _free_rows(C, basis, state, selected, out, first):
    """Rows ``selected`` of C in the free coordinates, C_i N, into out[first:, :r]."""
    for row, i in enumerate(selected):
        for j in range(state[FREE]):
            out[first + row, j] = C[i, j] if state[IDENTITY] else dot(basis[j], C[i])


@numba.njit(cache=True)
def _plus(u, v, sign):
    """Return u + sign v (sign ±1), in a loop (cheaper to compile than numpy's ufunc)."""
    out = np.empty(u.shape[0])
    for i in range(u.shape[0]):
        out[i] = u[i] + sign * v[i]
    return out


@numba.njit(cache=True)
def _transposed(M):
    """Mᵀ as a C-ordered array."""
    out = np.empty((M.shape[1], M.shape[0]))
    for i in range(M.shape[0]):
        for j in range(M.shape[1]):
            out[j, i] = M[i, j]
    return out


@numba.njit(cache=True)
def _kept_slacks(C, d, x, state, selected):
    """Slacks d_i - C_i x of rows ``selected``, at least ``KEEP_SLACK`` once x is feasible.

    Rows active at x would otherwise leave piqp sets narrower than its tolerance, where its
    multipliers blow up and it does not converge. So each level may exceed a bound by at most
    ``KEEP_SLACK`` more than the level above: K levels keep every bound to (K + 1) KEEP_SLACK.
    """
    out = np.empty(selected.shape[0])
    for row, i in enumerate(selected):
        slack = d[i] - dot(C[i], x)
        out[row] = max(slack, KEEP_SLACK) if state[FEASIBLE] else slack
    return out


@numba.njit(cache=True)
def _rows_in(rows, start, stop, value):
    """Indices i in [start, stop) with rows[i] == value."""
    count = 0
    for i in range(start, stop):
        count += rows[i] == value
    out = np.empty(count, dtype=np.int64)
    count = 0
    for i in range(start, stop):
        if rows[i] == value:
            out[count] = i
            count += 1
    return out


@numba.njit(cache=True)
def objective_qp(data, layout, rows, state):
    """The QP of level state[LEVEL]'s objective, for piqp: min ½zᵀPz + qᵀz s.t. G z <= h.

    P = MᵀM and q = -Mᵀc (M, c: the objective in the free coordinates); G, h the level's open
    rows (which hold at x) and then the kept rows, in the free coordinates (see
    ``_kept_slacks``). Returns (P, q, G, h).
    """
    x, basis, _, _, A, b, C, d = views(data, layout, state)
    level = layout[state[LEVEL]]
    M, c, _ = _free_objective(A, b, level, x, basis, state)
    Mt = _transposed(M)
    own = _rows_in(rows, level[C_START], level[C_STOP], OPEN)
    selected = np.concatenate((own, _rows_in(rows, 0, rows.shape[0], KEPT)))
    G = np.empty((selected.shape[0], state[FREE]))
    _free_rows(C, basis, state, selected, G, 0)
    return times_transposed(Mt, Mt), -times(Mt, c), G, _kept_slacks(C, d, x, state, selected)


@numba.njit(cache=True)
def violation_qp(data, layout, rows, state):
    """The QP of level state[LEVEL]'s least-squares violation over (z, w), for piqp.

    min ||w||² s.t. C_k (x + N z) - w <= d_k and the kept rows (see ``_kept_slacks``), i.e.
    P = diag(0, I), q = 0, G = [[C_k N, -I], [C_S N, 0]], h = (d_k - C_k x, slacks). Returns
    (P, q, G, h).
    """
    x, basis, _, _, _, _, C, d = views(data, layout, state)
    level = layout[state[LEVEL]]
    own = np.arange(level[C_START], level[C_STOP])
    kept = _rows_in(rows, 0, rows.shape[0], KEPT)
    r, m = state[FREE], own.shape[0]
    P = np.zeros((r + m, r + m))
    G = np.zeros((m + kept.shape[0], r + m))
    h = np.empty(m + kept.shape[0])
    _free_rows(C, basis, state, own, G, 0)
    _free_rows(C, basis, state, kept, G, m)
    for i in range(m):
        P[r + i, r + i] = 1.0
        G[i, r + i] = -1.0
        h[i] = d[own[i]] - dot(C[own[i]], x)
    slacks = _kept_slacks(C, d, x, state, kept)
    for i in range(kept.shape[0]):
        h[m + i] = slacks[i]
    return P, np.zeros(r + m), G, h


@numba.njit(cache=True)
def _move(C, d, x, basis, bounds, rows, state, z):
    """Move to a point x + N z solved by piqp, which meets the kept rows to its tolerance.

    Each kept row's bound becomes max(d_i, C_i x) + ``FEASIBILITY_TOL``: a later closed-form
    step is taken when it exceeds no bound by more than the piqp point does (its round-off).
    """
    moved = _plus(x, z if state[IDENTITY] else combination(z, basis[: state[FREE]]), 1.0)
    for i in range(x.shape[0]):
        x[i] = moved[i]
    Cx = times(C, x)
    for i in range(Cx.shape[0]):
        if rows[i] == KEPT:
            bounds[i] = max(d[i], Cx[i]) + FEASIBILITY_TOL
    state[FEASIBLE], state[AT_ORIGIN] = 1, 0


@numba.njit(cache=True)
def take_objective_point(data, layout, rows, state, z):
    """Move to the optimum x + N z of :func:`objective_qp`.

    The next :func:`descend` narrows N by the level's null(M) and keeps its rows.
    """
    x, basis, _, bounds, _, _, C, d = views(data, layout, state)
    _move(C, d, x, basis, bounds, rows, state, z)
    state[PHASE] = STEPPED


@numba.njit(cache=True)
def take_violation_point(data, layout, rows, state, zw):
    """Move to the least-violation point of :func:`violation_qp` (its z = zw[:r]).

    Every minimiser has C_i x = d_i + w*_i on a violated row, so those rows become equalities:
    N shrinks to their null space (singular values below ``RANK_TOL`` ||C_k||_F count as zero)
    and they are ``DROPPED`` from the level's inequalities. Returns w*, with excesses within
    ``FEASIBILITY_TOL`` taken as 0.

    Raises:
        numpy.linalg.LinAlgError: if LAPACK's SVD does not converge.
    """
    x, basis, _, bounds, _, _, C, d = views(data, layout, state)
    level = layout[state[LEVEL]]
    c0, c1 = level[C_START], level[C_STOP]
    _move(C, d, x, basis, bounds, rows, state, zw[: state[FREE]])
    w = _plus(times(C[c0:c1], x), d[c0:c1], -1.0)
    for i in range(w.shape[0]):
        if w[i] > FEASIBILITY_TOL:
            rows[c0 + i] = DROPPED
        else:
            w[i] = 0.0
    violated = _rows_in(rows, c0, c1, DROPPED)
    if violated.shape[0]:
        M = np.empty((violated.shape[0], state[FREE]))
        _free_rows(C, basis, state, violated, M, 0)
        _, s, Vt = svd(M)
        _narrow(basis, state, Vt[rank(s, frobenius_norm(C[c0:c1])) :])
    state[PHASE] = SETTLED
    return w


# Dense linear algebra of the descent's small matrices.

#: Singular values below this fraction of a level's Frobenius norm are zero (rank decisions).
RANK_TOL = 1e-10


@numba.njit(cache=True)
def svd(M):
    """Full SVD M = U diag(s) Vᵀ by LAPACK's dgesdd; (I, [], I) for a matrix without entries."""
    m, r = M.shape
    if m == 0 or r == 0:
        return np.eye(m).T, np.zeros(0), np.eye(r)
    U, s, Vt = np.linalg.svd(M)
    return U, s, np.ascontiguousarray(Vt)  # its rows are sliced: C order keeps them contiguous


@numba.njit(cache=True)
def frobenius_norm(M):
    """||M||_F of a finite matrix, the largest |entry| m factored out: m sqrt(Σ (M_ij / m)²).

    No overflow at entries of 1e200 nor underflow at 1e-200, compiled or not.
    """
    largest = 0.0
    for i in range(M.shape[0]):
        for j in range(M.shape[1]):
            largest = max(largest, abs(M[i, j]))
    if largest == 0.0:
        return 0.0
    total = 0.0
    for i in range(M.shape[0]):
        for j in range(M.shape[1]):
            ratio = M[i, j] / largest
            total += ratio * ratio
    return largest * math.sqrt(total)


@numba.njit(cache=True)
def rank(s, scale):
    """How many singular values s exceed ``RANK_TOL * scale``."""
    tol = RANK_TOL * scale
    count = 0
    for value in s:
        if value > tol:
            count += 1
    return count


@numba.njit(cache=True)
def dot(u, v):
    """uᵀ v, summed in index order."""
    total = 0.0
    for i in range(u.shape[0]):
        total += u[i] * v[i]
    return total


@numba.njit(cache=True)
def times(M, v):
    """M v: the dot product of each row of M with v."""
    out = np.empty(M.shape[0])
    for i in range(M.shape[0]):
        out[i] = dot(M[i], v)
    return out


@numba.njit(cache=True)
def times_transposed(P, Q):
    """P Qᵀ: entry (i, j) is the dot product of rows P_i and Q_j."""
    out = np.empty((P.shape[0], Q.shape[0]))
    for i in range(P.shape[0]):
        for j in range(Q.shape[0]):
            out[i, j] = dot(P[i], Q[j])
    return out


@numba.njit(cache=True)
def combination(v, M):
    """vᵀ M = Σ_i v_i M_i: the rows of M combined, in index order."""
    out = np.zeros(M.shape[1])
    for i in range(M.shape[0]):
        for j in range(M.shape[1]):
            out[j] += v[i] * M[i, j]
    return out


@numba.njit(cache=True)
def product(P, Q):
    """P Q: row i is the combination of the rows of Q with the entries of P_i."""
    out = np.zeros((P.shape[0], Q.shape[1]))
    for i in range(P.shape[0]):
        for k in range(P.shape[1]):
            for j in range(Q.shape[1]):
                out[i, j] += P[i, k] * Q[k, j]
    return out


@numba.njit(cache=True)
def copy_block(target, source):
    """target[:m, :n] = source (m, n), in loops (cheaper to compile than a slice assignment)."""
    for i in range(source.shape[0]):
        for j in range(source.shape[1]):
            target[i, j] = source[i, j]
