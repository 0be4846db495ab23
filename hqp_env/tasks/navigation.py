r"""Centroid and heading navigation (paper eqs. 11-16, method.md section 3).

With weights a_i (Σ a_i = 1, not all 1/n), w_i = a_i - 1/n, S = Σ w_i p_i and

.. math:: p_c = \frac1n \sum p_i, \qquad θ_c = \operatorname{atan2}(S_y, S_x),
          \qquad \frac{∂θ_c}{∂(x_j, y_j)} = \frac{w_j}{S_x^2 + S_y^2} (-S_y, S_x).

Formation-frame convention (*ours*, method.md section 3): the frame's origin is the centroid and
its yaw is ψ = θ_c - θ_0, θ_0 being θ_c of the desired shape. Goals are formation poses
(x, y, ψ) [m, m, rad]; the heading error is wrapped to (-π, π].
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

__all__ = ["NavigationTask", "wrap_angle"]


def wrap_angle(angle: np.ndarray | float) -> np.ndarray | float:
    """Wrap an angle [rad] to (-π, π]."""
    return np.pi - np.mod(np.pi - angle, 2.0 * np.pi)


class NavigationTask:
    """Navigation of the formation pose (centroid and heading) to a goal pose.

    Args:
        heading_weights: a_i, shape (n,), summing to 1 and not all equal to 1/n.
        reference_shape: desired offset-point positions q_i [m], shape (n, 2), whose heading
            θ_0 defines ψ = 0.

    Raises:
        ValueError: if the weights do not sum to 1, are all 1/n (the heading is then
            undefined), or do not match the shape, or if the weights give the shape no heading.
    """

    def __init__(
        self,
        heading_weights: np.ndarray | Sequence[float],
        reference_shape: np.ndarray | Sequence[Sequence[float]],
    ) -> None:
        a = np.array(heading_weights, dtype=float)
        q = np.asarray(reference_shape, dtype=float)
        if a.ndim != 1 or q.ndim != 2 or q.shape != (a.shape[0], 2):
            raise ValueError(
                f"heading_weights (shape {a.shape}) must give one weight per shape point "
                f"(shape {q.shape})"
            )
        n = a.shape[0]
        if not np.all(np.isfinite(a)):
            raise ValueError(f"heading_weights must be finite, got {a.tolist()}")
        if abs(a.sum() - 1.0) > 1e-9:
            raise ValueError(
                f"heading_weights must sum to 1, got sum {a.sum():.12g}; divide them by their sum"
            )
        self.n = n
        a.setflags(write=False)
        self.heading_weights = a
        self._w = a - 1.0 / n
        if np.abs(self._w).max() < 1e-9:
            raise ValueError(
                "heading_weights are all 1/n, so the heading point is the centroid and the "
                "heading is undefined; weight the robots at the front more (e.g. a_1 = a_2 = 1/2)"
            )
        s = self._w @ q
        if np.hypot(s[0], s[1]) < 1e-9:
            raise ValueError(
                "with these heading_weights the heading point coincides with the centroid of "
                "the shape, so the heading is undefined; choose weights of robots on one side"
            )
        self.reference_heading = math.atan2(s[1], s[0])
        # Rows (1/n, ..., 1/n) and w: (p_c, S) = moments @ points.
        self._moments = np.vstack((np.full(n, 1.0 / n), self._w))
        self._w_pairs = np.repeat(self._w[:, None], 2, axis=1)
        self._jacobian = np.zeros((3, 2 * n))
        self._jacobian[0, 0::2] = 1.0 / n
        self._jacobian[1, 1::2] = 1.0 / n

    def formation_pose(self, points: np.ndarray) -> np.ndarray:
        """Formation pose (x_c, y_c, ψ) [m, m, rad] of offset points of shape (n, 2)."""
        (xc, yc), (sx, sy) = (self._moments @ points).tolist()
        return np.array([xc, yc, _wrap(math.atan2(sy, sx) - self.reference_heading)])

    def error(self, points: np.ndarray, goal: np.ndarray) -> np.ndarray:
        """The error e of :meth:`evaluate` alone (without J_n), shape (3,)."""
        return self._error((self._moments @ points).tolist(), goal)

    def evaluate(self, points: np.ndarray, goal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Jacobian and error of the task.

        Args:
            points: offset points p_i [m], shape (n, 2).
            goal: formation pose to reach (x_d, y_d, ψ_d) [m, m, rad].

        Returns:
            ``(J_n, e)``: J_n of shape (3, 2n) with (ṗ_c, θ̇_c) = J_n ṗ, and
            e = (p_c - p_d, wrap(ψ - ψ_d)), shape (3,). Where S = 0 (the heading is undefined)
            the heading row is zero.
        """
        moments = (self._moments @ points).tolist()
        sx, sy = moments[1]
        s_sq = sx * sx + sy * sy
        jacobian = self._jacobian.copy()
        if s_sq > 1e-18:
            np.multiply(self._w_pairs, (-sy / s_sq, sx / s_sq), out=jacobian[2].reshape(self.n, 2))
        return jacobian, self._error(moments, goal)

    def _error(self, moments: list[list[float]], goal: np.ndarray) -> np.ndarray:
        """The error e from the rows (p_c, S) of ``moments @ points``."""
        (xc, yc), (sx, sy) = moments
        gx, gy, gpsi = goal.tolist()
        heading_error = _wrap(math.atan2(sy, sx) - self.reference_heading - gpsi)
        return np.array([xc - gx, yc - gy, heading_error])


def _wrap(angle: float) -> float:
    """wrap_angle for a Python float (cheaper than the numpy ufuncs)."""
    return math.pi - (math.pi - angle) % (2.0 * math.pi)
