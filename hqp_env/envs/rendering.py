"""The environments' rendering: a :class:`~hqp_env.rendering.render.TransportRenderer` per scenario.

The drawing itself lives in :mod:`hqp_env.rendering.render` (pygame, imported on first use, so the
environments work without a display until something is rendered).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hqp_env.sim.simulation import TransportSimulation
from hqp_env.world.specs import check_count

__all__ = ["RENDER_FPS", "RENDER_MODES", "EnvRenderer", "instance_metadata"]

RENDER_MODES = ("human", "rgb_array")
"""Accepted ``render_mode`` values (besides ``None``)."""
RENDER_FPS = 20
"""Frames per second in the environment classes' metadata: real time at the default dt of
0.05 s. Each instance's ``metadata["render_fps"]`` is 1 / dt of its own period."""


def instance_metadata(metadata: dict[str, Any], dt: float) -> dict[str, Any]:
    """A copy of a class's ``metadata`` with ``render_fps`` = 1 / dt [1/s] (real time)."""
    return {**metadata, "render_fps": 1.0 / dt}


def _check_size(width: object, height: object) -> None:
    """Raise ValueError unless (width, height) is a frame size the renderer can draw."""
    from hqp_env.rendering.render import MIN_HEIGHT, MIN_WIDTH

    for name, value, smallest in (
        ("render_width", width, MIN_WIDTH),
        ("render_height", height, MIN_HEIGHT),
    ):
        check_count(value, name, smallest, unit="pixels")


class EnvRenderer:
    """Draws the simulation of the current episode.

    Args:
        render_mode: ``"human"`` (a pygame window), ``"rgb_array"`` or ``None``.
        fps: frame rate of ``human`` rendering [1/s] (1 / dt shows real time).
        width: frame width [px], an integer >= :data:`~hqp_env.rendering.render.MIN_WIDTH` (320).
        height: frame height [px], an integer >= :data:`~hqp_env.rendering.render.MIN_HEIGHT` (240).

    The frame size is checked here, with a render mode (without one it is unused, and
    pygame is not imported).

    Raises:
        ValueError: for an unknown render mode, or a frame size the renderer cannot draw.
    """

    def __init__(
        self, render_mode: str | None, fps: float, width: int = 640, height: int = 480
    ) -> None:
        if render_mode is not None and render_mode not in RENDER_MODES:
            raise ValueError(
                f"render_mode must be None or one of {RENDER_MODES}, got {render_mode!r}"
            )
        if render_mode is not None:
            _check_size(width, height)
        self.render_mode = render_mode
        self.fps = fps
        self.width = width
        self.height = height
        self._renderer: Any = None

    def reset(self) -> None:
        """Clear the trails (a new episode); the renderer refits its view to a new scenario."""
        if self._renderer is not None:
            self._renderer.reset()

    def render(self, simulation: TransportSimulation) -> np.ndarray | None:
        """The frame (height, width, 3) uint8 in ``rgb_array`` mode; shown in ``human`` mode.

        Returns:
            The frame for ``rgb_array``; ``None`` for ``human`` and without a render mode.
        """
        if self.render_mode is None:
            return None
        if self._renderer is None:
            from hqp_env.rendering.render import TransportRenderer

            self._renderer = TransportRenderer(
                simulation.scenario, width=self.width, height=self.height
            )
        frame = self._renderer.draw(simulation)
        if self.render_mode == "human":
            self._renderer.show(frame, self.fps)
            return None
        return frame

    def close(self) -> None:
        """Close the renderer (and its window)."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
