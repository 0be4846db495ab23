"""The tank-idiom drive: unicycle motion without lateral slip, and the payload pin forces."""

import math

import numpy as np

from hqp_env.world import World

RAMP_STEPS = 40  # ramp the speed over 2 s so that no robot needs more than its traction


def ramped(speed: float, step: int) -> float:
    return speed * min(1.0, step / RAMP_STEPS)


def rotated(poses: np.ndarray, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    x, y = poses[:, 0], poses[:, 1]
    return np.column_stack((c * x - s * y, s * x + c * y, poses[:, 2] + angle))


def test_formation_driving_straight_with_payload_has_no_lateral_slip(square_poses):
    poses = rotated(square_poses, 0.7)
    world = World(poses, payload_mounted=True)
    speeds = [ramped(0.5, k) for k in range(120)]
    slips = [world.step(np.tile((speed, 0.0), (4, 1))).lateral_slip for speed in speeds]
    assert np.max(np.abs(slips)) < 1e-6
    # Every period moves the robots by v dt along the heading; pymunk moves a body with the
    # velocity solved in the previous substep, so the last substep's motion is still pending.
    expected = world.dt * sum(speeds) - world.dt / world.substeps * speeds[-1]
    travelled = world.readout.poses[:, :2] - poses[:, :2]
    heading = np.array((math.cos(0.7), math.sin(0.7)))
    np.testing.assert_allclose(travelled @ heading, expected, atol=1e-9)
    np.testing.assert_allclose(world.readout.poses[:, 2], 0.7, atol=1e-9)


def test_single_robot_turning_follows_the_unicycle_without_slip():
    world = World([(1.0, -2.0, 0.3)])
    slips, speeds, rates, directions = [], [], [], []
    for k in range(80):
        readout = world.step([(0.5, 0.8)])
        if k >= 10:  # the first ~0.4 s are traction- and torque-limited acceleration
            vx, vy, rate = readout.velocities[0]
            slips.append(readout.lateral_slip[0])
            speeds.append(math.hypot(vx, vy))
            rates.append(rate)
            directions.append(math.atan2(vy, vx) - readout.poses[0, 2])
    assert np.max(np.abs(slips)) < 1e-6
    np.testing.assert_allclose(speeds, 0.5, rtol=1e-9)
    np.testing.assert_allclose(rates, 0.8, rtol=1e-9)
    np.testing.assert_allclose(np.cos(directions), 1.0, atol=1e-12)


def test_turning_robot_stays_on_its_circle():
    v, omega = 0.4, 0.5
    world = World([(0.0, 0.0, 0.0)])
    centres = []
    for k in range(100):
        x, y, theta = world.step([(v, omega)]).poses[0]
        if k >= 10:
            centres.append((x - v / omega * math.sin(theta), y + v / omega * math.cos(theta)))
    spread = np.ptp(np.array(centres), axis=0)
    assert np.all(spread < 2e-3)  # explicit integration drifts by ~(ω h)² per substep


def test_pin_forces_small_for_rigid_translation_large_when_pulling_apart(square_poses):
    poses = rotated(square_poses, -0.4)
    consistent = World(poses, payload_mounted=True)
    for k in range(80):
        calm = consistent.step(np.tile((ramped(0.4, k), 0.0), (4, 1)))
    front = square_poses[:, 0] > 0
    apart = World(poses, payload_mounted=True)
    for k in range(80):
        speeds = np.where(front, ramped(0.4, k), -ramped(0.4, k))
        torn = apart.step(np.column_stack((speeds, np.zeros(4))))
    assert np.max(calm.pin_forces) < 1e-3
    assert np.min(torn.pin_forces) > 100.0  # the traction limit, 270 N, resists the pull
    assert np.min(torn.pin_forces) > 1e5 * np.max(calm.pin_forces)
    # The pins hold: the robots cannot separate, they slip instead.
    assert np.max(np.abs(torn.poses[:, :2] - poses[:, :2])) < 0.05


def test_pin_forces_zero_before_motion_and_absent_without_payload(square_poses):
    free = World(square_poses)
    assert free.step(np.zeros((4, 2))).pin_forces is None
    mounted = World(square_poses, payload_mounted=True)
    readout = mounted.step(np.zeros((4, 2)))
    assert np.max(readout.pin_forces) < 1e-9
    np.testing.assert_array_equal(readout.poses, square_poses)
