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

import numpy as np

from hqp_env.common.proximity import Proximity
from hqp_env.control.rows import NO_OWNERS, avoidance_rows

__all__ = [
    "Proximity",
    "check_team",
    "individual_avoidance",
    "invalid_owners",
    "owner_indices",
    "team_avoidance",
]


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
