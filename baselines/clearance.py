r"""True clearance of the robot bodies and the payload plate from the obstacles, from a log.

The bodies are rectangles: each robot's footprint (:class:`~hqp_env.world.RobotSpec`, centred
on its logged centre pose) and, once mounted, the plate: the rectangle of the log's
``payload_size`` (the world's own plate) centred on the logged payload pose.

The signed distance of a rectangle to an obstacle part is computed with pymunk queries on the
obstacles' own shapes (:func:`~hqp_env.world.obstacles.build_shapes`): for overlapping shapes
the deepest contact's (negative) distance; otherwise, for a disc, the distance of its centre to
the rectangle minus its radius, and for a convex polygon the smallest distance of a vertex of
either shape to the other (exact for disjoint convex polygons). The minimum over all periods
and bodies is found by branch and bound: the distance of a body's centre to the nearest
obstacle minus the body's circumradius is a lower bound, and exact distances are computed in
the order of these bounds until a bound exceeds the best distance found.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pymunk

from hqp_env.scenarios.geometry import footprint
from hqp_env.sim.mission import MissionLog
from hqp_env.world.obstacles import Box, Obstacle, build_shapes
from hqp_env.world.robots import RobotSpec

__all__ = ["ClearanceGauge", "min_clearance", "plate_half_extents"]

_ALL = pymunk.ShapeFilter()


def plate_half_extents(log: MissionLog) -> np.ndarray | None:
    """Half length and half width [m] of the plate, or ``None`` if it was never mounted."""
    if not np.isfinite(log.payload_size).all():
        return None
    return 0.5 * log.payload_size


class ClearanceGauge:
    """Signed distances [m] of rectangles to the nearest of a set of obstacles.

    Args:
        obstacles: the obstacles, in world coordinates.
    """

    def __init__(self, obstacles: Sequence[Obstacle]) -> None:
        self._space = pymunk.Space(threaded=False)
        self._parts = [
            shape
            for obstacle in obstacles
            for shape in build_shapes(obstacle, self._space.static_body)
        ]
        if self._parts:
            self._space.add(*self._parts)
        # Query rectangles hang on a body of their own at the origin (world coordinates).
        self._body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)

    @property
    def empty(self) -> bool:
        """Whether there is no obstacle (every distance is infinite)."""
        return not self._parts

    def centre_distance(self, point: Sequence[float]) -> float:
        """Signed distance of a point to the nearest obstacle (inf without obstacles)."""
        if not self._parts:
            return math.inf
        info = self._space.point_query_nearest(tuple(point), math.inf, _ALL)
        return math.inf if info is None else float(info.distance)

    def box_distance(self, box: Box) -> float:
        """Signed distance of a rectangle to the nearest obstacle; negative when overlapping."""
        (shape,) = build_shapes(box, self._body)
        shape.cache_bb()
        # pymunk's contact depth is reliable for polygon pairs only; discs use point queries.
        depths = {
            info.shape: min(point.distance for point in info.contact_point_set.points)
            for info in self._space.shape_query(shape)
            if isinstance(info.shape, pymunk.Poly) and info.contact_point_set.points
        }
        corners = box.vertices().tolist()
        best = math.inf
        for part in self._parts:
            if isinstance(part, pymunk.Circle):
                distance = shape.point_query(part.offset).distance - part.radius
            elif part in depths:
                distance = depths[part]
            else:
                own = min(part.point_query(tuple(corner)).distance for corner in corners)
                other = min(shape.point_query(vertex).distance for vertex in part.get_vertices())
                distance = min(own, other)
            best = min(best, distance)
        return float(best)


def min_clearance(
    log: MissionLog,
    obstacles: Sequence[Obstacle],
    *,
    robot: RobotSpec | None = None,
) -> float:
    """Smallest signed distance [m] of a robot body or the plate to an obstacle over a log.

    Args:
        log: the mission's log (poses after every period, payload poses).
        obstacles: the scenario's obstacles.
        robot: the robot body (Husky ``RobotSpec()`` by default).

    Returns:
        The clearance; negative for a penetration, inf without obstacles.
    """
    gauge = ClearanceGauge(obstacles)
    if gauge.empty:
        return math.inf
    robot = robot if robot is not None else RobotSpec()
    half = plate_half_extents(log)
    candidates: list[tuple[float, Box]] = []
    robot_reach = 0.5 * math.hypot(robot.length, robot.width)
    for row, poses in enumerate(log.poses):
        for pose in poses:
            bound = gauge.centre_distance(pose[:2]) - robot_reach
            candidates.append((bound, footprint(pose, robot)))
        plate = log.payload_poses[row]
        if half is not None and np.isfinite(plate[0]):
            box = Box(tuple(plate[:2]), tuple(2.0 * half), float(plate[2]))
            candidates.append((gauge.centre_distance(plate[:2]) - float(np.hypot(*half)), box))
    candidates.sort(key=lambda item: item[0])
    best = math.inf
    for bound, box in candidates:
        if bound >= best:
            break
        best = min(best, gauge.box_distance(box))
    return best
