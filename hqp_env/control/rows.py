r"""Compiled arithmetic of a control step: offset points, J_x, task rows and level rows.

The one implementation of the per-step formulas of :mod:`hqp_env.control.kinematics` and
:mod:`hqp_env.control.tasks` (see those modules for the maths); they call these kernels, and
:func:`step_rows` chains them for
:meth:`hqp_env.control.controller.TransportController.step`, so that a step needs one compiled
call. Units: metres, radians, seconds.

Every kernel writes its results into C-ordered float64 arrays that the caller allocates
(new ones at every step: the controller hands them on to the solver and to its outputs, which
keep them); inputs may have any strides and be read only. The signatures are explicit, so each
kernel is compiled once, and the kernels that call each other live in this one file: numba's
cache notices changes of a kernel's own file only.

Sums run in index order, without fused multiply-adds: the products J_f J_x and C J_x and the
centroid sums differ from numpy's BLAS results by round-off only.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Callable

import numba
import numpy as np
from numba import types

from hqp_env.common.kernel_types import IN1, IN2, INDEX1, INDEX2, OUT1, OUT2

__all__ = [
    "COINCIDENT_DISTANCE",
    "NO_OWNERS",
    "RowsStatus",
    "avoidance_rows",
    "formation_rows",
    "level_rows",
    "navigation_rows",
    "offset_kinematics",
    "step_rows",
    "times_offset_jacobian",
]

#: Two points closer than this [m] have no defined direction: their formation row is zero.
COINCIDENT_DISTANCE = 1e-9


class RowsStatus(enum.IntEnum):
    """Whether :func:`step_rows` could build the rows, or what was wrong with its input."""

    BUILT = 0
    NOT_FINITE = 1  # poses or goal
    INVALID_OWNER = 2  # an individual reading's owner is not a robot index


#: The heading row of J_n is zero where |S|² is below this [m²] (the heading is undefined).
_HEADING_DEFINED = 1e-18

_F = types.float64


#: The owners of team readings for :func:`avoidance_rows`: none (the centroid is queried).
NO_OWNERS = np.zeros(0, dtype=np.intp)


def _kernel(signature: types.Type) -> Callable[[Callable[..., object]], Callable[..., object]]:
    """``numba.njit`` for one signature, cached on disk (exact IEEE: no fastmath)."""
    return numba.njit(signature, cache=True)


@_kernel(types.void(IN2, _F, OUT2, OUT2))
def offset_kinematics(poses, offset_length, points, jx):
    """Offset points p_i = (x_i + l cos θ_i, y_i + l sin θ_i) [m] and J_x = blockdiag(B(θ_i)).

    B(θ) = [[cos θ, -l sin θ], [sin θ, l cos θ]]. Writes ``points`` (n, 2) and, unless it has
    no rows, ``jx`` (2n, 2n) in full (zeros off the blocks).
    """
    with_jx = jx.shape[0] > 0
    if with_jx:
        jx[:] = 0.0
    for i in range(poses.shape[0]):
        c, s = math.cos(poses[i, 2]), math.sin(poses[i, 2])
        points[i, 0] = poses[i, 0] + offset_length * c
        points[i, 1] = poses[i, 1] + offset_length * s
        if with_jx:
            k = 2 * i
            jx[k, k] = c
            jx[k, k + 1] = -offset_length * s
            jx[k + 1, k] = s
            jx[k + 1, k + 1] = offset_length * c


@_kernel(_F(IN2, INDEX2, IN1, OUT2, OUT1))
def formation_rows(points, edges, desired, jacobian, error):
    """Inter-distance errors e = d - d* [m] and, unless it has no rows, J_f; returns ||e||.

    For edge (i, j): d_ij = ||p_j - p_i||, and J_f's row holds -n_ij in the columns of p_i and
    n_ij in those of p_j, n_ij = (p_j - p_i) / d_ij (zero when d_ij < ``COINCIDENT_DISTANCE``).
    Pass desired distances of zero for the distances themselves.
    """
    with_jacobian = jacobian.shape[0] > 0
    if with_jacobian:
        jacobian[:] = 0.0
    total = 0.0
    for e in range(edges.shape[0]):
        i, j = edges[e, 0], edges[e, 1]
        dx = points[j, 0] - points[i, 0]
        dy = points[j, 1] - points[i, 1]
        distance = math.sqrt(dx * dx + dy * dy)
        error[e] = distance - desired[e]
        total += error[e] * error[e]
        if with_jacobian and distance >= COINCIDENT_DISTANCE:
            ux, uy = dx / distance, dy / distance
            jacobian[e, 2 * i] = -ux
            jacobian[e, 2 * i + 1] = -uy
            jacobian[e, 2 * j] = ux
            jacobian[e, 2 * j + 1] = uy
    return math.sqrt(total)


@numba.njit(cache=True)
def _wrap(angle):
    """An angle [rad] wrapped to (-π, π]."""
    return math.pi - (math.pi - angle) % (2.0 * math.pi)


@_kernel(types.void(IN2, IN1, _F, IN1, OUT2, OUT1))
def navigation_rows(points, weights, reference_heading, goal, jacobian, error):
    """Navigation error e = (p_c - p_d, wrap(θ_c - θ_0 - ψ_d)) and, unless it has no rows, J_n.

    p_c = Σ p_i / n, S = Σ w_i p_i with the centred heading weights w_i = a_i - 1/n,
    θ_c = atan2(S_y, S_x); goal = (x_d, y_d, ψ_d). J_n (3, 2n): 1/n in the x (row 0) and y
    (row 1) columns, and w_i (-S_y, S_x) / |S|² in row 2 (zero where |S|² <= 1e-18).
    """
    n = points.shape[0]
    share = 1.0 / n
    xc = yc = sx = sy = 0.0
    for i in range(n):
        xc += share * points[i, 0]
        yc += share * points[i, 1]
        sx += weights[i] * points[i, 0]
        sy += weights[i] * points[i, 1]
    error[0] = xc - goal[0]
    error[1] = yc - goal[1]
    error[2] = _wrap(math.atan2(sy, sx) - reference_heading - goal[2])
    if jacobian.shape[0] == 0:
        return
    jacobian[:] = 0.0
    s_sq = sx * sx + sy * sy
    for i in range(n):
        jacobian[0, 2 * i] = share
        jacobian[1, 2 * i + 1] = share
        if s_sq > _HEADING_DEFINED:
            jacobian[2, 2 * i] = weights[i] * (-sy / s_sq)
            jacobian[2, 2 * i + 1] = weights[i] * (sx / s_sq)


@_kernel(types.boolean(IN2, INDEX1, IN1, _F, _F, OUT2, OUT1))
def avoidance_rows(normals, owners, distances, gain, safety_distance, rows, bounds):
    """Avoidance rows C ṗ <= d of readings; returns False if an owner is not a robot index.

    Reading k gives -n_k^T ṗ_q <= λ (d_k - d_s) with its normal n_k and signed distance d_k:
    the query point q is robot ``owners[k]``'s offset point, or the centroid
    ṗ_c = Σ ṗ_i / n when ``owners`` is empty (team readings). ``rows`` (m, 2n) is written in
    full.
    """
    n = rows.shape[1] // 2
    rows[:] = 0.0
    team = owners.shape[0] == 0
    share = -1.0 / n
    for k in range(distances.shape[0]):
        bounds[k] = gain * (distances[k] - safety_distance)
        if team:
            for i in range(n):
                rows[k, 2 * i] = share * normals[k, 0]
                rows[k, 2 * i + 1] = share * normals[k, 1]
        else:
            owner = owners[k]
            if owner < 0 or owner >= n:
                return False
            rows[k, 2 * owner] = -normals[k, 0]
            rows[k, 2 * owner + 1] = -normals[k, 1]
    return True


@_kernel(types.void(IN2, IN2, OUT2))
def times_offset_jacobian(matrix, jx, product):
    """The product M J_x for the block-diagonal J_x (2n, 2n): rows in command space.

    Column pair i of the product is (M[:, 2i], M[:, 2i+1]) B(θ_i), B(θ_i) being J_x's
    diagonal block i; the off-block zeros of J_x are not visited.
    """
    for r in range(matrix.shape[0]):
        for k in range(0, matrix.shape[1], 2):
            a, b = matrix[r, k], matrix[r, k + 1]
            product[r, k] = a * jx[k, k] + b * jx[k + 1, k]
            product[r, k + 1] = a * jx[k, k + 1] + b * jx[k + 1, k + 1]


@_kernel(types.boolean(IN2, IN1, IN1, IN2, IN2, INDEX1, IN1, _F, _F, OUT2, OUT1, OUT2, OUT1))
def level_rows(
    jacobian, error, negated_gains, jx, normals, owners, distances, gain, safety_distance,
    A, b, C, d,
):  # fmt: skip
    """A level's rows in command space: min ||A u - b||² s.t. C u <= d.

    A = J J_x and b = -λ ⊙ e for a task (J, e) with gains λ (``negated_gains`` = -λ), and the
    avoidance rows of the readings times J_x (:func:`avoidance_rows`, whose result this
    returns).
    """
    times_offset_jacobian(jacobian, jx, A)
    for r in range(error.shape[0]):
        b[r] = negated_gains[r] * error[r]
    rows = np.empty((distances.shape[0], jx.shape[0]))
    valid = avoidance_rows(normals, owners, distances, gain, safety_distance, rows, d)
    times_offset_jacobian(rows, jx, C)
    return valid


@numba.njit(cache=True)
def _finite_state(poses, goal):
    """Whether every entry of the poses (n, 3) and of the goal (3,) is finite."""
    for i in range(poses.shape[0]):
        for k in range(3):
            if not math.isfinite(poses[i, k]):
                return False
    for k in range(3):
        if not math.isfinite(goal[k]):
            return False
    return True


@_kernel(
    types.Tuple((_F, types.int64))(
        IN2, IN1, IN2, INDEX1, IN1, IN2, IN1,
        INDEX2, IN1, IN1, _F, _F, IN1, IN1, _F, _F, _F, _F,
        OUT2, OUT1,
    )
)  # fmt: skip
def step_rows(
    poses, goal, individual_normals, individual_owners, individual_distances,
    team_normals, team_distances,
    edges, desired, weights, reference_heading, offset_length,
    formation_gains, navigation_gains,
    individual_gain, individual_safety, team_gain, team_safety,
    rows, targets,
):  # fmt: skip
    """Every task's rows of a control step, in one call; returns (||d - d*||, status).

    Evaluates the offset points and J_x (:func:`offset_kinematics`), J_f and d - d*
    (:func:`formation_rows`) and the navigation task (:func:`navigation_rows`), and writes
    (:func:`level_rows`, with the gains negated, -λ per row) the formation level with the
    individual avoidance rows and the navigation level with the team avoidance rows, one
    block after the other: for m edges and k_i individual and k_t team readings,

    - ``rows`` (m + k_i + 3 + k_t, 2n): A_f = J_f J_x, C_i J_x, A_n = J_n J_x, C_t J_x;
    - ``targets`` (same length): b_f = -λ_f (d - d*), d_i, b_n = -λ_n ⊙ e_n, d_t.

    The status is a :class:`RowsStatus`: ``NOT_FINITE`` for non-finite poses or goal and
    ``INVALID_OWNER`` for an individual reading's owner out of 0..n-1 (the outputs are then
    incomplete, and the norm is NaN).
    """
    if not _finite_state(poses, goal):
        return math.nan, RowsStatus.NOT_FINITE
    n, m = poses.shape[0], edges.shape[0]
    points, jx = np.empty((n, 2)), np.empty((2 * n, 2 * n))
    formation_jacobian, formation_error = np.empty((m, 2 * n)), np.empty(m)
    offset_kinematics(poses, offset_length, points, jx)
    norm = formation_rows(points, edges, desired, formation_jacobian, formation_error)
    split = m + individual_distances.shape[0]  # where the navigation level's rows start
    if not level_rows(
        formation_jacobian, formation_error, formation_gains, jx,
        individual_normals, individual_owners, individual_distances, individual_gain,
        individual_safety, rows[:m], targets[:m], rows[m:split], targets[m:split],
    ):  # fmt: skip
        return math.nan, RowsStatus.INVALID_OWNER
    navigation_jacobian, navigation_error = np.empty((3, 2 * n)), np.empty(3)
    navigation_rows(points, weights, reference_heading, goal, navigation_jacobian, navigation_error)
    level_rows(
        navigation_jacobian, navigation_error, navigation_gains, jx,
        team_normals, NO_OWNERS, team_distances, team_gain, team_safety,
        rows[split : split + 3], targets[split : split + 3],
        rows[split + 3 :], targets[split + 3 :],
    )  # fmt: skip
    return norm, RowsStatus.BUILT
