r"""The offset point's velocity Jacobian J_x (docs/method.md §1), for the controller.

With the conventions and the offset point of :mod:`hqp_env.common.unicycle`,

.. math:: \dot p_i = B(θ_i) u_i,
          \quad B(θ) = \begin{pmatrix} \cos θ & -l \sin θ \\ \sin θ & l \cos θ \end{pmatrix},
          \qquad J_x = \mathrm{blockdiag}(B(θ_1), \dots, B(θ_n)).

The offset points and J_x are computed together by the compiled kernel
:func:`hqp_env.control.rows.offset_kinematics`.
"""

from __future__ import annotations

import numpy as np

from hqp_env.control.rows import offset_kinematics

__all__ = ["OffsetKinematics", "offset_jacobian_blocks", "stacked_offset_jacobian"]


def offset_jacobian_blocks(theta: np.ndarray, offset_length: float) -> np.ndarray:
    """The blocks B(θ_i) of eq. (5), shape (n, 2, 2): ṗ_i = B(θ_i) (v_i, ω_i)."""
    c, s = np.cos(theta), np.sin(theta)
    blocks = np.empty((theta.shape[0], 2, 2))
    blocks[:, 0, 0] = c
    blocks[:, 0, 1] = -offset_length * s
    blocks[:, 1, 0] = s
    blocks[:, 1, 1] = offset_length * c
    return blocks


def stacked_offset_jacobian(theta: np.ndarray, offset_length: float) -> np.ndarray:
    """J_x = blockdiag(B(θ_1), ..., B(θ_n)), shape (2n, 2n), eq. (6): (ṗ_1, ..., ṗ_n) = J_x u."""
    poses = np.zeros((theta.shape[0], 3))
    poses[:, 2] = theta
    return OffsetKinematics(theta.shape[0], offset_length).evaluate(poses)[1]


class OffsetKinematics:
    """Offset points and J_x of n robots in one compiled pass, for the control loop.

    Args:
        n: number of robots.
        offset_length: l [m].
    """

    def __init__(self, n: int, offset_length: float) -> None:
        self.n = n
        self.offset_length = offset_length

    def evaluate(self, poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Offset points p_i [m], shape (n, 2), and J_x, shape (2n, 2n), of poses (n, 3)."""
        poses = _checked_poses(poses)
        n = poses.shape[0]
        points, jx = np.empty((n, 2)), np.empty((2 * n, 2 * n))
        offset_kinematics(poses, self.offset_length, points, jx)
        return points, jx


def _checked_poses(poses: np.ndarray) -> np.ndarray:
    """Poses as float64 of shape (n, 3), which the compiled kernel relies on."""
    poses = np.asarray(poses, dtype=np.float64)
    if poses.ndim != 2 or poses.shape[1] != 3:
        raise ValueError(f"poses must have shape (n, 3), got {poses.shape}")
    return poses
