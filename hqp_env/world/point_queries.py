r"""Signed distances from query points to circles and convex polygons, compiled.

For a query point p and a convex part, the reading is the closest point p_o on the part's
boundary, the signed distance d_o = ±||p - p_o|| (negative inside) and the unit normal n_o in
which the distance grows (docs/method.md §4):

- circle of centre c and radius r, δ = p - c: p_o = c + δ (r / ||δ||), d_o = ||δ|| - r,
  n_o = δ / ||δ|| (straight up, (0, 1), when ||δ|| <= ``NORMAL_EPSILON``);
- polygon with vertices v_0 .. v_{k-1} counter-clockwise: p_o is the closest of the closest
  points on the edges (v_{i-1}, v_i), each b + (a - b) clamp((a - b)·(p - b) / ||a - b||², 0, 1)
  for a = v_{i-1}, b = v_i; p is inside when no edge's outward normal n_i has
  n_i·(p - v_i) > 0; n_o = (p - p_o) / d_o (the closest edge's n_i when ||p - p_o|| <=
  ``NORMAL_EPSILON``).

This is the geometry of Chipmunk's point query (``cpShapePointQuery``, pymunk's
``Shape.point_query``) in the same floating-point operations, so the readings are those of
pymunk bit for bit (tests/world/test_world_sensing.py checks it); compiled, one call reads
every point against every part without a Python round trip per pair.

An obstacle of several parts gives the reading of its part with the smallest d_o (the first
on a tie). A part is skipped, for four comparisons, when the point lies outside the part's
bounding box widened by the sensor range (see :mod:`hqp_env.world.sensing`).
"""

from __future__ import annotations

import math

import numba

from hqp_env.common.kernel_types import IN2, INDEX2, OUT2, OUT_INDEX1

__all__ = ["CIRCLE", "NORMAL_EPSILON", "POLYGON", "read_table"]

#: Part kinds in the first column of the parts table.
CIRCLE, POLYGON = 0, 1
#: Below this distance [m] to the closest point the normal is not (p - p_o) / d_o, which
#: loses its accuracy, but the part's own (Chipmunk's MAGIC_EPSILON).
NORMAL_EPSILON = 1e-5


@numba.njit(cache=True)
def _circle(x, y, cx, cy, radius):
    """(d_o, p_o x, p_o y, n_o x, n_o y) of a circle."""
    dx, dy = x - cx, y - cy
    length = math.sqrt(dx * dx + dy * dy)
    scale = radius / length if length > 0.0 else radius
    if length > NORMAL_EPSILON:
        inverse = 1.0 / length
        normal_x, normal_y = dx * inverse, dy * inverse
    else:
        normal_x, normal_y = 0.0, 1.0
    return length - radius, cx + dx * scale, cy + dy * scale, normal_x, normal_y


@numba.njit(cache=True)
def _polygon(x, y, vertices, normals, first, count):
    """(d_o, p_o x, p_o y, n_o x, n_o y) of a convex polygon."""
    last = first + count - 1
    ax, ay = vertices[last, 0], vertices[last, 1]
    nearest = math.inf
    px = py = nx = ny = 0.0
    outside = False
    for i in range(first, first + count):
        bx, by = vertices[i, 0], vertices[i, 1]
        if normals[i, 0] * (x - bx) + normals[i, 1] * (y - by) > 0.0:
            outside = True
        ex, ey = ax - bx, ay - by
        t = (ex * (x - bx) + ey * (y - by)) / (ex * ex + ey * ey)
        t = min(max(t, 0.0), 1.0)
        qx, qy = bx + ex * t, by + ey * t
        dx, dy = x - qx, y - qy
        distance = math.sqrt(dx * dx + dy * dy)
        if distance < nearest:
            nearest, px, py, nx, ny = distance, qx, qy, normals[i, 0], normals[i, 1]
        ax, ay = bx, by
    signed = nearest if outside else -nearest
    if nearest > NORMAL_EPSILON:
        inverse = 1.0 / signed
        nx, ny = (x - px) * inverse, (y - py) * inverse
    return signed, px, py, nx, ny


_SIGNATURE = numba.types.UniTuple(numba.intp, 2)(
    IN2, numba.float64, INDEX2, IN2, IN2, IN2, IN2, OUT_INDEX1, OUT2
)


@numba.njit(_SIGNATURE, cache=True)  # one signature: any strides, read-only inputs
def read_table(points, sensor_range, parts, boxes, circles, vertices, normals, owners, readings):
    """Readings of the points and of their centroid against every obstacle in range.

    Args:
        points: query points (x, y) [m], (n, 2), finite; the centroid (1/n) Σ p_i (summed
            in order) is queried after them.
        sensor_range: keep readings with d_o < this [m] (may be inf).
        parts: per part (kind, index, vertex count, obstacle), grouped by obstacle in
            increasing order, (p, 4) intp; index is the circle's row or the polygon's first
            vertex.
        boxes: per part its bounding box (left, bottom, right, top) widened by at least the
            sensor range [m], (p, 4).
        circles: per circle (c_x, c_y, r) [m], (k, 3).
        vertices: the polygons' vertices [m], counter-clockwise, (v, 2).
        normals: their edges' outward unit normals (edge i ends at vertex i), (v, 2).
        owners: output, the query point index of each reading, (r,) intp.
        readings: output rows (d_o, p_o x, p_o y, n_o x, n_o y), (r, 5); r must be at least
            (n + 1) × (number of obstacles).

    Returns:
        (rows written, first row of the centroid's readings).
    """
    n = points.shape[0]
    centre_x = centre_y = 0.0
    for i in range(n):
        centre_x += points[i, 0]
        centre_y += points[i, 1]
    centre_x /= n
    centre_y /= n
    rows = 0
    centroid_rows = 0
    for index in range(n + 1):
        if index < n:
            x, y = points[index, 0], points[index, 1]
        else:
            x, y = centre_x, centre_y
            centroid_rows = rows
        part = 0
        while part < parts.shape[0]:
            obstacle = parts[part, 3]
            row = readings[rows]
            nearest = sensor_range
            found = False
            while part < parts.shape[0] and parts[part, 3] == obstacle:
                if boxes[part, 0] < x < boxes[part, 2] and boxes[part, 1] < y < boxes[part, 3]:
                    if parts[part, 0] == CIRCLE:
                        c = parts[part, 1]
                        reading = _circle(x, y, circles[c, 0], circles[c, 1], circles[c, 2])
                    else:
                        reading = _polygon(x, y, vertices, normals, parts[part, 1], parts[part, 2])
                    if reading[0] < nearest:
                        nearest, found = reading[0], True
                        row[0], row[1], row[2], row[3], row[4] = reading
                part += 1
            if found:
                owners[rows] = index
                rows += 1
    return rows, centroid_rows
