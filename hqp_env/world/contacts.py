"""Contact bookkeeping through pymunk's ``begin`` and ``separate`` collision callbacks.

The callbacks run only when a pair of shapes starts or stops touching, so a world without
contacts pays nothing per substep. A control period's contacts are the pairs touching when it
starts plus the pairs that begin to touch during it.
"""

from __future__ import annotations

from typing import Any

import pymunk

from hqp_env.world.layers import Layer
from hqp_env.world.readouts import Contacts

__all__ = ["ContactMonitor"]

_NO_CONTACTS = Contacts()


class ContactMonitor:
    """Watches robot-obstacle, payload-obstacle and robot-robot contacts in a space.

    Args:
        space: the space whose collisions to watch.
        robot_shapes: the robots' shapes, in robot order.
        obstacle_of_shape: the obstacle index of every obstacle shape.
    """

    def __init__(
        self,
        space: pymunk.Space,
        robot_shapes: list[pymunk.Shape],
        obstacle_of_shape: dict[pymunk.Shape, int],
    ) -> None:
        self._robot = {shape: i for i, shape in enumerate(robot_shapes)}
        self._obstacle = obstacle_of_shape
        self._touching: set[frozenset[pymunk.Shape]] = set()
        self._period: set[frozenset[pymunk.Shape]] = set()
        for kinds in (
            (Layer.ROBOT, Layer.OBSTACLE),
            (Layer.PAYLOAD, Layer.OBSTACLE),
            (Layer.ROBOT, Layer.ROBOT),
        ):
            space.on_collision(*kinds, begin=self._begin, separate=self._separate)

    def _begin(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: Any) -> None:
        pair = frozenset(arbiter.shapes)
        self._touching.add(pair)
        self._period.add(pair)

    def _separate(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: Any) -> None:
        self._touching.discard(frozenset(arbiter.shapes))

    def start_period(self) -> None:
        """Forget the last period's contacts except those still touching."""
        self._period = set(self._touching)

    def period_contacts(self) -> Contacts:
        """The pairs that touched since :meth:`start_period`, by obstacle and robot index."""
        if not self._period:
            return _NO_CONTACTS
        robot_obstacle, payload_obstacle, robot_robot = set(), set(), set()
        for pair in self._period:
            robots = sorted(self._robot[shape] for shape in pair if shape in self._robot)
            obstacles = [self._obstacle[shape] for shape in pair if shape in self._obstacle]
            if len(robots) == 2:
                robot_robot.add((robots[0], robots[1]))
            elif robots:
                robot_obstacle.add((robots[0], obstacles[0]))
            else:
                payload_obstacle.add(obstacles[0])
        return Contacts(
            robot_obstacle=tuple(sorted(robot_obstacle)),
            payload_obstacle=tuple(sorted(payload_obstacle)),
            robot_robot=tuple(sorted(robot_robot)),
        )
