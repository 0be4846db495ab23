r"""The view: world metres to pixels, fitted to a scenario.

A point (x, y) [m] of the world lands at pixel column u and row v (rows grow downwards, so
the world's y axis points up on screen):

.. math:: u = u_0 + s\,(x - x_0), \qquad v = v_0 - s\,(y - y_0),

with s [px/m] the scale, (x_0, y_0) the centre of the fitted region and (u_0, v_0) the centre
of the drawing area. The scale is the same along both axes, so shapes keep their proportions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hqp_env.scenarios import Scenario
from hqp_env.scenarios.geometry import footprint, placed_shape
from hqp_env.world.obstacles import Box, Circle, Compound, ConvexObstacle, Obstacle, Polygon
from hqp_env.world.robots import RobotSpec

__all__ = ["Viewport", "convex_parts", "part_outline", "scenario_bounds"]


def convex_parts(obstacle: Obstacle) -> tuple[ConvexObstacle, ...]:
    """The convex pieces of an obstacle: a compound's parts, or the obstacle itself."""
    return obstacle.parts if isinstance(obstacle, Compound) else (obstacle,)


def part_outline(part: Box | Polygon) -> np.ndarray:
    """The corners [m] of a box or convex polygon, shape (k, 2), in order."""
    return part.vertices() if isinstance(part, Box) else np.asarray(part.vertices)


def _part_extent(part: ConvexObstacle) -> np.ndarray:
    """Points [m] whose bounding box is the part's, shape (k, 2)."""
    if isinstance(part, Circle):
        return np.asarray(part.center) + part.radius * np.array([[-1.0, -1.0], [1.0, 1.0]])
    return part_outline(part)


def scenario_bounds(scenario: Scenario, robot: RobotSpec) -> np.ndarray:
    """The region [m] a scenario's mission covers: (x_min, y_min, x_max, y_max).

    It holds the start footprints of the robots, the obstacles, and around every goal the
    desired offset points placed at the goal widened by the reach of a body from its offset
    point, l + sqrt((L/2)² + (W/2)²), so that the robots fit at the goal whatever their
    headings.

    Args:
        scenario: the mission.
        robot: the body dimensions L x W of every robot.
    """
    reach = scenario.params.offset_length + math.hypot(0.5 * robot.length, 0.5 * robot.width)
    widen = reach * np.array([[-1.0, -1.0], [1.0, 1.0]])
    points = [footprint(pose, robot).vertices() for pose in scenario.robots]
    for goal in scenario.goals:
        placed = placed_shape(scenario.shape, goal)
        points.append(placed.min(axis=0) + widen[0])
        points.append(placed.max(axis=0) + widen[1])
    for obstacle in scenario.obstacles:
        points.extend(_part_extent(part) for part in convex_parts(obstacle))
    stacked = np.vstack(points)
    return np.concatenate((stacked.min(axis=0), stacked.max(axis=0)))


@dataclass(frozen=True)
class Viewport:
    """A uniform scaling of world metres onto a rectangle of pixels, y up.

    Attributes:
        scale: s, pixels per metre.
        world_center: (x_0, y_0) [m], the world point at the centre of the drawing area.
        pixel_center: (u_0, v_0) [px], the centre of the drawing area.
    """

    scale: float
    world_center: tuple[float, float]
    pixel_center: tuple[float, float]

    @classmethod
    def fit(cls, bounds: np.ndarray, area: tuple[int, int, int, int], margin: float) -> Viewport:
        """The largest view of a region, with a margin, that fits in a pixel rectangle.

        Args:
            bounds: (x_min, y_min, x_max, y_max) [m] of the region to show.
            area: (left, top, width, height) [px] of the drawing area.
            margin: free border [m] added on every side of the region, >= 0.
        """
        x_min, y_min, x_max, y_max = (float(value) for value in bounds)
        left, top, width, height = area
        span_x = x_max - x_min + 2.0 * margin
        span_y = y_max - y_min + 2.0 * margin
        return cls(
            scale=min(width / span_x, height / span_y),
            world_center=(0.5 * (x_min + x_max), 0.5 * (y_min + y_max)),
            pixel_center=(left + 0.5 * width, top + 0.5 * height),
        )

    def to_pixels(self, points: np.ndarray) -> np.ndarray:
        """Pixel coordinates (u, v) of world points (x, y) [m], float, same shape as ``points``."""
        points = np.asarray(points, dtype=float)
        x0, y0 = self.world_center
        u0, v0 = self.pixel_center
        pixels = np.empty_like(points)
        pixels[..., 0] = u0 + self.scale * (points[..., 0] - x0)
        pixels[..., 1] = v0 - self.scale * (points[..., 1] - y0)
        return pixels

    def to_world(self, pixels: np.ndarray) -> np.ndarray:
        """World points (x, y) [m] of pixel coordinates (u, v): the inverse of :meth:`to_pixels`."""
        pixels = np.asarray(pixels, dtype=float)
        x0, y0 = self.world_center
        u0, v0 = self.pixel_center
        points = np.empty_like(pixels)
        points[..., 0] = x0 + (pixels[..., 0] - u0) / self.scale
        points[..., 1] = y0 - (pixels[..., 1] - v0) / self.scale
        return points
