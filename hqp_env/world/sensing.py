r"""Obstacle sensing by Chipmunk's point query, and localisation noise.

For a query point p and an obstacle shape, Chipmunk's point query (``cpShapePointQuery``, what
pymunk's ``Shape.point_query`` calls) returns the closest point p_o on the shape's boundary,
the signed distance d_o (negative inside) and the gradient of the signed distance, i.e. the
unit normal n_o in which the distance grows (method.md section 4). An obstacle of several
convex parts gives the reading of its part with the smallest d_o (the first such part on a
tie).

Every query point is tested by a direct C call (:mod:`hqp_env.world.chipmunk`), about
0.35 µs a pair, against the obstacle parts it may be in range of: for the few obstacles of a
mission (at most a dozen parts) that is a third of the cost of a query through the space's
spatial index, whose pymunk wrapper calls back into Python for every shape it finds (5 points
and 2 obstacles: 5 µs against 13 µs). A part is skipped, for four float comparisons, when the
point lies outside the part's bounding box widened on every side by the sensor range ρ plus
:data:`BOX_MARGIN`: the distance to the part is at least the distance to its box, so it is
then at least ρ and the part would give no reading. The margin, far above the rounding of
Chipmunk's distances and of the widening, makes the test exact in floating point too: the
readings are those of querying every part, bit for bit.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pymunk

from hqp_env.tasks.obstacles import Proximity
from hqp_env.world.chipmunk import handle, new_point_query_info, shape_point_query
from hqp_env.world.readouts import SensorReadings

__all__ = ["BOX_MARGIN", "ObstacleSensor", "noisy_poses"]

#: Added to the sensor range when widening the parts' bounding boxes [m]. Chipmunk's
#: distances and the widened box edges are within a few ulp of their exact values, below
#: 1e-9 m for coordinates up to 1e6 m, so a point outside a widened box is at a computed
#: distance >= ρ from the part.
BOX_MARGIN = 1e-6

_Part = tuple[Any, float, float, float, float]
"""A part's C handle and its widened box (left, bottom, right, top) [m]."""


class ObstacleSensor:
    """Signed distances from query points to static obstacle shapes.

    Args:
        obstacle_of_shape: the obstacle index of every obstacle shape (already in a space,
            so that its position and bounding box are final).
    """

    def __init__(self, obstacle_of_shape: dict[pymunk.Shape, int]) -> None:
        parts: dict[int, list[tuple[Any, pymunk.BB]]] = {}
        for shape, obstacle in obstacle_of_shape.items():
            parts.setdefault(obstacle, []).append((handle(shape), shape.bb))
        self._boxes_of_obstacle = [parts[obstacle] for obstacle in sorted(parts)]
        self._range = math.nan  # the range self._parts_of_obstacle is widened for (none yet)
        self._parts_of_obstacle: list[list[_Part]] = []
        self._info = new_point_query_info()

    def _parts_for(self, sensor_range: float) -> list[list[_Part]]:
        """Every obstacle's parts with their boxes widened by sensor_range + BOX_MARGIN."""
        if sensor_range != self._range:  # a world senses with one range, so this is rare
            widen = sensor_range + BOX_MARGIN
            self._parts_of_obstacle = [
                [
                    (part, box.left - widen, box.bottom - widen, box.right + widen, box.top + widen)
                    for part, box in boxes
                ]
                for boxes in self._boxes_of_obstacle
            ]
            self._range = sensor_range
        return self._parts_of_obstacle

    def read(
        self, points: list[list[float]], centroid: list[float], sensor_range: float
    ) -> SensorReadings:
        """One reading per (query point, obstacle) pair with d_o < sensor_range.

        Args:
            points: the robots' offset points p_i (x, y) [m], finite.
            centroid: the team's query point p_c (x, y) [m], finite.
            sensor_range: report obstacles closer than this [m] (may be ``math.inf``).

        Returns:
            The readings from the points, ordered by point (their owner) then obstacle, and
            from the centroid, by obstacle; an obstacle of several parts gives the reading of
            its part with the smallest d_o (the first on a tie).
        """
        info = self._info
        # (query point index, d_o, p_o x, p_o y, n_o x, n_o y) per reading, one after the other.
        rows: list[float] = []
        parts_of_obstacle = self._parts_for(sensor_range)
        for index, point in enumerate((*points, centroid)):
            start = len(rows)  # where this point's readings start: in the end, the centroid's
            x, y = point
            for parts in parts_of_obstacle:
                nearest, reading = sensor_range, None
                for part, left, bottom, right, top in parts:
                    if left < x < right and bottom < y < top:
                        distance = shape_point_query(part, point, info)
                        if distance < nearest:
                            closest, normal = info.point, info.gradient
                            nearest = distance
                            reading = (index, distance, closest.x, closest.y, normal.x, normal.y)
                if reading is not None:
                    rows += reading
        if not rows:
            return _NO_SENSOR_READINGS
        # One flat list through np.fromiter costs half of np.array on a list of rows; both
        # kinds of reading are rows of one (m, 6) C-ordered table.
        table = np.fromiter(rows, float, len(rows)).reshape(-1, 6)
        individual = start // 6
        return SensorReadings(
            individual=_proximity(table, slice(individual), with_owners=True),
            team=_proximity(table, slice(individual, None), with_owners=False),
        )


def _proximity(table: np.ndarray, rows: slice, with_owners: bool) -> Proximity:
    """The readings of some rows of a table (index, d_o, p_o, n_o) as a Proximity.

    Proximity's own checks cost 6 µs, as much as the queries of a whole control period; the
    sensor's arrays are consistent by construction and finite as the query points are. The
    fields go straight into the instance's ``__dict__``, where the frozen dataclass keeps
    them, at half the cost of four ``object.__setattr__`` calls.

    Args:
        table: readings from finite query points, shape (m, 6).
        rows: the rows to take.
        with_owners: use the query point indices as the owners (robot indices), or give no
            owners.
    """
    distances = table[rows, 1]
    if not distances.shape[0]:
        return _NO_READINGS[with_owners]
    proximity = object.__new__(Proximity)
    vars(proximity).update(
        points=table[rows, 2:4],
        distances=distances,
        normals=table[rows, 4:6],
        owners=table[rows, 0].astype(np.intp) if with_owners else None,
    )
    return proximity


_NO_READINGS = {True: Proximity.empty(with_owners=True), False: Proximity.empty(with_owners=False)}
"""Proximity without readings, shared: its arrays have no element to change."""

_NO_SENSOR_READINGS = SensorReadings(individual=_NO_READINGS[True], team=_NO_READINGS[False])
"""Readings of a sense call that found no obstacle in range, shared as well."""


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
