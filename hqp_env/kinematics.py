r"""Unicycle kinematics of the offset point and of the wheels (docs/method.md §1 and §5).

Conventions: a pose is (x, y, θ) of the robot centre [m, m, rad]; a command is u = (v, ω)
[m/s, rad/s]; arrays of n robots have shape (n, 3) and (n, 2), and a stacked command vector is
u = (v_1, ω_1, ..., v_n, ω_n). The offset point is

.. math:: p_i = (x_i + l \cos θ_i,\; y_i + l \sin θ_i), \qquad \dot p_i = B(θ_i) u_i,
          \quad B(θ) = \begin{pmatrix} \cos θ & -l \sin θ \\ \sin θ & l \cos θ \end{pmatrix}.

Wheel speeds, with b the full track and r the wheel radius:
ω_l = (v - b ω / 2) / r and ω_r = (v + b ω / 2) / r.

The offset points and J_x are computed by the compiled kernel
:func:`hqp_env.control_rows.offset_kinematics`.
"""

from __future__ import annotations

import numpy as np

from hqp_env.control_rows import offset_kinematics

__all__ = [
    "OffsetKinematics",
    "offset_jacobian_blocks",
    "offset_points",
    "stacked_offset_jacobian",
    "unicycle_from_wheel_speeds",
    "wheel_matrix",
    "wheel_speeds",
]


def offset_points(poses: np.ndarray, offset_length: float) -> np.ndarray:
    """Offset points p_i [m], shape (n, 2), of robot poses of shape (n, 3), eq. (4)."""
    poses = _checked_poses(poses)
    points = np.empty((poses.shape[0], 2))
    offset_kinematics(poses, offset_length, points, _NO_JACOBIAN)
    return points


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


def wheel_matrix(wheel_radius: float, track_width: float) -> np.ndarray:
    """W with (ω_l, ω_r) = W (v, ω), eq. (21): W = [[1, -b/2], [1, b/2]] / r, shape (2, 2)."""
    half = 0.5 * track_width
    return np.array([[1.0, -half], [1.0, half]]) / wheel_radius


def wheel_speeds(commands: np.ndarray, wheel_radius: float, track_width: float) -> np.ndarray:
    """Wheel angular speeds (ω_l, ω_r) [rad/s], shape (n, 2), of commands (v, ω), eq. (21)."""
    return commands @ wheel_matrix(wheel_radius, track_width).T


def unicycle_from_wheel_speeds(
    wheels: np.ndarray, wheel_radius: float, track_width: float
) -> np.ndarray:
    """Commands (v, ω) [m/s, rad/s], shape (n, 2), of wheel speeds (ω_l, ω_r): eq. (21) inverted."""
    left, right = wheels[:, 0], wheels[:, 1]
    return np.column_stack(
        (0.5 * wheel_radius * (left + right), wheel_radius * (right - left) / track_width)
    )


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


#: The J_x argument of ``offset_kinematics`` that asks for the points alone.
_NO_JACOBIAN = np.empty((0, 0))


def _checked_poses(poses: np.ndarray) -> np.ndarray:
    """Poses as float64 of shape (n, 3), which the compiled kernel relies on."""
    poses = np.asarray(poses, dtype=np.float64)
    if poses.ndim != 2 or poses.shape[1] != 3:
        raise ValueError(f"poses must have shape (n, 3), got {poses.shape}")
    return poses
