r"""Husky-like robots as pymunk box bodies, driven by (v, ω) through pymunk's tank idiom.

Each robot body is joined to an invisible kinematic *control body* by a ``PivotJoint`` at the
robot centre (``max_bias = 0``, ``max_force`` = traction limit) and a ``GearJoint``
(``max_bias = 0``, ``max_force`` = turning-torque limit). Before every physics substep the
control body gets the velocity v h(θ̂) and the angular velocity ω, where h(θ) = (cos θ, sin θ)
is the heading and θ̂ = θ + θ̇ h_sub the heading at which pymunk solves the velocities (pymunk
moves the bodies first, then solves). The joints then pull the robot centre's velocity
towards v along the heading and its yaw rate towards ω with at most the traction force and
torque: the robot follows the unicycle model with no lateral slip while the limits hold, and
slips when something (an obstacle, the payload, another robot) pushes harder. With
``max_bias = 0`` the joints correct velocities only, so the control body's position does not
matter.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pymunk

from hqp_env.world.layers import ROBOT_FILTER, Layer
from hqp_env.world.specs import check_spec_fields

__all__ = ["RobotSpec", "TankDrive"]

# The properties' own setters: a plain ``body.velocity = ...`` also runs pymunk's per-instance
# ``__setattr__`` hook, which doubles the cost of the writes made before every substep.
_set_velocity = pymunk.Body.velocity.fset
_set_angular_velocity = pymunk.Body.angular_velocity.fset


@dataclass(frozen=True)
class RobotSpec:
    """Body and drive of one robot (Husky defaults, Clearpath's description package).

    Attributes:
        length: body extent along the heading [m]. Husky: 0.99 m.
        width: body extent across the heading [m]. Husky: 0.57 m.
        mass: [kg]. Husky: 46 kg.
        traction_limit: largest force [N] the wheels can put on the ground, the drive pivot's
            ``max_force``. *Ours*: 270 N ≈ μ m g with μ = 0.6.
        torque_limit: largest yaw torque [N m] the wheels can put on the ground, the drive
            gear's ``max_force``. *Ours*: 77 N m ≈ traction_limit · b / 2.
        contact_friction: Coulomb friction coefficient of the body's sides against obstacles
            and other robots (pymunk multiplies the two shapes' coefficients). *Ours*: 0.5.
    """

    length: float = 0.99
    width: float = 0.57
    mass: float = 46.0
    traction_limit: float = 270.0
    torque_limit: float = 77.0
    contact_friction: float = 0.5

    def __post_init__(self) -> None:
        check_spec_fields(self, zero_allowed=("contact_friction",))


class TankDrive:
    """The robots' bodies in a space, and their drives.

    Args:
        space: the pymunk space to add the bodies, shapes and joints to.
        poses: initial poses (x, y, θ) of the robot centres [m, m, rad], shape (n, 3).
        spec: body and drive of every robot.
        traction_scale: per-robot factor on the traction and torque limits, shape (n,).
    """

    def __init__(
        self,
        space: pymunk.Space,
        poses: np.ndarray,
        spec: RobotSpec,
        traction_scale: np.ndarray,
    ) -> None:
        size = (spec.length, spec.width)
        moment = pymunk.moment_for_box(spec.mass, size)
        self.bodies: list[pymunk.Body] = []
        self.shapes: list[pymunk.Shape] = []
        self._controls: list[pymunk.Body] = []
        for (x, y, theta), scale in zip(poses.tolist(), traction_scale.tolist(), strict=True):
            body = pymunk.Body(spec.mass, moment)
            body.position = (x, y)
            body.angle = theta
            shape = pymunk.Poly.create_box(body, size)
            shape.filter = ROBOT_FILTER
            shape.collision_type = Layer.ROBOT
            shape.friction = spec.contact_friction
            control = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
            control.position = (x, y)
            control.angle = theta
            traction = pymunk.PivotJoint(control, body, (0.0, 0.0), (0.0, 0.0))
            traction.max_bias = 0.0
            traction.max_force = spec.traction_limit * scale
            steering = pymunk.GearJoint(control, body, 0.0, 1.0)
            steering.max_bias = 0.0
            steering.max_force = spec.torque_limit * scale
            space.add(body, shape, control, traction, steering)
            self.bodies.append(body)
            self.shapes.append(shape)
            self._controls.append(control)

    def set_turn_rates(self, twists: list[list[float]]) -> None:
        """Give every control body its yaw rate ω [rad/s], from rows (v, ω)."""
        for control, (_, turn) in zip(self._controls, twists, strict=True):
            _set_angular_velocity(control, turn)

    def set_forward_speeds(self, twists: list[list[float]], substep: float) -> None:
        """Give every control body the velocity v h(θ + θ̇ h_sub) [m/s], from rows (v, ω).

        Call it right before each ``space.step(substep)``.
        """
        for body, control, (forward, _) in zip(self.bodies, self._controls, twists, strict=True):
            heading = body.angle + body.angular_velocity * substep
            _set_velocity(control, (forward * math.cos(heading), forward * math.sin(heading)))

    def state(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Poses, velocities and lateral slips of the robot centres.

        Returns:
            Poses (x, y, θ) [m, m, rad] and velocities (ẋ, ẏ, θ̇) [m/s, m/s, rad/s], each
            (n, 3), and the lateral slip -ẋ sin θ + ẏ cos θ [m/s], (n,). θ is pymunk's
            continuous body angle: it is not wrapped, so it has no jumps.
        """
        poses, velocities, slips = [], [], []
        for body in self.bodies:
            x, y = body.position
            vx, vy = body.velocity
            theta = body.angle
            poses.append((x, y, theta))
            velocities.append((vx, vy, body.angular_velocity))
            slips.append(vy * math.cos(theta) - vx * math.sin(theta))
        return np.array(poses), np.array(velocities), np.array(slips)
