r"""Obstacle sensing by Chipmunk's point query, and localisation noise.

For a query point p and an obstacle shape, Chipmunk's point query (``cpShapePointQuery``, what
pymunk's ``Shape.point_query`` calls) returns the closest point p_o on the shape's boundary,
the signed distance d_o (negative inside) and the gradient of the signed distance, i.e. the
unit normal n_o in which the distance grows (method.md section 4). An obstacle of several
convex parts gives the reading of its part with the smallest d_o (the first such part on a
tie).

Every query point is tested against every obstacle part by a direct C call
(:mod:`hqp_env.world.chipmunk`), about 0.35 µs a pair: for the few obstacles of a mission (at
most a dozen parts) that is a third of the cost of a query through the space's spatial index,
whose pymunk wrapper calls back into Python for every shape it finds (5 points and 2
obstacles: 5 µs against 13 µs). The cost grows with points x parts; hundreds of obstacle parts
would call for a spatial prefilter.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pymunk

from hqp_env.tasks.obstacles import Proximity
from hqp_env.world.chipmunk import handle, new_point_query_info, shape_point_query

__all__ = ["ObstacleSensor", "Reading", "noisy_poses", "to_proximity"]

Reading = tuple[int, float, float, float, float, float]
"""One reading: (query point index, d_o, p_o x, p_o y, n_o x, n_o y)."""


class ObstacleSensor:
    """Signed distances from query points to static obstacle shapes.

    Args:
        obstacle_of_shape: the obstacle index of every obstacle shape (already in a space,
            so that its position is final).
    """

    def __init__(self, obstacle_of_shape: dict[pymunk.Shape, int]) -> None:
        parts: dict[int, list[Any]] = {}
        for shape, obstacle in obstacle_of_shape.items():
            parts.setdefault(obstacle, []).append(handle(shape))
        self._parts_of_obstacle = [parts[obstacle] for obstacle in sorted(parts)]
        self._info = new_point_query_info()

    def read(self, points: list[list[float]], sensor_range: float) -> list[Reading]:
        """One reading per (query point, obstacle) pair with d_o < sensor_range.

        Args:
            points: query points (x, y) [m].
            sensor_range: report obstacles closer than this [m] (may be ``math.inf``).

        Returns:
            The readings, ordered by query point, then obstacle.
        """
        info = self._info
        readings: list[Reading] = []
        for index, point in enumerate(points):
            for parts in self._parts_of_obstacle:
                nearest, reading = sensor_range, None
                for part in parts:
                    distance = shape_point_query(part, point, info)
                    if distance < nearest:
                        closest, normal = info.point, info.gradient
                        nearest = distance
                        reading = (index, distance, closest.x, closest.y, normal.x, normal.y)
                if reading is not None:
                    readings.append(reading)
        return readings


def _trusted_proximity(
    points: np.ndarray, distances: np.ndarray, normals: np.ndarray, owners: np.ndarray | None
) -> Proximity:
    """A Proximity of arrays known to be consistent and finite, without re-checking them.

    Proximity's own checks cost 6 µs, as much as the queries of a whole control period; the
    sensor's arrays are consistent by construction and finite as the query points are.
    """
    proximity = object.__new__(Proximity)
    for name, value in (
        ("points", points),
        ("distances", distances),
        ("normals", normals),
        ("owners", owners),
    ):
        object.__setattr__(proximity, name, value)
    return proximity


_NO_READINGS = {True: Proximity.empty(with_owners=True), False: Proximity.empty(with_owners=False)}
"""Proximity without readings, shared: its arrays have no element to change."""


def to_proximity(readings: list[Reading], with_owners: bool) -> Proximity:
    """Readings as a :class:`~hqp_env.tasks.obstacles.Proximity`.

    Args:
        readings: rows from :meth:`ObstacleSensor.read`, from finite query points.
        with_owners: use the query point indices as the owners (robot indices), or give no
            owners.
    """
    if not readings:
        return _NO_READINGS[with_owners]
    table = np.array(readings)
    owners = table[:, 0].astype(np.intp) if with_owners else None
    return _trusted_proximity(table[:, 2:4], table[:, 1], table[:, 4:6], owners)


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
