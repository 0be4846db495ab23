"""Drawing primitives in world coordinates: each takes metres and a viewport, draws pixels.

Filled shapes are drawn with pygame's ``gfxdraw`` (anti-aliased outlines; a colour with an
alpha channel is blended over what is below).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pygame
from pygame import gfxdraw

from hqp_env.rendering.palette import INK, OBSTACLE, OBSTACLE_EDGE, ROBOT_EDGE, robot_color
from hqp_env.rendering.viewport import Viewport, convex_parts, part_outline
from hqp_env.scenarios.geometry import footprint
from hqp_env.world.obstacles import Circle, Obstacle
from hqp_env.world.robots import RobotSpec

__all__ = [
    "draw_arrow",
    "draw_dots",
    "draw_edges",
    "draw_grid",
    "draw_obstacles",
    "draw_polygon",
    "draw_robots",
    "pixel_ints",
]

Color = Sequence[int]

#: Pixel coordinates are clamped to this range [px]: gfxdraw takes 16-bit coordinates, and
#: anything that far off the frame is not visible anyway.
_PIXEL_LIMIT = 30000

#: The heading mark, a triangle in the body frame as fractions of (length / 2, width / 2):
#: its tip near the front edge, its base ahead of the centre (which keeps the body colour).
_HEADING_MARK = np.array([[0.85, 0.0], [0.3, 0.55], [0.3, -0.55]])


def pixel_ints(pixels: np.ndarray) -> list:
    """Pixel coordinates rounded to integers and clamped, as nested lists for pygame."""
    return np.clip(np.rint(pixels), -_PIXEL_LIMIT, _PIXEL_LIMIT).astype(int).tolist()


def draw_polygon(
    surface: pygame.Surface, corners: list, fill: Color, edge: Color | None = None
) -> None:
    """A filled polygon with an anti-aliased outline, from integer pixel corners."""
    gfxdraw.filled_polygon(surface, corners, fill)
    gfxdraw.aapolygon(surface, corners, edge if edge is not None else fill)


def _draw_disc(
    surface: pygame.Surface, center: Sequence[int], radius: int, fill: Color, edge: Color
) -> None:
    x, y = center
    gfxdraw.filled_circle(surface, x, y, radius, fill)
    gfxdraw.aacircle(surface, x, y, radius, edge)


def draw_grid(
    surface: pygame.Surface,
    viewport: Viewport,
    area: tuple[int, int, int, int],
    step: float,
    color: Color,
) -> None:
    """One-pixel lines at every multiple of ``step`` [m] of x and y across a pixel area.

    Args:
        surface: where to draw.
        viewport: the projection.
        area: (left, top, width, height) [px] to cover.
        step: grid spacing [m], > 0.
        color: line colour.
    """
    left, top, width, height = area
    corners = viewport.to_world(np.array([[left, top + height], [left + width, top]])) / step
    (x_low, y_low), (x_high, y_high) = corners.tolist()
    xs = step * np.arange(math.ceil(x_low), math.floor(x_high) + 1)
    ys = step * np.arange(math.ceil(y_low), math.floor(y_high) + 1)
    columns = pixel_ints(viewport.to_pixels(np.column_stack((xs, np.zeros_like(xs)))))
    rows = pixel_ints(viewport.to_pixels(np.column_stack((np.zeros_like(ys), ys))))
    for u, _ in columns:
        surface.fill(color, (u, top, 1, height))
    for _, v in rows:
        surface.fill(color, (left, v, width, 1))


def draw_obstacles(
    surface: pygame.Surface, viewport: Viewport, obstacles: Sequence[Obstacle]
) -> None:
    """Every convex part of every obstacle, filled, with its outline."""
    for obstacle in obstacles:
        for part in convex_parts(obstacle):
            if isinstance(part, Circle):
                center = pixel_ints(viewport.to_pixels(np.asarray(part.center)))
                radius = max(1, round(part.radius * viewport.scale))
                _draw_disc(surface, center, radius, OBSTACLE, OBSTACLE_EDGE)
            else:
                corners = pixel_ints(viewport.to_pixels(part_outline(part)))
                draw_polygon(surface, corners, OBSTACLE, OBSTACLE_EDGE)


def draw_robots(
    surface: pygame.Surface, viewport: Viewport, poses: np.ndarray, robot: RobotSpec
) -> None:
    """The robot bodies in their colours, each with a white heading mark at its front.

    The body-frame corners (the footprint at the origin) are moved to every pose at once,
    c_i = (x_i, y_i) + R(θ_i) c.

    Args:
        surface: where to draw.
        viewport: the projection.
        poses: robot centre poses (x, y, θ) [m, m, rad], shape (n, 3).
        robot: the body dimensions L x W.
    """
    body = footprint((0.0, 0.0, 0.0), robot).vertices()
    local = np.vstack((body, _HEADING_MARK * (0.5 * np.array([robot.length, robot.width]))))
    cos, sin = np.cos(poses[:, 2])[:, None], np.sin(poses[:, 2])[:, None]
    placed = np.empty((poses.shape[0], local.shape[0], 2))
    placed[..., 0] = poses[:, :1] + cos * local[:, 0] - sin * local[:, 1]
    placed[..., 1] = poses[:, 1:2] + sin * local[:, 0] + cos * local[:, 1]
    split = body.shape[0]
    for index, corners in enumerate(pixel_ints(viewport.to_pixels(placed))):
        draw_polygon(surface, corners[:split], robot_color(index), ROBOT_EDGE)
        draw_polygon(surface, corners[split:], (255, 255, 255))


def draw_edges(
    surface: pygame.Surface,
    viewport: Viewport,
    points: np.ndarray,
    edges: np.ndarray,
    colors: np.ndarray,
    width: int,
) -> None:
    """Segments between pairs of points, each in its own colour.

    Args:
        surface: where to draw.
        viewport: the projection.
        points: the points (x, y) [m], shape (n, 2).
        edges: index pairs (i, j), shape (m, 2).
        colors: RGB per edge, shape (m, 3).
        width: line width [px].
    """
    pixels = pixel_ints(viewport.to_pixels(points))
    for (i, j), color in zip(edges.tolist(), colors.tolist(), strict=True):
        pygame.draw.line(surface, color, pixels[i], pixels[j], width)


def draw_dots(
    surface: pygame.Surface,
    viewport: Viewport,
    points: np.ndarray,
    radius: int,
    fill: Color,
    edge: Color = INK,
) -> None:
    """A disc of ``radius`` pixels at each point (x, y) [m] of ``points``, shape (k, 2)."""
    for center in pixel_ints(viewport.to_pixels(points)):
        _draw_disc(surface, center, radius, fill, edge)


def draw_arrow(
    surface: pygame.Surface,
    viewport: Viewport,
    start: np.ndarray,
    angle: float,
    length: float,
    color: Color,
    width: int,
) -> None:
    """An arrow from ``start`` (x, y) [m] along ``angle`` [rad], ``length`` [m] long."""
    direction = np.array([math.cos(angle), math.sin(angle)])
    normal = np.array([-direction[1], direction[0]])
    tip = np.asarray(start) + length * direction
    head = 0.3 * length
    corners = np.array(
        [tip, tip - head * (direction - 0.5 * normal), tip - head * (direction + 0.5 * normal)]
    )
    shaft = pixel_ints(viewport.to_pixels(np.array([start, tip - 0.8 * head * direction])))
    pygame.draw.line(surface, color, shaft[0], shaft[1], width)
    draw_polygon(surface, pixel_ints(viewport.to_pixels(corners)), color)
