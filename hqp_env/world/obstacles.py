r"""Static obstacles: small validated descriptions, and the pymunk shapes built from them.

All coordinates are world coordinates [m], angles are counter-clockwise [rad].

- :class:`Circle` (centre, radius), :class:`Box` (centre, size, angle) and :class:`Polygon`
  (a convex vertex list) become one pymunk shape each.
- :class:`Compound` is a non-convex obstacle made of several convex parts (e.g. a U of three
  boxes, :meth:`Compound.u_shape`). It is one obstacle: sensing reports its closest part.

pymunk's ``Poly`` silently replaces a non-convex vertex list by its convex hull, so
:class:`Polygon` rejects non-convex input instead of letting the hull change the obstacle.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pymunk

from hqp_env.world.specs import check_positive

__all__ = ["Box", "Circle", "Compound", "ConvexObstacle", "Obstacle", "Polygon", "build_shapes"]


def _finite_point(value: Sequence[float], what: str) -> tuple[float, float]:
    point = np.asarray(value, dtype=float)
    if point.shape != (2,) or not np.all(np.isfinite(point)):
        raise ValueError(f"{what} must be two finite numbers (x, y) in metres, got {value!r}")
    return float(point[0]), float(point[1])


def _rotation(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


@dataclass(frozen=True)
class Circle:
    """A disc.

    Attributes:
        center: centre (x, y) [m].
        radius: radius [m], > 0.
    """

    center: tuple[float, float]
    radius: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", _finite_point(self.center, "Circle center"))
        object.__setattr__(self, "radius", check_positive(self.radius, "Circle radius", unit="m"))


@dataclass(frozen=True)
class Box:
    """A rectangle at any angle.

    Attributes:
        center: centre (x, y) [m].
        size: (length, width) [m], both > 0: the extent along the box's own x axis, then y axis.
        angle: yaw of the box's x axis [rad], counter-clockwise from the world x axis.
    """

    center: tuple[float, float]
    size: tuple[float, float]
    angle: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", _finite_point(self.center, "Box center"))
        size = _finite_point(self.size, "Box size")
        if min(size) <= 0:
            raise ValueError(f"Box size must be (length, width) > 0 m, got {self.size!r}")
        object.__setattr__(self, "size", size)
        if not math.isfinite(self.angle):
            raise ValueError(f"Box angle must be a finite number of radians, got {self.angle!r}")
        object.__setattr__(self, "angle", float(self.angle))

    def vertices(self) -> np.ndarray:
        """The four corners [m], shape (4, 2), counter-clockwise."""
        half_length, half_width = 0.5 * self.size[0], 0.5 * self.size[1]
        local = np.array(
            [
                [-half_length, -half_width],
                [half_length, -half_width],
                [half_length, half_width],
                [-half_length, half_width],
            ]
        )
        return local @ _rotation(self.angle).T + np.asarray(self.center)


@dataclass(frozen=True)
class Polygon:
    """A convex polygon.

    Attributes:
        vertices: corners (x, y) [m], at least 3, in order (either orientation), strictly
            convex: no repeated or collinear consecutive vertices, no self-intersection.
            Give a non-convex shape as a :class:`Compound` of convex parts.
    """

    vertices: tuple[tuple[float, float], ...]

    def __post_init__(self) -> None:
        corners = np.asarray(self.vertices, dtype=float)
        if corners.ndim != 2 or corners.shape[1] != 2 or corners.shape[0] < 3:
            raise ValueError(
                "Polygon needs at least 3 vertices (x, y), got an array of shape "
                f"{corners.shape}; use Circle for a disc"
            )
        if not np.all(np.isfinite(corners)):
            raise ValueError(f"Polygon vertices must be finite, got {self.vertices!r}")
        _check_convex(corners)
        object.__setattr__(self, "vertices", tuple((float(x), float(y)) for x, y in corners))


def _check_convex(corners: np.ndarray) -> None:
    """Raise ValueError unless the closed vertex loop is a strictly convex simple polygon."""
    edges = np.roll(corners, -1, axis=0) - corners
    lengths = np.hypot(edges[:, 0], edges[:, 1])
    if np.any(lengths == 0):
        index = int(np.flatnonzero(lengths == 0)[0])
        raise ValueError(f"Polygon vertex {index} is repeated by the next one; remove it")
    following = np.roll(edges, -1, axis=0)
    cross = edges[:, 0] * following[:, 1] - edges[:, 1] * following[:, 0]
    dot = np.sum(edges * following, axis=1)
    flat = np.abs(cross) <= 1e-12 * lengths * np.roll(lengths, -1)
    if np.any(flat):
        index = (int(np.flatnonzero(flat)[0]) + 1) % len(corners)
        raise ValueError(
            f"Polygon vertex {index} {tuple(corners[index].tolist())} is collinear with its "
            "neighbours; remove it"
        )
    if not (np.all(cross > 0) or np.all(cross < 0)):
        raise ValueError(
            f"Polygon {corners.tolist()} is not convex (it turns both ways); give a non-convex "
            "obstacle as a Compound of convex parts"
        )
    turning = float(np.sum(np.arctan2(cross, dot)))
    if abs(abs(turning) - 2.0 * math.pi) > 1e-6:
        raise ValueError(
            f"Polygon {corners.tolist()} crosses itself (it winds {turning / (2 * math.pi):.0f} "
            "times); list the vertices in order around the boundary"
        )


ConvexObstacle = Circle | Box | Polygon
"""An obstacle that pymunk represents by one shape."""


@dataclass(frozen=True)
class Compound:
    """A (possibly non-convex) obstacle made of convex parts that may overlap.

    Sensing treats it as one obstacle and reports its closest part; the signed distance is the
    smallest over the parts, min_k d_k. That is exact outside the obstacle; inside, near an
    internal joint between parts, it is the depth in the deepest part, which can be smaller
    in magnitude than the depth below the union's boundary.

    Attributes:
        parts: one or more :class:`Circle`, :class:`Box` or :class:`Polygon`.
    """

    parts: tuple[ConvexObstacle, ...]

    def __post_init__(self) -> None:
        parts = tuple(self.parts)
        if not parts:
            raise ValueError("Compound needs at least one part (Circle, Box or Polygon)")
        for index, part in enumerate(parts):
            if not isinstance(part, (Circle, Box, Polygon)):
                raise ValueError(
                    f"Compound part {index} must be a Circle, Box or Polygon, got "
                    f"{type(part).__name__}; flatten nested compounds into one list of parts"
                )
        object.__setattr__(self, "parts", parts)

    @classmethod
    def u_shape(
        cls,
        center: tuple[float, float],
        width: float,
        depth: float,
        thickness: float,
        angle: float = 0.0,
    ) -> Compound:
        """A U of three boxes, open towards its local +x axis.

        Args:
            center: centre of the U's bounding box (x, y) [m].
            width: outer extent across the opening, along the local y axis [m].
            depth: outer extent along the local x axis, from the base to the arm tips [m].
            thickness: wall thickness [m], with 2 * thickness < width and thickness < depth.
            angle: yaw of the local x axis (the opening direction) [rad].

        Returns:
            The base and the two arms; the arms overlap the base at its two ends.
        """
        if not (math.isfinite(thickness) and 0 < thickness < depth and 2 * thickness < width):
            raise ValueError(
                f"U thickness must satisfy 0 < thickness < depth ({depth}) and "
                f"2 * thickness < width ({width}), got {thickness!r}"
            )
        centre = np.asarray(_finite_point(center, "U center"))
        rotation = _rotation(angle)
        arm_offset = 0.5 * (width - thickness)
        base_offset = -0.5 * (depth - thickness)
        local = (
            ((base_offset, 0.0), (thickness, width)),
            ((0.0, arm_offset), (depth, thickness)),
            ((0.0, -arm_offset), (depth, thickness)),
        )
        return cls(
            tuple(
                Box(tuple(centre + rotation @ np.asarray(offset)), size, angle)
                for offset, size in local
            )
        )


Obstacle = Circle | Box | Polygon | Compound
"""Any obstacle description."""


def build_shapes(obstacle: Obstacle, body: pymunk.Body) -> list[pymunk.Shape]:
    """The pymunk shapes of an obstacle, attached to ``body`` (usually the static body).

    Args:
        obstacle: the description, in world coordinates.
        body: a static body at the origin with zero angle, so that shape coordinates are world
            coordinates.

    Returns:
        One shape per convex part, not yet added to a space.
    """
    if isinstance(obstacle, Compound):
        return [shape for part in obstacle.parts for shape in build_shapes(part, body)]
    if isinstance(obstacle, Circle):
        return [pymunk.Circle(body, obstacle.radius, obstacle.center)]
    if isinstance(obstacle, Box):
        return [pymunk.Poly(body, [tuple(corner) for corner in obstacle.vertices().tolist()])]
    if isinstance(obstacle, Polygon):
        return [pymunk.Poly(body, list(obstacle.vertices))]
    raise ValueError(
        f"obstacles must be Circle, Box, Polygon or Compound, got {type(obstacle).__name__}"
    )
