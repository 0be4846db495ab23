"""The offscreen surface the renderer draws on, and its pixels as a numpy array.

Drawing happens on an ordinary 32-bit surface (pygame's anti-aliased lines leave stray pixels
on 24-bit ones). Reading out, it is blitted onto a 24-bit surface whose pixel bytes are in R,
G, B order, and that surface's rows are copied: about 0.2 ms at 640 x 480, where pygame's
``image.tobytes`` or ``surfarray`` take 0.7 to 1.3 ms.
"""

from __future__ import annotations

import numpy as np
import pygame

__all__ = ["Canvas"]

_RGB_MASKS = (0x0000FF, 0x00FF00, 0xFF0000, 0)


class Canvas:
    """An offscreen drawing surface of ``width`` x ``height`` pixels (no display needed).

    Attributes:
        surface: the 32-bit surface to draw on.
    """

    def __init__(self, width: int, height: int) -> None:
        self.surface = pygame.Surface((width, height))
        self._rgb = pygame.Surface((width, height), 0, 24, _RGB_MASKS)

    def array(self) -> np.ndarray:
        """A copy of the surface's pixels, shape (height, width, 3), uint8 RGB."""
        rgb = self._rgb
        rgb.blit(self.surface, (0, 0))
        width, height = rgb.get_size()
        rows = np.frombuffer(rgb.get_buffer(), dtype=np.uint8).reshape(height, rgb.get_pitch())
        return rows[:, : 3 * width].reshape(height, width, 3).copy()
