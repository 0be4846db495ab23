r"""Obstacle sensing by pymunk point queries, and localisation noise.

For a query point p and an obstacle shape, pymunk's point query returns the closest point p_o
on the shape's boundary, the signed distance d_o (negative inside) and the gradient of the
signed distance, i.e. the unit normal n_o in which the distance grows (method.md section 4).
An obstacle of several convex parts gives the reading of its part with the smallest d_o.

The queries go through the space's spatial index with a filter that keeps obstacle shapes
only: shapes farther than the sensor range, and all robot and payload shapes, are rejected
in C before any distance is computed, so far obstacles cost (almost) nothing.
"""

from __future__ import annotations

import math

import numpy as np
import pymunk

from hqp_env.tasks.obstacles import Proximity
from hqp_env.world.layers import OBSTACLE_QUERY

__all__ = ["ObstacleSensor", "Reading", "noisy_poses", "to_proximity"]

Reading = tuple[int, float, float, float, float, float]
"""One reading: (query point index, d_o, p_o x, p_o y, n_o x, n_o y)."""


class ObstacleSensor:
    """Signed distances from query points to the static obstacles of a space.

    Args:
        space: the space holding the obstacle shapes.
        obstacle_of_shape: the obstacle index of every obstacle shape.
    """

    def __init__(self, space: pymunk.Space, obstacle_of_shape: dict[pymunk.Shape, int]) -> None:
        self._space = space
        self._obstacle_of_shape = obstacle_of_shape

    def read(self, points: list[list[float]], sensor_range: float) -> list[Reading]:
        """One reading per (query point, obstacle) pair with d_o < sensor_range.

        Args:
            points: query points (x, y) [m].
            sensor_range: report obstacles closer than this [m] (may be ``math.inf``).

        Returns:
            The readings, ordered by query point, then obstacle.
        """
        readings: list[Reading] = []
        for index, point in enumerate(points):
            closest: dict[int, pymunk.PointQueryInfo] = {}
            for info in self._space.point_query(point, sensor_range, OBSTACLE_QUERY):
                obstacle = self._obstacle_of_shape[info.shape]
                if obstacle not in closest or info.distance < closest[obstacle].distance:
                    closest[obstacle] = info
            for obstacle in sorted(closest):
                info = closest[obstacle]
                readings.append((index, info.distance, *info.point, *info.gradient))
        return readings


def to_proximity(readings: list[Reading], with_owners: bool) -> Proximity:
    """Readings as a :class:`~hqp_env.tasks.obstacles.Proximity`.

    Args:
        readings: rows from :meth:`ObstacleSensor.read`.
        with_owners: use the query point indices as the owners (robot indices), or give no
            owners.
    """
    if not readings:
        return Proximity.empty(with_owners=with_owners)
    table = np.array(readings)
    owners = table[:, 0].astype(np.intp) if with_owners else None
    return Proximity(table[:, 2:4], table[:, 1], table[:, 4:6], owners)


def noisy_poses(
    poses: np.ndarray, rng: np.random.Generator, position_std: float, heading_std: float
) -> np.ndarray:
    """Poses with independent Gaussian localisation errors.

    Args:
        poses: true poses (x, y, θ) [m, m, rad], shape (n, 3).
        rng: the noise source; the same seed gives the same errors.
        position_std: standard deviation of the x and y errors [m], >= 0.
        heading_std: standard deviation of the θ error [rad], >= 0.

    Returns:
        poses + (σ_p e_x, σ_p e_y, σ_θ e_θ) with e ~ N(0, 1), shape (n, 3). One (n, 3) draw is
        taken from ``rng`` whatever the deviations, so the stream advances the same way.
    """
    if not isinstance(rng, np.random.Generator):
        raise ValueError(
            f"rng must be a numpy Generator, got {type(rng).__name__}; use "
            "numpy.random.default_rng(seed)"
        )
    for name, value in (("position_std", position_std), ("heading_std", heading_std)):
        if not (math.isfinite(value) and value >= 0):
            raise ValueError(f"{name} must be finite and >= 0, got {value!r}")
    scale = np.array((position_std, position_std, heading_std))
    return poses + rng.standard_normal(poses.shape) * scale
