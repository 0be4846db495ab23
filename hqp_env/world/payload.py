r"""The payload: a rectangular plate pinned at every robot's offset point.

When mounted, the plate is placed at rest over the formation: in a frame whose yaw ψ is the
circular mean of the robot headings, ψ = atan2(Σ sin θ_i, Σ cos θ_i), it covers the bounding
box of the offset points p_i plus a margin on every side. One ``PivotJoint`` per robot (a
revolute joint about the vertical axis, docs/method.md §1) joins the robot body at
(l, 0) in the robot frame to the plate at the same world point, so the pins start with no
error. The pins keep pymunk's default error correction and unlimited force. The plate's pose
and the pins' forces are read with the robots' state (``WheelDrive.carry``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pymunk

from hqp_env.world.layers import PAYLOAD_FILTER, Layer
from hqp_env.world.specs import check_spec_fields

__all__ = ["Payload", "PayloadSpec"]


@dataclass(frozen=True)
class PayloadSpec:
    """The carried plate.

    Attributes:
        mass: [kg], > 0. Paper's experiment: 20 kg.
        margin: added on every side of the offset points' bounding box [m], > 0 (so two
            robots still give a plate of non-zero width). *Ours*: 0.3 m.
        contact_friction: Coulomb friction coefficient against obstacles, >= 0. *Ours*: 0.5.
    """

    mass: float = 20.0
    margin: float = 0.3
    contact_friction: float = 0.5

    def __post_init__(self) -> None:
        check_spec_fields(self, zero_allowed=("contact_friction",))


class Payload:
    """The plate body and its pins, added to a space.

    Args:
        space: the pymunk space.
        robots: the robot bodies, in robot order.
        pin_points: where the plate's pin holes are [m], shape (n, 2): the robots' offset
            points, or the desired shape placed over them (then the pins pull the offset
            points onto the holes, as a real plate does, and the formation is exact).
        offset_length: l [m], the offset of p_i ahead of the robot centre.
        spec: mass, margin and friction of the plate.
        yaw: the plate's axes [rad]; the robots' mean heading by default. The plate is the
            bounding box of the pin holes along these axes, ``spec.margin`` wider on every
            side.
    """

    def __init__(
        self,
        space: pymunk.Space,
        robots: list[pymunk.Body],
        pin_points: np.ndarray,
        offset_length: float,
        spec: PayloadSpec,
        yaw: float | None = None,
    ) -> None:
        if yaw is None:
            headings = np.array([body.angle for body in robots])
            yaw = math.atan2(float(np.sum(np.sin(headings))), float(np.sum(np.cos(headings))))
        c, s = math.cos(yaw), math.sin(yaw)
        local = pin_points @ np.array([[c, -s], [s, c]])
        low = local.min(axis=0) - spec.margin
        high = local.max(axis=0) + spec.margin
        centre_local = 0.5 * (low + high)
        size = (float(high[0] - low[0]), float(high[1] - low[1]))
        self.size = np.array(size)
        """The plate's (length, width) [m] along its own axes; its centre is its pose."""
        self.size.setflags(write=False)
        self.body = pymunk.Body(spec.mass, pymunk.moment_for_box(spec.mass, size))
        self.body.position = (
            c * centre_local[0] - s * centre_local[1],
            s * centre_local[0] + c * centre_local[1],
        )
        self.body.angle = yaw
        self.shape = pymunk.Poly.create_box(self.body, size)
        self.shape.filter = PAYLOAD_FILTER
        self.shape.collision_type = Layer.PAYLOAD
        self.shape.friction = spec.contact_friction
        self.pins = [
            pymunk.PivotJoint(robot, self.body, (offset_length, 0.0), self.body.world_to_local(p))
            for robot, p in zip(robots, pin_points.tolist(), strict=True)
        ]
        space.add(self.body, self.shape, *self.pins)
