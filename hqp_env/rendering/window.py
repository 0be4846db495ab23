"""The ``human`` display: one pygame window that shows frames at a given rate."""

from __future__ import annotations

import math
import numbers

import numpy as np
import pygame

__all__ = ["Window"]


class Window:
    """A pygame window, opened by the first frame and closed by :meth:`close`.

    pygame has a single display, so all windows of a process share it.

    Args:
        caption: the window title.
    """

    def __init__(self, caption: str) -> None:
        self._caption = caption
        self._screen: pygame.Surface | None = None
        self._clock: pygame.time.Clock | None = None

    @property
    def is_open(self) -> bool:
        """Whether the window is on screen."""
        return self._screen is not None

    def show(self, frame: np.ndarray, fps: float) -> None:
        """Put a frame on screen and wait until 1 / fps has passed since the previous one.

        Opens the window on the first call (or after the user closed it). Window events are
        handled here; closing the window by hand closes it until the next frame.

        Args:
            frame: the image, shape (height, width, 3), uint8 RGB.
            fps: frames per second to keep to, > 0.

        Raises:
            ValueError: for a frame of another shape or type, or a bad frame rate.
        """
        frame = np.asarray(frame)
        if frame.ndim != 3 or frame.shape[2] != 3 or frame.dtype != np.uint8:
            raise ValueError(
                "frame must be an RGB image of shape (height, width, 3) and dtype uint8 (what "
                f"TransportRenderer.draw returns), got shape {frame.shape} and dtype {frame.dtype}"
            )
        if (
            isinstance(fps, bool)
            or not isinstance(fps, numbers.Real)
            or not (math.isfinite(fps) and fps > 0)
        ):
            raise ValueError(f"fps must be a finite number of frames per second > 0, got {fps!r}")
        height, width = frame.shape[:2]
        if self._screen is None or self._screen.get_size() != (width, height):
            pygame.display.init()
            self._screen = pygame.display.set_mode((width, height))
            pygame.display.set_caption(self._caption)
            self._clock = pygame.time.Clock()
        image = pygame.image.frombuffer(
            np.ascontiguousarray(frame).tobytes(), (width, height), "RGB"
        )
        self._screen.blit(image, (0, 0))
        pygame.display.flip()
        if any(event.type == pygame.QUIT for event in pygame.event.get()):
            self.close()
            return
        self._clock.tick(fps)

    def close(self) -> None:
        """Close the window if it is open; safe to call any number of times."""
        if self._screen is not None:
            pygame.display.quit()
            self._screen = None
            self._clock = None
