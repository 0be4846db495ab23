r"""Centroid and heading navigation (paper eqs. 11-16, docs/method.md §3).

With weights a_i (Σ a_i = 1, not all 1/n), w_i = a_i - 1/n, S = Σ w_i p_i and

.. math:: p_c = \frac1n \sum p_i, \qquad θ_c = \operatorname{atan2}(S_y, S_x),
          \qquad \frac{∂θ_c}{∂(x_j, y_j)} = \frac{w_j}{S_x^2 + S_y^2} (-S_y, S_x).

Formation-frame convention (*ours*, docs/method.md §3): the frame's origin is the centroid and
its yaw is ψ = θ_c - θ_0, θ_0 being θ_c of the desired shape. Goals are formation poses
(x, y, ψ) [m, m, rad]; the heading error is wrapped to (-π, π].
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from hqp_env.control.rows import navigation_rows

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
        #: Centred heading weights w_i = a_i - 1/n, shape (n,), read only.
        self.centred_weights = a - 1.0 / n
        self.centred_weights.setflags(write=False)
        if np.abs(self.centred_weights).max() < 1e-9:
            raise ValueError(
                "heading_weights are all 1/n, so the heading point is the centroid and the "
                "heading is undefined; weight the robots at the front more (e.g. a_1 = a_2 = 1/2)"
            )
        s = self.centred_weights @ q
        if np.hypot(s[0], s[1]) < 1e-9:
            raise ValueError(
                "with these heading_weights the heading point coincides with the centroid of "
                "the shape, so the heading is undefined; choose weights of robots on one side"
            )
        self.reference_heading = math.atan2(s[1], s[0])

    def formation_pose(self, points: np.ndarray) -> np.ndarray:
        """Formation pose (x_c, y_c, ψ) [m, m, rad] of offset points of shape (n, 2)."""
        return self._rows(points, _ORIGIN, with_jacobian=False)[1]  # the error to pose 0

    def error(self, points: np.ndarray, goal: np.ndarray) -> np.ndarray:
        """The error e of :meth:`evaluate` alone (without J_n), shape (3,)."""
        return self._rows(points, goal, with_jacobian=False)[1]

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
        return self._rows(points, goal, with_jacobian=True)

    def _rows(
        self, points: np.ndarray, goal: np.ndarray, with_jacobian: bool
    ) -> tuple[np.ndarray, np.ndarray]:
        """(J_n or no rows, e) by the compiled kernel, for checked points and goal."""
        points = np.asarray(points, dtype=np.float64)
        goal = np.asarray(goal, dtype=np.float64)
        if points.shape != (self.n, 2) or goal.shape != (3,):
            raise ValueError(
                f"points must have shape ({self.n}, 2) and the goal (3,), got {points.shape} "
                f"and {goal.shape}"
            )
        jacobian = np.empty((3, 2 * self.n) if with_jacobian else (0, 0))
        error = np.empty(3)
        navigation_rows(points, self.centred_weights, self.reference_heading, goal, jacobian, error)
        return jacobian, error


#: The goal whose error is the formation pose: (x_c - 0, y_c - 0, wrap(θ_c - θ_0 - 0)).
_ORIGIN = np.zeros(3)
