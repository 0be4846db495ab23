r"""Individual and team obstacle avoidance (paper eqs. 17-20, docs/method.md §4).

A sensed obstacle is given by its closest point to a query point, the signed distance d_o
(negative inside the obstacle) and the unit normal n_o, the direction in which the distance
grows (the gradient of the signed distance; outside an obstacle n_o = (p - p_o) / d_o). With
it, ḋ_o = n_o^T ṗ for the query point, and the damped inequality
ḋ_o >= -λ_o (d_o - d_s) keeps the distance above the safety distance d_s. The normal keeps the
row well defined inside the obstacle and on its boundary.

- Individual: the query point is robot i's offset point p_i; the row acts on ṗ_i.
- Team: the query point is the centroid p_c; ṗ_c = (1/n) Σ ṗ_i.

Rows are returned in the solver's form C ṗ <= d, i.e. -n_o^T ṗ <= λ_o (d_o - d_s): one row per
sensed obstacle, none when nothing is sensed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hqp_env.control_rows import NO_OWNERS, avoidance_rows

__all__ = [
    "Proximity",
    "check_team",
    "individual_avoidance",
    "invalid_owners",
    "owner_indices",
    "team_avoidance",
]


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


def individual_avoidance(
    n: int, readings: Proximity, gain: float, safety_distance: float
) -> tuple[np.ndarray, np.ndarray]:
    """Rows -n_oi^T ṗ_i <= λ_oi (d_oi - d_si) for every reading, as (C of shape (m, 2n), d)."""
    owners = owner_indices(readings, n)
    rows, bounds = np.empty((len(readings), 2 * n)), np.empty(len(readings))
    if not avoidance_rows(
        readings.normals, owners, readings.distances, gain, safety_distance, rows, bounds
    ):
        raise invalid_owners(n, owners)
    return rows, bounds


def team_avoidance(
    n: int, readings: Proximity, gain: float, safety_distance: float
) -> tuple[np.ndarray, np.ndarray]:
    """Rows -n_ot^T ṗ_c <= λ_ot (d_ot - d_st) for every reading, as (C of shape (m, 2n), d)."""
    check_team(readings)
    rows, bounds = np.empty((len(readings), 2 * n)), np.empty(len(readings))
    avoidance_rows(
        readings.normals, NO_OWNERS, readings.distances, gain, safety_distance, rows, bounds
    )
    return rows, bounds


_INDEX = NO_OWNERS.dtype


def owner_indices(readings: Proximity, n: int) -> np.ndarray:
    """The owners of individual readings as intp indices (the kernel's type), for n robots.

    The kernel checks their range (0..n-1).

    Raises:
        ValueError: for readings without owners or with owners that are not integers.
    """
    owners = readings.owners
    if owners is None:
        raise ValueError("individual avoidance needs readings with owners (robot indices)")
    if owners.dtype != _INDEX:
        if owners.dtype.kind not in "iu":
            raise invalid_owners(n, owners)
        owners = owners.astype(np.intp)
    return owners


def check_team(readings: Proximity) -> None:
    """Raise ValueError if team readings carry owners (individual readings passed as team)."""
    if readings.owners is not None:
        raise ValueError(
            "team readings are taken from the centroid and have no owners; these look like "
            "individual readings (pass them as `individual`)"
        )


def invalid_owners(n: int, owners: np.ndarray) -> ValueError:
    """The error for owners that are not robot indices in 0..n-1."""
    return ValueError(
        f"individual readings' owners must be robot indices in 0..{n - 1}, got {owners.tolist()}"
    )
