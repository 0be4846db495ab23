r"""Convex obstacle parts as rounded polygons: exact distances and conservative inflation.

Every convex part of an obstacle is a *rounded polygon*: the set of points within a radius
r >= 0 of a convex core polygon K (K ⊕ disc(r)). A :class:`~hqp_env.world.obstacles.Box` or
:class:`~hqp_env.world.obstacles.Polygon` is its own core with r = 0; a
:class:`~hqp_env.world.obstacles.Circle` has a one-point core (its centre) and r its radius; a
:class:`~hqp_env.world.obstacles.Compound` gives one part per convex piece.

The distance of a point set X to the part is dist(X, K) - r, which makes the two questions the
planner asks exact:

- :func:`segment_clearance`: the distance of a segment to the part (0 - r when they meet);
- :func:`inflated_corners`: the vertices of a convex polygon that contains every point closer
  than r + c to K (the part inflated by the clearance c), with edges tangent to that rounded
  set, so that walking along its boundary keeps at least c from the part.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from hqp_env.world.obstacles import Box, Circle, Compound, Obstacle, Polygon

__all__ = ["RoundedPolygon", "convex_parts", "inflated_corners", "segment_clearance"]


@dataclass(frozen=True)
class RoundedPolygon:
    """The points within ``radius`` of a convex core polygon.

    Attributes:
        core: core vertices [m], shape (k, 2), counter-clockwise; k = 1 for a disc.
        radius: r [m], >= 0.
        obstacle: index of the scenario obstacle this part belongs to.
    """

    core: np.ndarray
    radius: float
    obstacle: int


def convex_parts(obstacles: Sequence[Obstacle]) -> list[RoundedPolygon]:
    """The convex parts of every obstacle, as rounded polygons with counter-clockwise cores."""
    parts = []
    for index, obstacle in enumerate(obstacles):
        pieces = obstacle.parts if isinstance(obstacle, Compound) else (obstacle,)
        for piece in pieces:
            if isinstance(piece, Circle):
                parts.append(RoundedPolygon(np.array([piece.center]), piece.radius, index))
                continue
            corners = piece.vertices() if isinstance(piece, Box) else np.array(piece.vertices)
            if isinstance(piece, Polygon) and _signed_area(corners) < 0:
                corners = corners[::-1]
            parts.append(RoundedPolygon(corners, 0.0, index))
    return parts


def _signed_area(corners: np.ndarray) -> float:
    x, y = corners[:, 0], corners[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def inflated_corners(part: RoundedPolygon, clearance: float, arc_step: float) -> np.ndarray:
    r"""Vertices of a convex polygon around the part inflated by ``clearance``.

    The inflated part K ⊕ disc(ρ), ρ = r + c, is bounded by the core's edges moved out by ρ
    and, at every core vertex v, an arc of radius ρ spanning the turn β from the normal of the
    edge before v to the normal of the edge after it (2π for a one-point core). Each arc is
    split into m = ⌈β / ``arc_step``⌉ pieces of Δ = β / m and replaced by the tangents to it at
    the piece ends; consecutive tangents meet at

    .. math:: v + \frac{ρ}{\cos(Δ/2)} \, (\cos φ_j, \sin φ_j), \qquad
              φ_j = α + (j + \tfrac12) Δ, \quad j = 0, …, m - 1,

    α the normal angle of the edge before v. Every edge of the resulting polygon lies on a
    tangent of the inflated part, so each point of its boundary is at least c from the part
    and its vertices at most ρ (1 / cos(Δ/2) - 1) farther out than needed.

    Args:
        part: the convex part.
        clearance: c [m], > 0.
        arc_step: largest angle Δ [rad] of arc replaced by one corner, in (0, π/2].

    Returns:
        The vertices [m], shape (N, 2), counter-clockwise.
    """
    reach = part.radius + clearance
    core = part.core
    if core.shape[0] == 1:
        before = np.array([-math.pi / 2])
        turns = np.array([2.0 * math.pi])
    else:
        edges = np.roll(core, -1, axis=0) - core
        normal_angles = np.arctan2(-edges[:, 0], edges[:, 1])  # outward normals of a CCW loop
        before = np.roll(normal_angles, 1)
        turns = np.mod(normal_angles - before, 2.0 * math.pi)
    corners = []
    for vertex, start, turn in zip(core, before, turns, strict=True):
        pieces = max(1, math.ceil(turn / arc_step - 1e-9))
        step = turn / pieces
        angles = start + (np.arange(pieces) + 0.5) * step
        distance = reach / math.cos(0.5 * step)
        corners.append(vertex + distance * np.column_stack((np.cos(angles), np.sin(angles))))
    return np.vstack(corners)


def segment_clearance(starts: np.ndarray, ends: np.ndarray, part: RoundedPolygon) -> np.ndarray:
    r"""Distance [m] of each segment start-end to the part: dist(segment, K) - r.

    dist(segment, K) is 0 when the segment crosses an edge of K or starts inside it, and
    otherwise the smallest of the distances of the segment's ends to K's edges and of K's
    vertices to the segment. A segment with start = end is a point.

    Args:
        starts: segment starts [m], shape (s, 2).
        ends: segment ends [m], shape (s, 2).
        part: the convex part.

    Returns:
        Shape (s,); at most 0 for a segment that meets the part, -r where it meets the core.
    """
    core = part.core
    tails = core[None, :, :]
    heads = np.roll(core, -1, axis=0)[None, :, :]
    a, b = starts[:, None, :], ends[:, None, :]
    distance = np.minimum.reduce(
        [
            _point_segment_distance(a, tails, heads),
            _point_segment_distance(b, tails, heads),
            _point_segment_distance(tails, a, b),
        ]
    ).min(axis=1)
    if core.shape[0] >= 3:
        crossing = (_cross(a, b, tails) * _cross(a, b, heads) < 0) & (
            _cross(tails, heads, a) * _cross(tails, heads, b) < 0
        )
        inside = np.all(_cross(tails, heads, a) > 0, axis=1)
        distance[crossing.any(axis=1) | inside] = 0.0
    return distance - part.radius


def _cross(origin: np.ndarray, towards: np.ndarray, point: np.ndarray) -> np.ndarray:
    """The z of (towards - origin) x (point - origin): > 0 when point is left of the line."""
    u, w = towards - origin, point - origin
    return u[..., 0] * w[..., 1] - u[..., 1] * w[..., 0]


def _point_segment_distance(point: np.ndarray, tail: np.ndarray, head: np.ndarray) -> np.ndarray:
    """Distance of points to segments tail-head (broadcast), zero-length segments included."""
    edge = head - tail
    length_sq = np.sum(edge * edge, axis=-1)
    along = np.sum((point - tail) * edge, axis=-1) / np.where(length_sq > 0, length_sq, 1.0)
    nearest = tail + np.clip(along, 0.0, 1.0)[..., None] * edge
    return np.linalg.norm(point - nearest, axis=-1)
