"""Layer 2: the physical world (pymunk): robots, payload, obstacles, sensing and readouts.

May import: :mod:`hqp_env.common` only; never the controller.

Build a :class:`World` from robot poses and obstacle descriptions, call :meth:`World.step`
with (v, ω) commands every control period and :meth:`World.sense` for obstacle readings.
"""

from hqp_env.world.disturbances import Disturbances
from hqp_env.world.obstacles import Box, Circle, Compound, Obstacle, Polygon
from hqp_env.world.payload import PayloadSpec
from hqp_env.world.readouts import Contacts, Readout, SensorReadings
from hqp_env.world.robots import RobotSpec
from hqp_env.world.world import World

__all__ = [
    "Box",
    "Circle",
    "Compound",
    "Contacts",
    "Disturbances",
    "Obstacle",
    "PayloadSpec",
    "Polygon",
    "Readout",
    "RobotSpec",
    "SensorReadings",
    "World",
]
