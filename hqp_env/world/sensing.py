r"""Obstacle sensing by compiled point queries (:mod:`hqp_env.world.point_queries`), and noise.

For a query point p and an obstacle, the reading is the closest point p_o on the obstacle's
boundary, the signed distance d_o (negative inside) and the unit normal n_o in which the
distance grows (docs/method.md §4), as Chipmunk's point query (pymunk's
``Shape.point_query``) gives them, bit for bit. An obstacle of several convex parts gives the
reading of its part with the smallest d_o (the first such part on a tie).

A part is skipped, for four float comparisons, when the point lies outside the part's
bounding box widened on every side by the sensor range ρ plus :data:`BOX_MARGIN`: the
distance to the part is at least the distance to its box, so it is then at least ρ and the
part would give no reading. The margin, far above the rounding of the distances and of the
widening, makes the test exact in floating point too: the readings are those of querying
every part, bit for bit.
"""

from __future__ import annotations

import math

import numpy as np
import pymunk

from hqp_env.common.frozen import unchecked
from hqp_env.common.proximity import Proximity
from hqp_env.world.point_queries import CIRCLE, POLYGON, read_table
from hqp_env.world.readouts import SensorReadings

__all__ = ["BOX_MARGIN", "ObstacleSensor", "noisy_poses"]

#: Added to the sensor range when widening the parts' bounding boxes [m]. The distances and
#: the widened box edges are within a few ulp of their exact values, below 1e-9 m for
#: coordinates up to 1e6 m, so a point outside a widened box is at a computed distance >= ρ
#: from the part.
BOX_MARGIN = 1e-6


class ObstacleSensor:
    """Signed distances from query points to static obstacle shapes.

    Args:
        obstacle_of_shape: the obstacle index of every obstacle shape (pymunk ``Circle`` or
            ``Poly`` of radius 0, on a static body at the origin with zero angle, so that its
            coordinates are world coordinates), already in a space, so that its bounding
            box is final.
    """

    def __init__(self, obstacle_of_shape: dict[pymunk.Shape, int]) -> None:
        ordered = sorted(obstacle_of_shape.items(), key=lambda item: item[1])  # stable
        parts, boxes, circles, vertices = [], [], [], []
        for shape, obstacle in ordered:
            if isinstance(shape, pymunk.Circle):
                parts.append((CIRCLE, len(circles), 0, obstacle))
                circles.append((*shape.offset, shape.radius))
            else:
                corners = [tuple(corner) for corner in shape.get_vertices()]
                parts.append((POLYGON, len(vertices), len(corners), obstacle))
                vertices += corners
            box = shape.bb
            boxes.append((box.left, box.bottom, box.right, box.top))
        self._parts = np.array(parts, dtype=np.intp).reshape(-1, 4)
        self._boxes = np.array(boxes, dtype=float).reshape(-1, 4)
        self._circles = np.array(circles, dtype=float).reshape(-1, 3)
        self._vertices = np.array(vertices, dtype=float).reshape(-1, 2)
        self._normals = _edge_normals(self._vertices, self._parts)
        self._obstacles = len({obstacle for *_, obstacle in parts})
        self._range = math.nan  # the range self._widened is widened for (none yet)
        self._widened = self._boxes

    def _boxes_for(self, sensor_range: float) -> np.ndarray:
        """Every part's bounding box widened by sensor_range + BOX_MARGIN on every side."""
        if sensor_range != self._range:  # a world senses with one range, so this is rare
            widen = sensor_range + BOX_MARGIN
            self._widened = self._boxes + np.array((-widen, -widen, widen, widen))
            self._range = sensor_range
        return self._widened

    def read(self, points: np.ndarray, sensor_range: float) -> SensorReadings:
        """One reading per (query point, obstacle) pair with d_o < sensor_range.

        Args:
            points: the robots' offset points p_i (x, y) [m], finite, (n, 2) float64; the
                team's query point is their centroid p_c = (1/n) Σ p_i.
            sensor_range: report obstacles closer than this [m] (may be ``math.inf``).

        Returns:
            The readings from the points, ordered by point (their owner) then obstacle, and
            from the centroid, by obstacle; an obstacle of several parts gives the reading of
            its part with the smallest d_o (the first on a tie).
        """
        size = (points.shape[0] + 1) * self._obstacles
        owners = np.empty(size, dtype=np.intp)
        table = np.empty((size, 5))  # new arrays: the readings are views of them
        rows, centroid_rows = read_table(
            points,
            sensor_range,
            self._parts,
            self._boxes_for(sensor_range),
            self._circles,
            self._vertices,
            self._normals,
            owners,
            table,
        )
        if not rows:
            return _NO_SENSOR_READINGS
        return SensorReadings(
            individual=_proximity(table[:centroid_rows], owners[:centroid_rows]),
            team=_proximity(table[centroid_rows:rows], None),
        )


def _edge_normals(vertices: np.ndarray, parts: np.ndarray) -> np.ndarray:
    """Outward unit normal of every polygon edge (v_{i-1}, v_i), stored at vertex i, (v, 2).

    n_i = rperp(v_i - v_{i-1}) / ||v_i - v_{i-1}|| for counter-clockwise vertices, with
    rperp(x, y) = (y, -x), the length as sqrt(x² + y²) and the division as a product by its
    inverse, as Chipmunk computes them (so readings on an edge match pymunk's bit for bit).
    """
    normals = np.zeros_like(vertices)
    for kind, first, count, _ in parts.tolist():
        if kind == POLYGON:
            corners = vertices[first : first + count]
            edges = corners - np.roll(corners, 1, axis=0)
            inverse = 1.0 / np.sqrt(edges[:, 0] * edges[:, 0] + edges[:, 1] * edges[:, 1])
            normals[first : first + count, 0] = edges[:, 1] * inverse
            normals[first : first + count, 1] = -edges[:, 0] * inverse
    return normals


def _proximity(table: np.ndarray, owners: np.ndarray | None) -> Proximity:
    """Readings (d_o, p_o, n_o) per row of a table, as a Proximity.

    The sensor's arrays are consistent by construction and finite as the query points are,
    so Proximity's checks are skipped (:func:`hqp_env.common.frozen.unchecked`): they cost
    more than the queries, about 14 µs a reading set, 5 % of an env step
    (``benchmarks/construction.py``).

    Args:
        table: readings from finite query points, shape (m, 5).
        owners: the query point indices as the owners (robot indices), (m,), or ``None``.
    """
    if not table.shape[0]:
        return _NO_READINGS[owners is not None]
    return unchecked(
        Proximity, points=table[:, 1:3], distances=table[:, 0], normals=table[:, 3:5], owners=owners
    )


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
