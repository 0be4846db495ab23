"""WheelDrive's compiled path equals its public-API path, bit for bit, in every body's state.

The compiled path reads and writes every body of the space in one C call each (a
``BodyBatch``); the public path runs the same law body by body through pymunk's properties
(:mod:`hqp_env.world.drive_paths`). Twin spaces, one per path, stay bit-identical, for robots
alone, with the payload pinned from the start, and with the payload mounted half-way after an
obstacle (and with it the space's static body) came in; the state readout gives the carried
plate's pose and pin forces as its properties do.
"""

import numpy as np
import pymunk
import pytest

from hqp_env.common.params import ControllerParams
from hqp_env.world import PayloadSpec, RobotSpec
from hqp_env.world.drive_paths import PHYSICS_VARIABLE, compiled_path_error
from hqp_env.world.payload import Payload
from hqp_env.world.robots import WheelDrive

NO_COMPILED_PATH = compiled_path_error()
if NO_COMPILED_PATH is not None:  # another pymunk than 7.4: its public path alone runs
    pytest.skip(f"no compiled path: {NO_COMPILED_PATH}", allow_module_level=True)

SPEC = RobotSpec()
PARAMS = ControllerParams()
SUBSTEP = 0.005  # [s]
POSES = np.array([(0.0, 0.0, 0.2), (0.3, 1.6, -0.1), (-1.2, 0.8, 0.05)])
TRACTION = (1.0, 0.7, 1.2)
WALL = [(0.9, -2.0), (1.3, -2.0), (1.3, 3.0), (0.9, 3.0)]  # [m], just ahead of robots 0, 1
PERIODS, SUBSTEPS = 15, 10


def space_with_drive(monkeypatch, physics: str) -> tuple[pymunk.Space, WheelDrive]:
    monkeypatch.setenv(PHYSICS_VARIABLE, physics)
    space = pymunk.Space(threaded=False)
    space.collision_slop = 1e-3
    drive = WheelDrive(space, POSES, SPEC, PARAMS.track_width, np.array(TRACTION), SUBSTEP)
    assert drive.physics == physics
    return space, drive


def add_wall(space: pymunk.Space) -> None:
    space.add(pymunk.Poly(space.static_body, WALL))  # the static body joins the space now


def mount(space: pymunk.Space, drive: WheelDrive) -> Payload:
    holes = [body.local_to_world((PARAMS.offset_length, 0.0)) for body in drive.bodies]
    return Payload(space, drive.bodies, np.array(holes), PARAMS.offset_length, PayloadSpec())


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
def test_the_compiled_drive_equals_the_public_one(monkeypatch, mount_at, wall_at):
    ours, drive = space_with_drive(monkeypatch, "compiled")
    theirs, reference = space_with_drive(monkeypatch, "public")
    rng = np.random.default_rng(3)
    touched = False
    plate = None
    for period in range(PERIODS):
        for space, twin in ((ours, drive), (theirs, reference)):
            if period == wall_at:
                add_wall(space)
            if period == mount_at:
                plate = mount(space, twin)
                twin.carry(plate.body, plate.pins)
        rims = rng.uniform(-0.3, 1.2, (SUBSTEPS, len(POSES), 2))  # m/s, often past traction
        drive.advance(rims, SUBSTEPS)
        reference.advance(rims, SUBSTEPS)
        assert states(ours) == states(theirs)
        state, expected = drive.state(rims[-1]), reference.state(rims[-1])
        for name in ("poses", "velocities", "lateral_slip", "wheel_slip"):
            assert getattr(state, name).tobytes() == getattr(expected, name).tobytes(), name
        if plate is None:
            assert state.carried_pose is None and state.pin_forces is None
        else:
            pose = (*plate.body.position, plate.body.angle)
            assert state.carried_pose.tolist() == list(pose)
            assert state.pin_forces.tolist() == [pin.impulse / SUBSTEP for pin in plate.pins]
            assert state.pin_forces.tobytes() == expected.pin_forces.tobytes()
        touched |= any(touching(body) for body in drive.bodies)
    assert touched
