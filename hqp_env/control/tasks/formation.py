r"""Rigid formation from inter-distances (paper eqs. 7-10, docs/method.md §2).

For an edge (i, j), d_ij = ||p_j - p_i|| and

.. math:: \dot d_{ij} = -n_{ij} \dot p_i + n_{ij} \dot p_j, \qquad n_{ij} = (p_j - p_i)^T / d_{ij}.

Stacking the rows over the edge set gives J_f (m x 2n); the task is
J_f ṗ = -λ_f (d - d*), with the desired distances d* taken from a desired shape.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal

import numpy as np

from hqp_env.control.rows import formation_rows

__all__ = ["FormationTask", "complete_edges", "minimally_rigid_edges"]


def complete_edges(n: int) -> np.ndarray:
    """All n(n-1)/2 pairs (i, j), i < j, in the paper's order (12, 13, ..., 34), shape (m, 2)."""
    i, j = np.triu_indices(n, k=1)
    return np.column_stack((i, j))


def minimally_rigid_edges(shape: np.ndarray) -> np.ndarray:
    """A minimally rigid edge set of 2n - 3 edges for the given shape (Henneberg type I).

    Starting from the edge (0, 1), every further point k joins the two earlier points that are
    nearest to it in the shape and not collinear with it, which keeps the framework
    infinitesimally rigid.

    Args:
        shape: desired points q_i [m], shape (n, 2), n >= 2.

    Returns:
        Edges (i, j), shape (2n - 3, 2).

    Raises:
        ValueError: if some point is collinear with every pair of earlier points.
    """
    n = shape.shape[0]
    edges = [(0, 1)]
    for k in range(2, n):
        earlier = np.argsort(np.linalg.norm(shape[:k] - shape[k], axis=1), kind="stable")
        pair = _first_non_collinear_pair(shape, k, earlier)
        if pair is None:
            raise ValueError(
                f"shape point {k} {shape[k].tolist()} is collinear with all earlier points; "
                "a minimally rigid edge set needs a non-collinear shape (use edges='complete' "
                "or reorder the points)"
            )
        edges.extend((min(a, k), max(a, k)) for a in pair)
    return np.array(edges, dtype=np.intp)


def _first_non_collinear_pair(
    shape: np.ndarray, k: int, candidates: np.ndarray
) -> tuple[int, int] | None:
    scale = float(np.ptp(shape, axis=0).max())
    for first_rank, a in enumerate(candidates):
        for b in candidates[first_rank + 1 :]:
            u, w = shape[a] - shape[k], shape[b] - shape[k]
            if abs(u[0] * w[1] - u[1] * w[0]) > 1e-6 * scale**2:
                return int(a), int(b)
    return None


class FormationTask:
    """Inter-distance formation task: evaluates J_f and d - d* on the offset points.

    Args:
        shape: desired offset-point positions q_i in the formation frame [m], shape (n, 2).
        edges: ``"complete"`` (all pairs, the paper's choice), ``"minimal"`` (a minimally rigid
            set of 2n - 3 edges, for large n) or an explicit sequence of index pairs.

    Raises:
        ValueError: for fewer than two points, coincident points, bad edges, or an edge set
            that does not make the shape rigid.
    """

    def __init__(
        self,
        shape: np.ndarray | Sequence[Sequence[float]],
        edges: Literal["complete", "minimal"] | Sequence[Sequence[int]] = "complete",
    ) -> None:
        q = np.array(shape, dtype=float)
        if q.ndim != 2 or q.shape[1] != 2 or q.shape[0] < 2:
            raise ValueError(f"shape must be an (n, 2) array with n >= 2, got shape {q.shape}")
        if not np.all(np.isfinite(q)):
            raise ValueError("shape contains non-finite coordinates")
        gaps = np.linalg.norm(q[:, None, :] - q[None, :, :], axis=2)
        gaps[np.diag_indices(q.shape[0])] = np.inf
        if gaps.min() < 1e-6:
            i, j = np.unravel_index(np.argmin(gaps), gaps.shape)
            raise ValueError(
                f"shape points {i} and {j} coincide at {q[i].tolist()}; every robot needs its "
                "own place in the formation"
            )
        q.setflags(write=False)
        self.shape = q
        self.n = q.shape[0]
        self.edges = self._edge_array(edges)
        self.desired_distances = np.linalg.norm(q[self.edges[:, 1]] - q[self.edges[:, 0]], axis=1)
        self._no_distances = np.zeros(self.edges.shape[0])  # d* of distances(): d - 0 = d
        self._check_rigid()

    def _edge_array(self, edges: object) -> np.ndarray:
        if isinstance(edges, str):
            if edges == "complete":
                return complete_edges(self.n)
            if edges == "minimal":
                return minimally_rigid_edges(self.shape)
            raise ValueError(f"edges must be 'complete', 'minimal' or index pairs, got {edges!r}")
        e = np.asarray(edges, dtype=np.intp)
        if e.ndim != 2 or e.shape[1] != 2 or e.shape[0] == 0:
            raise ValueError(f"edges must be a non-empty list of (i, j) pairs, got shape {e.shape}")
        if e.min() < 0 or e.max() >= self.n or np.any(e[:, 0] == e[:, 1]):
            raise ValueError(f"edges must join two different robots among 0..{self.n - 1}")
        return e

    def _check_rigid(self) -> None:
        jacobian, _ = self.evaluate(self.shape)
        rank = np.linalg.matrix_rank(jacobian, tol=1e-8 * max(1.0, float(np.abs(self.shape).max())))
        if rank < 2 * self.n - 3:
            raise ValueError(
                f"the edge set fixes only {rank} of the {2 * self.n - 3} shape degrees of freedom "
                "(a collinear shape or too few edges); use a non-collinear shape or more edges"
            )

    @property
    def radius(self) -> float:
        """Largest distance [m] of a desired point from the desired shape's centroid."""
        return float(np.linalg.norm(self.shape - self.shape.mean(axis=0), axis=1).max())

    def distances(self, points: np.ndarray) -> np.ndarray:
        """Inter-distances d_ij [m] over the edge set, shape (m,), for points of shape (n, 2)."""
        return self._rows(points, self._no_distances, with_jacobian=False)[1]

    def error(self, points: np.ndarray) -> np.ndarray:
        """The task's error e = d - d* [m], shape (m,), alone: :meth:`evaluate` without J_f."""
        return self._rows(points, self.desired_distances, with_jacobian=False)[1]

    def evaluate(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Jacobian and error of the task at the offset points.

        Args:
            points: offset points p_i [m], shape (n, 2).

        Returns:
            ``(J_f, e)``: J_f of shape (m, 2n) with ḋ = J_f ṗ, and e = d - d* [m], shape (m,).
            Rows of coincident pairs are zero (their direction is undefined).
        """
        return self._rows(points, self.desired_distances, with_jacobian=True)[:2]

    def evaluate_with_norm(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
        """:meth:`evaluate` and ||d - d*|| [m]: ``(J_f, e, ||e||)``."""
        return self._rows(points, self.desired_distances, with_jacobian=True)

    def _rows(
        self, points: np.ndarray, desired: np.ndarray, with_jacobian: bool
    ) -> tuple[np.ndarray, np.ndarray, float]:
        """(J_f or no rows, d - desired, its norm) by the compiled kernel."""
        points = np.asarray(points, dtype=np.float64)
        if points.shape != (self.n, 2):
            raise ValueError(f"points must have shape ({self.n}, 2), got {points.shape}")
        m = self.edges.shape[0]
        jacobian = np.empty((m, 2 * self.n) if with_jacobian else (0, 0))
        error = np.empty(m)
        norm = formation_rows(points, self.edges, desired, jacobian, error)
        return jacobian, error, norm
