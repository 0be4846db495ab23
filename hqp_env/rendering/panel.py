"""The header strip above the scene: two lines of status text and the edge-error legend."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pygame

from hqp_env.rendering.palette import INK, PANEL, error_colors

__all__ = ["Panel", "Segment"]

Segment = tuple[str, tuple[int, int, int]]
"""A piece of a text line and its colour."""

#: Width of the legend's colour bar [px] and its height as a fraction of the line height.
_BAR_WIDTH = 90
_BAR_HEIGHT = 0.45


class Panel:
    """Two text lines in a strip at the top of the frame; the scene is drawn below it.

    Args:
        width: frame width [px].
        font_size: text height [px].
    """

    def __init__(self, width: int, font_size: int) -> None:
        if not pygame.font.get_init():
            pygame.font.init()
        self._font = pygame.font.Font(None, font_size)
        self._line = self._font.get_linesize()
        self._pad = max(2, self._line // 4)
        self.width = width
        self.height = 2 * self._line + 2 * self._pad
        """Height [px] of the strip."""

    def draw_legend(self, surface: pygame.Surface, limit: float, grid_step: float) -> None:
        """The strip's background and, on its right, the edge-error colour bar and grid step.

        Args:
            surface: the frame.
            limit: the edge error [m] drawn full red.
            grid_step: the spacing [m] of the floor grid.
        """
        surface.fill(PANEL, pygame.Rect(0, 0, self.width, self.height))
        pygame.draw.line(surface, INK, (0, self.height - 1), (self.width, self.height - 1))
        font, pad, line = self._font, self._pad, self._line
        low, high = font.render("0", True, INK), font.render(f"{limit:g} m", True, INK)
        title = font.render("edge error", True, INK)
        right = self.width - pad
        bar_left = right - high.get_width() - pad - _BAR_WIDTH
        bar_height = max(3, round(_BAR_HEIGHT * line))
        bar_top = pad + (line - bar_height) // 2
        colors = error_colors(np.linspace(0.0, limit, _BAR_WIDTH), limit)
        for column, color in enumerate(colors.tolist()):
            x = bar_left + column
            pygame.draw.line(surface, color, (x, bar_top), (x, bar_top + bar_height - 1))
        surface.blit(high, (right - high.get_width(), pad))
        surface.blit(low, (bar_left - pad - low.get_width(), pad))
        surface.blit(title, (bar_left - 2 * pad - low.get_width() - title.get_width(), pad))
        grid = font.render(f"grid {grid_step:g} m", True, INK)
        surface.blit(grid, (right - grid.get_width(), pad + line))

    def draw_status(self, surface: pygame.Surface, lines: Sequence[Sequence[Segment]]) -> None:
        """Two lines of text at the strip's left, each a sequence of (text, RGB) segments."""
        for row, segments in enumerate(lines[:2]):
            x, y = self._pad, self._pad + row * self._line
            for text, color in segments:
                image = self._font.render(text, True, color)
                surface.blit(image, (x, y))
                x += image.get_width()
