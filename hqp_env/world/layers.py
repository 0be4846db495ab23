"""Who collides with whom: pymunk collision categories, masks and collision types.

Robots collide with obstacles and with each other; the payload collides with obstacles only,
so it can lie over the robots that carry it; obstacles are static and never meet each other.
Pymunk lets two shapes collide when each one's categories meet the other's mask.
"""

from __future__ import annotations

from enum import IntEnum

import pymunk

__all__ = ["OBSTACLE_FILTER", "PAYLOAD_FILTER", "ROBOT_FILTER", "Layer"]


class Layer(IntEnum):
    """Collision types (``shape.collision_type``), used to report contacts."""

    ROBOT = 1
    PAYLOAD = 2
    OBSTACLE = 3


_ROBOT_BIT = 0b001
_PAYLOAD_BIT = 0b010
_OBSTACLE_BIT = 0b100

ROBOT_FILTER = pymunk.ShapeFilter(categories=_ROBOT_BIT, mask=_ROBOT_BIT | _OBSTACLE_BIT)
PAYLOAD_FILTER = pymunk.ShapeFilter(categories=_PAYLOAD_BIT, mask=_OBSTACLE_BIT)
OBSTACLE_FILTER = pymunk.ShapeFilter(categories=_OBSTACLE_BIT, mask=_ROBOT_BIT | _PAYLOAD_BIT)
