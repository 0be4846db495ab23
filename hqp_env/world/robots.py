r"""Husky-like robots as pymunk box bodies, driven by two wheels with a linear slip-force law.

**Longitudinal: wheel forces.** Each robot has a left and a right wheel at (0, ±b/2) in its
frame (b the full track, :class:`~hqp_env.common.params.ControllerParams`). Before every physics
substep, with h(θ) = (cos θ, sin θ) the heading, v_f = (ẋ, ẏ)·h the robot centre's forward
speed and θ̇ its yaw rate, the ground speeds of the wheels' contact points along the heading
are v_l = v_f - θ̇ b / 2 and v_r = v_f + θ̇ b / 2, and each wheel pushes along the heading with

.. math:: F_w = \operatorname{clamp}\big(k\,(s_w - v_w),\; -F_{\max}/2,\; F_{\max}/2\big),
          \qquad w \in \{l, r\},

where s_w = ρ r ω_w is the rim speed the wheel model gives (:mod:`hqp_env.world.wheels`:
speed limiter, saturation, lag, actual radius ρ r), s_w - v_w the longitudinal slip speed, k
:attr:`RobotSpec.slip_stiffness` and F_max the traction limit (times the robot's
``traction_scale``). The body gets the force (F_l + F_r) h at its centre and the yaw torque
(F_r - F_l) b / 2: the same as the two forces at the contact points, so the largest yaw
torque is F_max b / 2. This is a tyre at low slip, or a motor's velocity loop, whose force
grows with the velocity error and saturates: a robot alone follows a wheel-speed step with
time constant m / (2k) (0.05 s by default) and yaw time constant 2 I / (k b²) (0.07 s)
while the force stays below the limit. With the payload pinned, commands whose motion the
pins allow cost the pins about k times their (small) mismatch, plus the part of the
robots' own inertia that the lagging drive leaves to them when the formation accelerates
or the robots swing round; inconsistent commands drive the pins to F_max. pymunk clears
forces after each step, so they are set before every substep, from the velocities at its
start (explicit: :func:`check_stiffness` keeps that stable).

**Lateral: no slip, a constraint.** Each robot body is joined to an invisible kinematic
*control body* by a ``GrooveJoint``: a groove on the control body along its local x-axis,
± :data:`GROOVE_HALF_LENGTH` long, and the pivot at the robot centre. Inside the groove,
chipmunk's groove joint solves the 2-D point constraint of a pivot but keeps only the
impulse along the groove's normal (cpGrooveJoint.c, ``grooveConstrain``), so it removes
only the velocity of the robot centre across the groove. The control body never moves
(zero velocity, infinite mass: its position and the groove's offset do not matter) and
before every substep its angle is set to θ̂ = θ + θ̇ h_sub, the heading at which pymunk
solves the velocities (it moves the bodies first, then solves). With ``max_bias = 0`` the
joint corrects velocities only, never positions, and with ``max_force`` = the traction
limit the robot slides sideways when pushed harder than that (an obstacle, another robot).
The wheel forces use the same θ̂. The longitudinal and lateral limits are independent (no
friction circle).

Turning, the groove turns the velocity by θ̇ h_sub each substep by dropping its component
across the new heading, a relative loss (θ̇ h_sub)² / 2 that the wheels make up with a
steady slip v θ̇² h_sub m / (4 k): 7e-5 of the speed at 0.8 rad/s with the defaults.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import pymunk

from hqp_env.world.drive_layout import ROW
from hqp_env.world.drive_paths import CompiledPath, DrivePath, PublicPath, physics_path
from hqp_env.world.layers import ROBOT_FILTER, Layer
from hqp_env.world.specs import check_spec_fields

__all__ = ["GROOVE_HALF_LENGTH", "DriveState", "RobotSpec", "WheelDrive", "check_stiffness"]

GROOVE_HALF_LENGTH = 1.0e6
"""Half length [m] of the lateral constraint's groove: far longer than any run travels."""


@dataclass(frozen=True)
class RobotSpec:
    """Body and drive of one robot (Husky defaults, Clearpath's description package).

    Attributes:
        length: body extent along the heading [m]. Husky: 0.99 m.
        width: body extent across the heading [m]. Husky: 0.57 m.
        mass: [kg]. Husky: 46 kg.
        traction_limit: largest force [N] the wheels can put on the ground: each wheel's
            longitudinal force is clamped to ± half of it, and it is the lateral no-slip
            constraint's ``max_force``. The largest yaw torque is then traction_limit · b / 2
            (77 N m for the Husky track). *Ours*: 270 N ≈ μ m g with μ = 0.6.
        slip_stiffness: k [N s/m], longitudinal force of one wheel per m/s of slip speed
            (rim speed minus contact-point ground speed) below the traction limit. *Ours*:
            460 N s/m = m / (2 τ) with τ = 0.05 s, the time constant of a lone robot
            following a wheel-speed step; a slip of (traction_limit / 2) / k ≈ 0.29 m/s
            saturates a wheel.
        contact_friction: Coulomb friction coefficient of the body's sides against obstacles
            and other robots (pymunk multiplies the two shapes' coefficients). *Ours*: 0.5.
        max_acceleration: largest rate [m/s²] at which the robot's own velocity controller
            lets its forward speed setpoint v change (:mod:`hqp_env.world.wheels`, step 1);
            ``math.inf`` for none. Husky: 3.0 m/s² (Clearpath's ``husky_control``
            configuration, ``linear.x.max_acceleration``).
        max_angular_acceleration: the same for the yaw-rate setpoint ω [rad/s²]. Husky:
            6.0 rad/s² (``angular.z.max_acceleration``).
    """

    length: float = 0.99
    width: float = 0.57
    mass: float = 46.0
    traction_limit: float = 270.0
    slip_stiffness: float = 460.0
    contact_friction: float = 0.5
    max_acceleration: float = 3.0
    max_angular_acceleration: float = 6.0

    def __post_init__(self) -> None:
        check_spec_fields(
            self,
            zero_allowed=("contact_friction",),
            infinite_allowed=("max_acceleration", "max_angular_acceleration"),
        )


def check_stiffness(spec: RobotSpec, moment: float, track_width: float, substep: float) -> None:
    r"""Raise ValueError unless the explicit slip-force law is stable and does not overshoot.

    The force is held over a substep h, so a lone robot's slip speed shrinks by the factor
    1 - 2 k h / m per substep and its yaw-rate error by 1 - k b² h / (2 I): both steps must
    be at most 1.

    Args:
        spec: the robot, with its mass m and slip stiffness k.
        moment: I [kg m²], the body's moment of inertia about its centre.
        track_width: b [m].
        substep: h [s].
    """
    k = spec.slip_stiffness
    forward = 2.0 * k * substep / spec.mass
    turning = k * track_width**2 * substep / (2.0 * moment)
    if max(forward, turning) > 1.0:
        raise ValueError(
            f"RobotSpec.slip_stiffness = {k} N s/m is too stiff for the physics substep "
            f"h = {substep} s: 2 k h / m = {forward:.3g} and k b² h / (2 I) = {turning:.3g} "
            "must be <= 1, or a wheel's force overshoots the slip it corrects; use more "
            "substeps or a smaller slip_stiffness"
        )


class DriveState(NamedTuple):
    """The robot centres' motion and the wheels' slips, arrays of n rows (read-only).

    Attributes:
        poses: (x, y, θ) [m, m, rad], (n, 3); θ is pymunk's continuous body angle (not
            wrapped).
        velocities: (ẋ, ẏ, θ̇) [m/s, m/s, rad/s], (n, 3).
        lateral_slip: -ẋ sin θ + ẏ cos θ [m/s], (n,).
        wheel_slip: rim speed minus contact-point ground speed along the heading, (left,
            right) [m/s], (n, 2).
        carried_pose: the carried body's (x, y, ψ) [m, m, rad], (3,) (see
            :meth:`WheelDrive.carry`); ``None`` without one.
        pin_forces: its pins' forces |impulse| / h [N] over the last substep h, (m,);
            ``None`` without a carried body.
    """

    poses: np.ndarray
    velocities: np.ndarray
    lateral_slip: np.ndarray
    wheel_slip: np.ndarray
    carried_pose: np.ndarray | None = None
    pin_forces: np.ndarray | None = None


class WheelDrive:
    """The robots' bodies in a space, their wheel forces and lateral no-slip constraints.

    Args:
        space: the pymunk space to add the bodies, shapes and joints to.
        poses: initial poses (x, y, θ) of the robot centres [m, m, rad], shape (n, 3).
        spec: body and drive of every robot.
        track_width: b [m], the full distance between the wheels' contact points.
        traction_scale: per-robot factor on the traction limit, shape (n,).
        substep: the physics substep h [s] the forces are held over.

    Bodies may be added to the space later (the payload, at mounting), never removed: the
    drive finds its bodies' records again when their number changes, and a removal followed
    by an addition keeps the number but moves a body (Chipmunk fills the gap with the last).

    Raises:
        ValueError: if the slip stiffness is so high that a wheel's force would overshoot,
            within one substep, the slip it corrects (see :func:`check_stiffness`).
    """

    def __init__(
        self,
        space: pymunk.Space,
        poses: np.ndarray,
        spec: RobotSpec,
        track_width: float,
        traction_scale: np.ndarray,
        substep: float,
    ) -> None:
        size = (spec.length, spec.width)
        moment = pymunk.moment_for_box(spec.mass, size)
        check_stiffness(spec, moment, track_width, substep)
        self._half_track = 0.5 * track_width
        self.bodies: list[pymunk.Body] = []
        self.shapes: list[pymunk.Shape] = []
        controls: list[pymunk.Body] = []
        wheel_limits: list[float] = []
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
            groove = pymunk.GrooveJoint(
                control, body, (-GROOVE_HALF_LENGTH, 0.0), (GROOVE_HALF_LENGTH, 0.0), (0.0, 0.0)
            )
            groove.max_bias = 0.0
            groove.max_force = spec.traction_limit * scale
            space.add(body, shape, control, groove)
            self.bodies.append(body)
            self.shapes.append(shape)
            controls.append(control)
            wheel_limits.append(0.5 * spec.traction_limit * scale)
        # Per robot its ± wheel force limit F_max / 2, and the law's (k, b / 2, h).
        limits = np.array(wheel_limits)
        constants = np.array([spec.slip_stiffness, self._half_track, substep])
        self.physics = physics_path()
        """How the substeps run: ``"compiled"`` or ``"public"``
        (:func:`~hqp_env.world.drive_paths.physics_path`)."""
        path = CompiledPath if self.physics == "compiled" else PublicPath
        self._path: DrivePath = path(space, self.bodies, controls, limits, constants)
        self._carried = False

    def carry(self, body: pymunk.Body, pins: list[pymunk.Constraint]) -> None:
        """Read the pose of ``body`` and the forces of ``pins`` with every :meth:`state`.

        Args:
            body: a body of the space (the payload).
            pins: constraints of the space (the payload's pins).
        """
        self._path.carry(body, pins)
        self._carried = True

    def advance(self, rim_speeds: np.ndarray, substeps: int) -> None:
        """Run physics substeps with the wheels' rim speeds.

        Before each substep every robot gets its wheel force and torque and its groove is
        aligned, then the space steps by the substep h (:mod:`hqp_env.world.drive_paths`:
        one compiled call for the period, or pymunk's properties).

        Args:
            rim_speeds: the wheels' rim speeds ρ r ω (s_l, s_r) [m/s] per substep and robot,
                C-contiguous float64, shape (substeps, n, 2), or (1, n, 2) for the same
                speeds in every substep.
            substeps: how many substeps to run.

        Bodies may be added to the space between periods only (see :mod:`hqp_env.world.world`).

        Raises:
            RuntimeError: if the space's bodies changed during the substeps (an internal
                error).
        """
        self._path.advance(rim_speeds, substeps)

    def state(self, rim_speeds: np.ndarray) -> DriveState:
        """The robot centres' poses, velocities and lateral slips, and the wheel slips.

        With a carried body (:meth:`carry`), also its pose and its pins' forces.

        Args:
            rim_speeds: the wheels' rim speeds (s_l, s_r) [m/s] now, C-contiguous float64,
                (n, 2).
        """
        # numba's array does not own its memory, so numpy would let a view of it be made
        # writable again; a copy that owns its memory, read-only, makes every view read-only.
        table = self._path.state_table(rim_speeds).copy()
        table.setflags(write=False)
        rows = len(self.bodies) * ROW
        robots = table[:rows].reshape(-1, ROW)
        carried = self._carried
        return DriveState(
            poses=robots[:, 0:3],
            velocities=robots[:, 3:6],
            lateral_slip=robots[:, 6],
            wheel_slip=robots[:, 7:9],
            carried_pose=table[rows : rows + 3] if carried else None,
            pin_forces=table[rows + 3 :] if carried else None,
        )
