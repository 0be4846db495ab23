"""Small dense linear algebra for the compiled descent: LAPACK's SVD, rank, products.

The SVD is LAPACK's dgesdd (numba's ``np.linalg.svd``, scipy's LAPACK, as the solver called
it before it was compiled). The products of the descent's small matrices are plain loops, summed
in index order: a BLAS call costs more than the product at these sizes.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = [
    "RANK_TOL",
    "combination",
    "copy_block",
    "dot",
    "product",
    "rank",
    "svd",
    "times",
    "times_transposed",
]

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
