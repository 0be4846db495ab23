"""The paths of the robots' offset points on screen, one bounded polyline per robot."""

from __future__ import annotations

from collections import deque

import pygame

from hqp_env.rendering.palette import lighter, robot_color

__all__ = ["Trails"]

#: How far a trail is mixed with white, so that it stays behind the bodies (0 to 1).
_FADE = 0.45
#: Least distance [px] (along u or v) of a new trail point from the last one kept.
_SPACING = 2


class Trails:
    """Pixel paths, one per robot, each keeping its latest ``length`` points.

    A point is kept only when it lies at least ``_SPACING`` pixels (along u or v) from the
    last one kept, so a robot at rest does not fill its trail and pixel jitter is dropped.

    Args:
        length: most points kept per robot, >= 2.
    """

    def __init__(self, length: int) -> None:
        self._length = length
        self._paths: list[deque[tuple[int, int]]] = []

    def clear(self) -> None:
        """Forget every path."""
        self._paths = []

    def add(self, pixels: list[list[int]]) -> None:
        """Append one integer pixel point (u, v) per robot (a new robot count starts afresh)."""
        if len(self._paths) != len(pixels):
            self._paths = [deque(maxlen=self._length) for _ in pixels]
        for path, (u, v) in zip(self._paths, pixels, strict=True):
            if not path or max(abs(u - path[-1][0]), abs(v - path[-1][1])) >= _SPACING:
                path.append((u, v))

    def draw(self, surface: pygame.Surface) -> None:
        """Each path as an anti-aliased polyline in a light shade of its robot's colour."""
        for index, path in enumerate(self._paths):
            if len(path) > 1:
                pygame.draw.aalines(surface, lighter(robot_color(index), _FADE), False, path)
