"""WheelDrive's batched substeps and state equal its law written with pymunk's properties.

The drive reads and writes every body of the space in one C call each (a ``BodyBatch``):
a twin space runs the same law body by body through pymunk's public API, and the two stay
bit-identical, for robots alone, with the payload pinned from the start, and with the
payload mounted half-way after an obstacle (and with it the space's static body) came in;
the state readout gives the carried plate's pose and pin forces as its properties do.
"""

import math

import numpy as np
import pymunk
import pytest

from hqp_env.common.params import ControllerParams
from hqp_env.world import PayloadSpec, RobotSpec
from hqp_env.world.payload import Payload
from hqp_env.world.robots import WheelDrive

SPEC = RobotSpec()
PARAMS = ControllerParams()
SUBSTEP = 0.005  # [s]
POSES = np.array([(0.0, 0.0, 0.2), (0.3, 1.6, -0.1), (-1.2, 0.8, 0.05)])
TRACTION = (1.0, 0.7, 1.2)
WALL = [(0.9, -2.0), (1.3, -2.0), (1.3, 3.0), (0.9, 3.0)]  # [m], just ahead of robots 0, 1
PERIODS, SUBSTEPS = 15, 10


def space_with_drive() -> tuple[pymunk.Space, WheelDrive]:
    space = pymunk.Space(threaded=False)
    space.collision_slop = 1e-3
    drive = WheelDrive(space, POSES, SPEC, PARAMS.track_width, np.array(TRACTION), SUBSTEP)
    return space, drive


def add_wall(space: pymunk.Space) -> None:
    space.add(pymunk.Poly(space.static_body, WALL))  # the static body joins the space now


def mount(space: pymunk.Space, drive: WheelDrive) -> Payload:
    holes = [body.local_to_world((PARAMS.offset_length, 0.0)) for body in drive.bodies]
    return Payload(space, drive.bodies, np.array(holes), PARAMS.offset_length, PayloadSpec())


def reference_push(space: pymunk.Space, bodies: list[pymunk.Body], rims: list) -> None:
    """The slip-force law of hqp_env.world.robots through pymunk's properties."""
    k, half_track = SPEC.slip_stiffness, 0.5 * PARAMS.track_width
    controls = [joint.a for joint in space.constraints if isinstance(joint, pymunk.GrooveJoint)]
    for body, control, scale, (left, right) in zip(bodies, controls, TRACTION, rims, strict=True):
        limit = 0.5 * SPEC.traction_limit * scale
        rate = body.angular_velocity
        heading = body.angle + rate * SUBSTEP
        c, s = math.cos(heading), math.sin(heading)
        forward = body.velocity.x * c + body.velocity.y * s
        turn = rate * half_track
        force_left = min(max(k * (left - forward + turn), -limit), limit)
        force_right = min(max(k * (right - forward - turn), -limit), limit)
        body.force = ((force_left + force_right) * c, (force_left + force_right) * s)
        body.torque = (force_right - force_left) * half_track
        control.angle = heading


def reference_state(bodies: list[pymunk.Body], rims: np.ndarray) -> np.ndarray:
    """Rows (x, y, θ, ẋ, ẏ, θ̇, lateral slip, wheel slips) through pymunk's properties."""
    half_track = 0.5 * PARAMS.track_width
    rows = []
    for body, (left, right) in zip(bodies, rims.tolist(), strict=True):
        (x, y), (vx, vy), theta, rate = (
            body.position,
            body.velocity,
            body.angle,
            body.angular_velocity,
        )
        c, s = math.cos(theta), math.sin(theta)
        forward, turn = vx * c + vy * s, rate * half_track
        rows.append(
            (
                x,
                y,
                theta,
                vx,
                vy,
                rate,
                vy * c - vx * s,
                left - forward + turn,
                right - forward - turn,
            )
        )
    return np.array(rows)


def touching(body: pymunk.Body) -> bool:
    arbiters: list[pymunk.Arbiter] = []
    body.each_arbiter(arbiters.append)
    return bool(arbiters)


def states(space: pymunk.Space) -> list[tuple]:
    return [
        (
            body.angle,
            *body.position,
            *body.velocity,
            body.angular_velocity,
            *body.force,
            body.torque,
        )
        for body in [*space.bodies, space.static_body]
    ]


@pytest.mark.parametrize(
    ("mount_at", "wall_at"), [(None, 0), (0, 0), (7, 4)], ids=["alone", "mounted", "late"]
)
def test_batched_drive_equals_the_law_through_pymunks_properties(mount_at, wall_at):
    (ours, drive), (theirs, reference) = space_with_drive(), space_with_drive()
    rng = np.random.default_rng(3)
    touched = False
    plate = None
    for period in range(PERIODS):
        for space, twin in ((ours, drive), (theirs, reference)):
            if period == wall_at:
                add_wall(space)
            if period == mount_at:
                plate = mount(space, twin)
                if twin is drive:
                    drive.carry(plate.body, plate.pins)
        rims = rng.uniform(-0.3, 1.2, (SUBSTEPS, len(POSES), 2))  # m/s, often past traction
        drive.advance(rims, SUBSTEPS)
        for row in rims.tolist():
            reference_push(theirs, reference.bodies, row)
            theirs.step(SUBSTEP)
        assert states(ours) == states(theirs)
        state = drive.state(rims[-1])
        table = np.column_stack(
            (state.poses, state.velocities, state.lateral_slip, state.wheel_slip)
        )
        assert table.tobytes() == reference_state(reference.bodies, rims[-1]).tobytes()
        if plate is None:
            assert state.carried_pose is None and state.pin_forces is None
        else:
            pose = (*plate.body.position, plate.body.angle)
            assert state.carried_pose.tolist() == list(pose)
            assert state.pin_forces.tolist() == [pin.impulse / SUBSTEP for pin in plate.pins]
        touched |= any(touching(body) for body in drive.bodies)
    assert touched
