"""Colours of the renderer (RGB, 0-255) and the colour scale of the formation errors."""

from __future__ import annotations

import numpy as np

__all__ = [
    "ERROR_SCALE",
    "FLOOR",
    "GOAL",
    "GRID",
    "INK",
    "OBSTACLE",
    "OBSTACLE_EDGE",
    "PANEL",
    "PLATE",
    "PLATE_EDGE",
    "REMAINING_GOAL",
    "ROBOT_COLORS",
    "ROBOT_EDGE",
    "STAGE_COLORS",
    "error_colors",
    "lighter",
    "robot_color",
]

FLOOR = (250, 250, 247)
GRID = (228, 229, 224)
PANEL = (238, 239, 235)
INK = (30, 33, 38)
OBSTACLE = (96, 104, 116)
OBSTACLE_EDGE = (52, 57, 66)
ROBOT_EDGE = (40, 44, 52)
PLATE = (222, 170, 80, 64)
"""The payload plate: translucent (alpha 64 of 255), so the robots under it stay visible."""
PLATE_EDGE = (150, 100, 30)
GOAL = (40, 90, 200)
REMAINING_GOAL = (150, 165, 200)
STAGE_COLORS = {"S1": (200, 110, 20), "S2": (30, 130, 60)}
"""Colour of the stage label: S1 (forming) orange, S2 (carrying) green."""

ROBOT_COLORS = (
    (66, 133, 190),
    (226, 120, 50),
    (90, 160, 90),
    (190, 80, 90),
    (140, 110, 180),
    (150, 110, 90),
    (210, 120, 170),
    (120, 120, 120),
    (170, 170, 60),
    (60, 170, 180),
)
"""Body colours, robot i taking entry i modulo 10."""

ERROR_SCALE = np.array([[40, 160, 70], [235, 190, 40], [210, 40, 40]], dtype=float)
"""The error colour scale: green at 0, yellow at half the limit, red at and above it."""


def robot_color(index: int) -> tuple[int, int, int]:
    """The body colour of robot ``index``."""
    return ROBOT_COLORS[index % len(ROBOT_COLORS)]


def lighter(color: tuple[int, int, int], amount: float) -> tuple[int, int, int]:
    """``color`` mixed with white: ``amount`` 0 keeps it, 1 gives white."""
    return tuple(round(c + amount * (255 - c)) for c in color)


def error_colors(errors: np.ndarray, limit: float) -> np.ndarray:
    """Colours of errors on the green-yellow-red scale, shape (m, 3), uint8.

    With t = min(|e| / limit, 1), the colour runs linearly from green (t = 0) to yellow
    (t = 1/2) and on to red (t = 1): every |e| >= limit is full red.

    Args:
        errors: errors [m], shape (m,).
        limit: the error [m] drawn full red, > 0.
    """
    position = 2.0 * np.minimum(np.abs(np.asarray(errors, dtype=float)) / limit, 1.0)
    lower = np.minimum(position.astype(int), 1)
    fraction = (position - lower)[:, None]
    mixed = ERROR_SCALE[lower] * (1.0 - fraction) + ERROR_SCALE[lower + 1] * fraction
    return np.rint(mixed).astype(np.uint8)
