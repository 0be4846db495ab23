r"""The unicycle robot's geometry: its offset point and its wheels (docs/method.md §1 and §5).

Conventions: a pose is (x, y, θ) of the robot centre [m, m, rad]; a command is u = (v, ω)
[m/s, rad/s]; arrays of n robots have shape (n, 3) and (n, 2), and a stacked command vector is
u = (v_1, ω_1, ..., v_n, ω_n). The offset point, l ahead of the centre, is

.. math:: p_i = (x_i + l \cos θ_i,\; y_i + l \sin θ_i).

Wheel speeds, with b the full track and r the wheel radius:
ω_l = (v - b ω / 2) / r and ω_r = (v + b ω / 2) / r.

These relations are what the controller (:mod:`hqp_env.control`) and the world
(:mod:`hqp_env.world`) both assume of a robot. The controller's hot path evaluates the offset
points together with their Jacobian in one compiled pass
(:func:`hqp_env.control.rows.offset_kinematics`, the same arithmetic: numba's cache follows a
kernel's own file only, so the kernels that call each other stay in one file there).
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import types

from hqp_env.common.kernel_types import IN2, OUT2

__all__ = ["offset_points", "unicycle_from_wheel_speeds", "wheel_matrix", "wheel_speeds"]


def offset_points(poses: np.ndarray, offset_length: float) -> np.ndarray:
    """Offset points p_i [m], shape (n, 2), of robot poses of shape (n, 3), eq. (4).

    Raises:
        ValueError: for poses that are not of shape (n, 3).
    """
    poses = np.asarray(poses, dtype=np.float64)
    if poses.ndim != 2 or poses.shape[1] != 3:
        raise ValueError(f"poses must have shape (n, 3), got {poses.shape}")
    points = np.empty((poses.shape[0], 2))
    _offset_points(poses, offset_length, points)
    return points


# Compiled: the world and the simulation take the offset points every period, and numpy's
# element-wise cos and sin cost several microseconds more for a handful of robots.
@numba.njit(types.void(IN2, types.float64, OUT2), cache=True)
def _offset_points(poses, offset_length, points):
    """Writes p_i = (x_i + l cos θ_i, y_i + l sin θ_i) into ``points`` (n, 2)."""
    for i in range(poses.shape[0]):
        points[i, 0] = poses[i, 0] + offset_length * math.cos(poses[i, 2])
        points[i, 1] = poses[i, 1] + offset_length * math.sin(poses[i, 2])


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
