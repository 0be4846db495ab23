r"""Shortest path of a point that must keep a clearance from convex parts: a visibility graph.

The centroid of the team is a point that must stay at least c from every obstacle part. Its
free space is the plane minus the parts inflated by c. The shortest free path between two
points is a polyline through corners of the inflated parts (the visibility-graph theorem for
polygonal obstacles); the rounded corners of the inflated parts are replaced by the
circumscribed polygons of :func:`~hqp_env.planning.geometry.inflated_corners`, which
contain them, so the path found keeps at least c, and is at most a little longer than the
exact one.

The graph's nodes are the two ends and every polygon corner that keeps c from every part; two
nodes are joined, with weight their distance, when the segment between them keeps c from
every part (checked exactly by :func:`~hqp_env.planning.geometry.segment_clearance`, up to
``TOLERANCE`` for segments that run along a tangent). Dijkstra's algorithm
(``scipy.sparse.csgraph.dijkstra``) gives the shortest path.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.sparse import coo_array, csr_array
from scipy.sparse.csgraph import dijkstra

from hqp_env.planning.geometry import RoundedPolygon, inflated_corners, segment_clearance

__all__ = ["TOLERANCE", "shortest_path"]

TOLERANCE = 1e-9
"""How much [m] a segment may fall short of the clearance (rounding on tangent edges)."""
_DIGITS = 12  # corners that agree to 1e-12 m are one node


def _clearances(
    starts: np.ndarray, ends: np.ndarray, parts: Sequence[RoundedPolygon]
) -> tuple[np.ndarray, np.ndarray]:
    """Each segment's distance to its nearest part [m] and that part, shapes (s,) and (s,)."""
    distances = np.array([segment_clearance(starts, ends, part) for part in parts])
    nearest = np.argmin(distances, axis=0)
    return distances[nearest, np.arange(starts.shape[0])], nearest


def shortest_path(
    start: np.ndarray,
    goal: np.ndarray,
    parts: Sequence[RoundedPolygon],
    clearance: float,
    arc_step: float,
) -> np.ndarray:
    """The corners a point passes between ``start`` and ``goal`` keeping ``clearance``.

    Args:
        start: where the path starts (x, y) [m].
        goal: where it ends (x, y) [m].
        parts: the convex obstacle parts.
        clearance: c [m], > 0, the distance the path keeps from every part.
        arc_step: largest arc angle [rad] of an inflated corner replaced by one polygon corner
            (see :func:`~hqp_env.planning.geometry.inflated_corners`).

    Returns:
        The path's corners, start and goal excluded, in order [m], shape (k, 2); k = 0 when
        the straight segment is free.

    Raises:
        ValueError: when the start or the goal is closer than c to an obstacle (saying which
            and how close), or when no path keeps c (the obstacles wall the goal off).
    """
    ends = np.array([start, goal], dtype=float)
    if not parts:
        return np.zeros((0, 2))
    distances, nearest = _clearances(ends, ends, parts)
    for name, point, distance, part in zip(
        ("start", "goal"), ends, distances, nearest, strict=True
    ):
        if distance < clearance - TOLERANCE:
            raise ValueError(
                f"its {name} {point.round(3).tolist()} is {max(distance, 0.0):.3f} m from "
                f"obstacles[{parts[part].obstacle}], closer than the clearance {clearance:.3f} m "
                "the team needs; move it away or plan with a smaller clearance"
            )
    straight, _ = _clearances(ends[:1], ends[1:], parts)
    if straight[0] >= clearance - TOLERANCE:
        return np.zeros((0, 2))
    nodes = np.vstack((ends, _free_corners(parts, clearance, arc_step)))
    distance, predecessors = dijkstra(
        _visibility_graph(nodes, parts, clearance), indices=0, return_predecessors=True
    )
    if not np.isfinite(distance[1]):
        raise ValueError(
            f"no path from {ends[0].round(3).tolist()} to {ends[1].round(3).tolist()} keeps "
            f"the clearance {clearance:.3f} m from the obstacles: they wall the goal off; widen "
            "the gaps between them or plan with a smaller clearance"
        )
    path = []
    node = int(predecessors[1])
    while node != 0:
        path.append(node)
        node = int(predecessors[node])
    return nodes[path[::-1]]


def _free_corners(parts: Sequence[RoundedPolygon], clearance: float, arc_step: float) -> np.ndarray:
    """The inflated parts' corners that keep the clearance from every part, shape (N, 2)."""
    corners = np.vstack([inflated_corners(part, clearance, arc_step) for part in parts])
    corners = np.unique(corners.round(_DIGITS), axis=0)  # parts of a compound share corners
    return corners[_clearances(corners, corners, parts)[0] >= clearance - TOLERANCE]


def _visibility_graph(
    nodes: np.ndarray, parts: Sequence[RoundedPolygon], clearance: float
) -> csr_array:
    """Both directions of every node pair whose segment keeps the clearance, by length."""
    first, second = np.triu_indices(nodes.shape[0], 1)
    free = _clearances(nodes[first], nodes[second], parts)[0] >= clearance - TOLERANCE
    first, second = first[free], second[free]
    lengths = np.linalg.norm(nodes[first] - nodes[second], axis=1)
    return coo_array(
        (np.concatenate((lengths, lengths)), (np.r_[first, second], np.r_[second, first])),
        shape=(nodes.shape[0],) * 2,
    ).tocsr()
