"""Obstacle readings: what the world senses and the controller's avoidance rows take.

A reading is an obstacle's closest point to a query point (a robot's offset point, or the
team's centroid), the signed distance d_o to it [m] (negative inside the obstacle) and the
unit normal n_o in which the distance grows (:mod:`hqp_env.control.tasks.obstacles`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Proximity"]


@dataclass(frozen=True)
class Proximity:
    """Closest obstacle points sensed from query points (one row per sensed obstacle).

    The arrays are made float64 at construction (the compiled rows take no other type).

    Attributes:
        points: closest points p_o on the obstacles [m], shape (m, 2).
        distances: signed distances d_o [m], shape (m,): negative inside an obstacle.
        normals: unit vectors, shape (m, 2), in which the distance grows.
        owners: index of the robot whose offset point was the query point, shape (m,);
            ``None`` for readings taken from the centroid.
    """

    points: np.ndarray
    distances: np.ndarray
    normals: np.ndarray
    owners: np.ndarray | None = None

    def __post_init__(self) -> None:
        for name in ("points", "distances", "normals"):
            object.__setattr__(self, name, np.asarray(getattr(self, name), dtype=np.float64))
        m = self.distances.shape[0]
        if self.points.shape != (m, 2) or self.normals.shape != (m, 2):
            raise ValueError(
                f"Proximity needs points and normals of shape ({m}, 2) for {m} distances, got "
                f"{self.points.shape} and {self.normals.shape}"
            )
        if self.owners is not None and self.owners.shape != (m,):
            raise ValueError(f"owners must have shape ({m},), got {self.owners.shape}")
        finite = np.isfinite(self.points).all() and np.isfinite(self.distances).all()
        if not (finite and np.isfinite(self.normals).all()):
            raise ValueError("Proximity readings contain NaN or infinite values; drop them")

    @classmethod
    def empty(cls, with_owners: bool = False) -> Proximity:
        """No obstacle sensed."""
        owners = np.zeros(0, dtype=np.intp) if with_owners else None
        return cls(np.zeros((0, 2)), np.zeros(0), np.zeros((0, 2)), owners)

    def __len__(self) -> int:
        return int(self.distances.shape[0])
