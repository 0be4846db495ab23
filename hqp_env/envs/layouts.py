r"""The centralised (Gymnasium) and local (PettingZoo) observation vectors.

Both are flat float32 vectors assembled from :class:`~hqp_env.envs.observation.Features`
(n robots, k obstacle slots). Centralised, size 13 n + 3 k + 5:

===================  ======  ==================================================
entries              size    content
===================  ======  ==================================================
robot i, 0 <= i < n  13 n    the 10 per-robot features, then one slot: the
                             nearest obstacle to the robot's offset point
team obstacles       3 k     the k nearest obstacles to the centroid
goal                 4       the goal block
stage                1       1 in S2, 0 in S1
===================  ======  ==================================================

With ``history``, ``radius_estimate`` or ``privileged`` on, every robot has e more numbers
(:meth:`~hqp_env.envs.core.TransportCore.robot_extras`, :mod:`hqp_env.envs.history`,
:mod:`hqp_env.envs.radius_estimate`): the
centralised observation ends with robot 0's e numbers, then robot 1's, ... (n e in all), and
robot i's local observation ends with its own e.

Local, for robot i, size 10 + 3 k + 4 (n - 1) + 5:

===================  ========  ================================================
entries              size      content
===================  ========  ================================================
own                  10        robot i's per-robot features
own obstacles        3 k       the k nearest obstacles to robot i's offset point
others               4 (n-1)   for j = i+1, ..., i+n-1 (mod n): p_j - p_i in the
                               formation frame in 2 m, then robot j's offset-point
                               error (columns 0, 1 of its features)
goal                 4         the goal block
stage                1         1 in S2, 0 in S1
===================  ========  ================================================
"""

from __future__ import annotations

from functools import cache

import numpy as np

from hqp_env.envs.observation import (
    OBSERVATION_LIMIT,
    ROBOT_FEATURES,
    SLOT_SIZE,
    TEAM_SCALE,
    Features,
    values_size,
)

__all__ = [
    "centralised_observation",
    "centralised_size",
    "local_observations",
    "local_size",
    "others_index",
]


def centralised_size(n: int, slots: int, extra: int = 0) -> int:
    """Length of the centralised observation for n robots, k slots and e extras per robot."""
    return n * (ROBOT_FEATURES + SLOT_SIZE + extra) + SLOT_SIZE * slots + 5


def local_size(n: int, slots: int, extra: int = 0) -> int:
    """Length of each local observation for n robots, k slots and e extras per robot."""
    return ROBOT_FEATURES + SLOT_SIZE * slots + 4 * (n - 1) + 5 + extra


def _bounded(vector: np.ndarray) -> np.ndarray:
    """``vector`` clipped in place to the observation bounds, as a new float32 array.

    np.maximum and np.minimum with ``out`` give np.clip's values with less overhead; the
    float32 output makes the minimum's float64 values rounded once, as ``astype`` would.
    """
    np.maximum(vector, -OBSERVATION_LIMIT, out=vector)
    return np.minimum(vector, OBSERVATION_LIMIT, out=np.empty(vector.shape, np.float32))


@cache
def _centralised_index(n: int, slots: int) -> np.ndarray:
    """Where each centralised entry is in :attr:`Features.values`, (13 n + 3 k + 5,)."""
    table = np.arange(n * ROBOT_FEATURES).reshape(n, ROBOT_FEATURES)
    first_slots = n * ROBOT_FEATURES + slots * SLOT_SIZE * np.arange(n)[:, None]
    robots = np.hstack((table, first_slots + np.arange(SLOT_SIZE)))
    rest = np.arange(n * (ROBOT_FEATURES + slots * SLOT_SIZE), values_size(n, slots))
    index = np.concatenate((robots.ravel(), rest))
    index.setflags(write=False)
    return index


def centralised_observation(features: Features, extras: np.ndarray | None = None) -> np.ndarray:
    """The centralised observation (module table), float32.

    Args:
        features: the state's features.
        extras: every robot's extra numbers, (n, e), appended robot after robot; ``None``
            for none.
    """
    n, slots = features.n, features.slots
    vector = features.values[_centralised_index(n, slots)]
    if extras is not None:
        vector = np.concatenate((vector, extras.ravel()))
    return _bounded(vector)


def others_index(n: int) -> np.ndarray:
    """Row i lists the other robots i+1, ..., i+n-1 (mod n), shape (n, n - 1)."""
    return (np.arange(n)[:, None] + np.arange(1, n)[None, :]) % n


@cache
def _local_index(n: int, slots: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The local layout in :attr:`Features.values`.

    Returns:
        Where each local entry of each robot is in the values, (n, size), the relative
        positions' entries being placeholders; the other robots (:func:`others_index`); and
        the columns of the relative positions, (2 (n - 1),).
    """
    others = others_index(n)
    table = np.arange(n * ROBOT_FEATURES).reshape(n, ROBOT_FEATURES)
    own_slots = n * ROBOT_FEATURES + np.arange(n * slots * SLOT_SIZE).reshape(n, -1)
    neighbours = np.zeros((n, n - 1, 4), dtype=np.intp)
    neighbours[:, :, 2:4] = table[others, 0:2]  # the others' offset-point errors
    size = values_size(n, slots)
    goal_and_stage = np.broadcast_to(np.arange(size - 5, size), (n, 5))
    index = np.hstack((table, own_slots, neighbours.reshape(n, -1), goal_and_stage))
    start = ROBOT_FEATURES + SLOT_SIZE * slots
    columns = start + (4 * np.arange(n - 1)[:, None] + np.arange(2)).ravel()
    for array in (index, others, columns):
        array.setflags(write=False)
    return index, others, columns


def local_observations(features: Features, extras: np.ndarray | None = None) -> np.ndarray:
    """Every robot's local observation (module table), one row each, float32 (n, size).

    Gathered from :attr:`Features.values` in one indexing, then the relative positions;
    robot i's ``extras[i]`` (its e extra numbers, ``None`` for none) are appended.
    """
    n, slots = features.n, features.slots
    index, others, columns = _local_index(n, slots)
    rows = features.values[index]
    positions = features.positions
    relative = (positions[others] - positions[:, None]) / TEAM_SCALE
    rows[:, columns] = relative.reshape(n, -1)
    if extras is not None:
        rows = np.hstack((rows, extras))
    return _bounded(rows)
