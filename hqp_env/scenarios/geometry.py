"""Geometric checks of a scenario, by pymunk queries in a throwaway space.

The obstacles' shapes come from :func:`hqp_env.world.obstacles.build_shapes`, a robot's
footprint is a :class:`~hqp_env.world.obstacles.Box` and the payload plate is the one
:class:`~hqp_env.world.payload.Payload` builds, so no geometry is written twice. Pymunk
counts touching shapes as overlapping: two footprints that only touch are reported.

Overlap depths [m] are those of pymunk's queries, as in ``baselines.clearance``: for a
rectangle and a polygon part, the penetration depth of their contact (how far one must move
for them to separate); for a rectangle and a disc, the disc's radius minus the signed
distance of its centre to the rectangle (pymunk's contact depth is not reliable for discs).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pymunk

from hqp_env.control.tasks import FormationTask
from hqp_env.world.obstacles import Box, Obstacle, build_shapes
from hqp_env.world.payload import Payload, PayloadSpec
from hqp_env.world.robots import RobotSpec

__all__ = [
    "ObstacleMap",
    "body_reach",
    "footprint",
    "overlapping_footprints",
    "passing_clearance",
    "placed_shape",
    "plate_footprint",
]

_ALL = pymunk.ShapeFilter()


def footprint(pose: Sequence[float], robot: RobotSpec) -> Box:
    """The body rectangle of a robot whose centre pose is (x, y, θ) [m, m, rad]."""
    x, y, theta = (float(value) for value in pose)
    return Box((x, y), (robot.length, robot.width), theta)


def body_reach(robot: RobotSpec, offset_length: float) -> float:
    """The farthest a robot's body reaches from its offset point [m], whatever its heading.

    The offset point lies ``offset_length`` l [m] ahead of the centre on the body's axis, so
    the farthest corners are the rear ones: hypot(length / 2 + l, width / 2) (0.751 m for a
    Husky and l = 0.2 m). A robot pinned to the plate turns about its offset point, so the
    disc of this radius around the point holds its body at any heading.
    """
    return math.hypot(0.5 * robot.length + abs(offset_length), 0.5 * robot.width)


def plate_footprint(
    pin_points: np.ndarray, yaw: float, offset_length: float, spec: PayloadSpec
) -> Box:
    """The payload plate the world mounts on pin holes at ``pin_points`` with axes ``yaw``.

    It is built by :class:`~hqp_env.world.payload.Payload` itself (in a throwaway space), so
    it is the world's plate: the bounding box of the pin holes along the yaw axes, widened
    by ``spec.margin`` on every side.

    Args:
        pin_points: the pin holes (x, y) [m], shape (n, 2); the simulation mounts on the
            desired shape placed at the formation pose (:func:`placed_shape`).
        yaw: the plate's axes [rad]; the simulation uses the formation pose's ψ.
        offset_length: l [m], where the pins sit ahead of the robot centres.
        spec: the plate's margin (its mass and friction do not matter here).
    """
    space = pymunk.Space(threaded=False)
    robots = [pymunk.Body(body_type=pymunk.Body.KINEMATIC) for _ in range(len(pin_points))]
    plate = Payload(space, robots, np.asarray(pin_points, dtype=float), offset_length, spec, yaw)
    x, y = plate.body.position
    length, width = plate.size.tolist()
    return Box((float(x), float(y)), (length, width), float(plate.body.angle))


def overlapping_footprints(poses: np.ndarray, robot: RobotSpec) -> list[tuple[int, int]]:
    """Pairs (i, j), i < j, of robots whose footprints overlap or touch.

    Args:
        poses: robot centre poses (x, y, θ) [m, m, rad], shape (n, 3).
        robot: the body dimensions.
    """
    space = pymunk.Space(threaded=False)
    robot_of_shape: dict[pymunk.Shape, int] = {}
    pairs = []
    for index, pose in enumerate(poses.tolist()):
        (shape,) = build_shapes(footprint(pose, robot), space.static_body)
        hits = sorted(robot_of_shape[info.shape] for info in space.shape_query(shape))
        pairs.extend((other, index) for other in hits)
        space.add(shape)
        robot_of_shape[shape] = index
    return sorted(pairs)


class ObstacleMap:
    """The obstacles of a scenario as pymunk shapes, for point, footprint and segment queries.

    Args:
        obstacles: the obstacle descriptions; results name them by their index.
    """

    def __init__(self, obstacles: Sequence[Obstacle]) -> None:
        self._space = pymunk.Space(threaded=False)
        self._obstacle_of_shape: dict[pymunk.Shape, int] = {}
        for index, obstacle in enumerate(obstacles):
            for shape in build_shapes(obstacle, self._space.static_body):
                self._obstacle_of_shape[shape] = index
        if self._obstacle_of_shape:
            self._space.add(*self._obstacle_of_shape)

    def _indices(self, shapes: Sequence[pymunk.Shape]) -> list[int]:
        return sorted({self._obstacle_of_shape[shape] for shape in shapes})

    def containing(self, point: Sequence[float]) -> list[int]:
        """Indices of the obstacles with the point strictly inside."""
        x, y = (float(value) for value in point)
        return self._indices([info.shape for info in self._space.point_query((x, y), 0.0, _ALL)])

    def touching(self, box: Box) -> list[int]:
        """Indices of the obstacles that overlap or touch a rectangle."""
        return list(self.overlaps(box))

    def overlaps(self, box: Box) -> dict[int, float]:
        """The obstacles that overlap or touch a rectangle, with their overlap depths [m].

        Returns:
            Obstacle index to depth (>= 0; 0 when they only touch), in index order. An
            obstacle of several parts gives its deepest part's depth.
        """
        (shape,) = build_shapes(box, self._space.static_body)
        shape.cache_bb()
        depths: dict[int, float] = {}
        for info in self._space.shape_query(shape):
            part = info.shape
            if isinstance(part, pymunk.Circle):
                depth = part.radius - shape.point_query(part.offset).distance
            else:
                depth = -min(
                    (point.distance for point in info.contact_point_set.points), default=0.0
                )
            index = self._obstacle_of_shape[part]
            depths[index] = max(depths.get(index, 0.0), depth, 0.0)
        return dict(sorted(depths.items()))

    def disc_overlaps(self, center: Sequence[float], radius: float) -> dict[int, float]:
        """The obstacles closer than ``radius`` [m] to a point, with the disc's overlap depth.

        Returns:
            Obstacle index to depth [m]: ``radius`` minus the point's signed distance to the
            obstacle (its nearest part), in index order.
        """
        x, y = (float(value) for value in center)
        depths: dict[int, float] = {}
        for info in self._space.point_query((x, y), radius, _ALL):
            index = self._obstacle_of_shape[info.shape]
            depths[index] = max(depths.get(index, 0.0), radius - info.distance)
        return dict(sorted(depths.items()))

    def near_segment(
        self, start: Sequence[float], end: Sequence[float], radius: float
    ) -> list[int]:
        """Indices of the obstacles closer than ``radius`` [m] to the segment start-end.

        A segment with no obstacle nearer than ``radius`` is the axis of a free corridor of
        width 2 * radius. ``radius`` = 0 gives the obstacles the segment crosses or lies in.
        """
        a = tuple(float(value) for value in start)
        b = tuple(float(value) for value in end)
        return self._indices([info.shape for info in self._space.segment_query(a, b, radius, _ALL)])


def placed_shape(shape: np.ndarray, pose: Sequence[float]) -> np.ndarray:
    r"""The offset points of a shape placed at a formation pose (x, y, ψ).

    The formation frame's origin is the shape's centroid q̄ and its yaw is ψ (docs/method.md
    §3): p_i = (x, y) + R(ψ) (q_i - q̄), shape (n, 2). The placed points have formation
    pose (x, y, ψ) for :meth:`~hqp_env.control.tasks.NavigationTask.formation_pose`.
    """
    x, y, psi = (float(value) for value in pose)
    c, s = np.cos(psi), np.sin(psi)
    return (shape - shape.mean(axis=0)) @ np.array([[c, s], [-s, c]]) + np.array([x, y])


def passing_clearance(shape: np.ndarray, payload_margin: float, safety_distance: float) -> float:
    r"""The clearance [m] from obstacles that the centroid's path needs for the team to pass.

    max(R + d_s, √2 (R + m)), R the largest distance of a shape point from the shape's
    centroid. The first term keeps every offset point d_s from the obstacles (a Husky body lies
    within 0.75 m of its offset point when l = 0.2 m, so d_s = 0.8 m covers it). The second
    covers the payload plate: a box around the offset points, m wider on every side, hence
    within √2 (R + m) of the centroid whatever its yaw.

    Args:
        shape: desired offset points q_i [m], shape (n, 2).
        payload_margin: the plate's margin m [m] (``PayloadSpec.margin``).
        safety_distance: d_s [m] (``ControllerParams.individual_safety_distance``).
    """
    reach = FormationTask(shape).radius
    return max(reach + safety_distance, math.sqrt(2.0) * (reach + payload_margin))
