"""Mounting the payload: plate geometry, pins at the offset points, no robot-payload collisions."""

import math

import numpy as np
import pytest

from hqp_env.kinematics import offset_points
from hqp_env.world import PayloadSpec, World


def test_readout_has_no_payload_before_mounting(square_poses):
    world = World(square_poses)
    assert not world.payload_mounted
    assert world.readout.payload_pose is None
    assert world.readout.pin_forces is None


def test_plate_covers_the_offset_points_with_the_margin(square_poses):
    world = World(square_poses, payload=PayloadSpec(mass=20.0, margin=0.25))
    world.mount_payload()
    assert world.payload_mounted
    np.testing.assert_allclose(world.readout.payload_pose, (0.0, 0.0, 0.0), atol=1e-12)
    plate = next(shape for shape in world.space.shapes if shape.body.mass == 20.0)
    corners = np.array([plate.body.local_to_world(v) for v in plate.get_vertices()])
    np.testing.assert_allclose(corners.min(axis=0), (-1.25, -1.25), atol=1e-12)
    np.testing.assert_allclose(corners.max(axis=0), (1.25, 1.25), atol=1e-12)
    np.testing.assert_array_equal(world.readout.pin_forces, np.zeros(4))


def test_plate_is_aligned_with_the_mean_heading(square_poses):
    angle = 0.5
    c, s = math.cos(angle), math.sin(angle)
    poses = square_poses.copy()
    poses[:, :2] = square_poses[:, :2] @ np.array([[c, s], [-s, c]])
    poses[:, 2] = angle + np.array([0.1, -0.1, 0.05, -0.05])
    world = World(poses, payload_mounted=True)
    assert world.readout.payload_pose[2] == pytest.approx(angle, abs=1e-12)


def test_pins_join_each_robot_at_its_offset_point(square_poses, params):
    world = World(square_poses, payload_mounted=True)
    points = offset_points(square_poses, params.offset_length)
    pins = [c for c in world.space.constraints if c.b.mass == 20.0]
    assert len(pins) == 4
    for pin, point in zip(pins, points, strict=True):
        np.testing.assert_allclose(pin.a.local_to_world(pin.anchor_a), point, atol=1e-12)
        np.testing.assert_allclose(pin.b.local_to_world(pin.anchor_b), point, atol=1e-12)


def test_robots_under_the_plate_do_not_collide_with_it(square_poses):
    world = World(square_poses, payload_mounted=True)
    for _ in range(20):
        readout = world.step(np.zeros((4, 2)))
    assert readout.contacts.count == 0
    np.testing.assert_array_equal(readout.poses, square_poses)
    assert np.max(readout.pin_forces) < 1e-9


def test_mounting_at_construction_equals_mounting_later(square_poses):
    early = World(square_poses, payload_mounted=True)
    late = World(square_poses)
    late.mount_payload()
    commands = np.tile((0.3, 0.1), (4, 1))
    for _ in range(20):
        a, b = early.step(commands), late.step(commands)
    np.testing.assert_array_equal(a.poses, b.poses)
    np.testing.assert_array_equal(a.payload_pose, b.payload_pose)
    np.testing.assert_array_equal(a.pin_forces, b.pin_forces)


def test_mounting_twice_is_refused(square_poses):
    world = World(square_poses, payload_mounted=True)
    with pytest.raises(RuntimeError, match="already mounted"):
        world.mount_payload()
