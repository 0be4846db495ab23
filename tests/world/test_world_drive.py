"""The wheel drive: the slip-force law, lateral no-slip, and the unicycle motion it gives."""

import math

import numpy as np
import pymunk
import pytest

from hqp_env.world import RobotSpec, World

SPEC = RobotSpec()
#: The drive alone: no speed limiter between the command and the wheels.
UNLIMITED = RobotSpec(max_acceleration=math.inf, max_angular_acceleration=math.inf)
RAMP_STEPS = 40  # ramp the speed over 2 s so that no wheel needs more than its traction


def ramped(speed: float, step: int) -> float:
    return speed * min(1.0, step / RAMP_STEPS)


def rotated(poses: np.ndarray, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    x, y = poses[:, 0], poses[:, 1]
    return np.column_stack((c * x - s * y, s * x + c * y, poses[:, 2] + angle))


def forward_speed(readout, robot: int = 0) -> float:
    vx, vy, _ = readout.velocities[robot]
    theta = readout.poses[robot, 2]
    return vx * math.cos(theta) + vy * math.sin(theta)


def test_lone_robot_follows_a_speed_step_with_the_linear_slip_law():
    # Below the traction limit both wheels push with k (v_cmd - v) each, so the explicit
    # substeps give v_n = v_cmd (1 - (1 - 2 k h / m)^n) after n substeps, exactly.
    world = World([(1.0, -2.0, 0.3)], robot=UNLIMITED)
    h = world.dt / world.substeps
    decay = 1.0 - 2.0 * SPEC.slip_stiffness * h / SPEC.mass
    command = 0.2  # a slip of 0.2 m/s needs 92 N per wheel, below the 135 N limit
    for period in range(1, 21):
        readout = world.step([(command, 0.0)])
        expected = command * (1.0 - decay ** (world.substeps * period))
        assert forward_speed(readout) == pytest.approx(expected, rel=1e-12)
        np.testing.assert_allclose(readout.wheel_slip, [[command - expected] * 2], atol=1e-15)
        assert abs(readout.lateral_slip[0]) < 1e-15
    # A lone robot's time constant is m / (2 k) = 0.05 s: after 1 s the speed has settled.
    assert command - forward_speed(readout) < 1e-9
    np.testing.assert_allclose(readout.wheel_speeds_achieved, [[command / 0.1651] * 2])


def test_lone_robot_turns_in_place_with_the_wheel_force_difference():
    # Turning in place, the wheels' forces are ±k (b ω_cmd - b ω) / 2, the torque k b²/2
    # (ω_cmd - ω) about the centre: the yaw rate follows the same discrete law with
    # rate k b² h / (2 I).
    world = World([(0.0, 0.0, -1.0)], robot=UNLIMITED)
    h, b = world.dt / world.substeps, world.params.track_width
    inertia = pymunk.moment_for_box(SPEC.mass, (SPEC.length, SPEC.width))
    decay = 1.0 - SPEC.slip_stiffness * b**2 * h / (2.0 * inertia)
    for period in range(1, 11):
        readout = world.step([(0.0, 0.5)])
        expected = 0.5 * (1.0 - decay ** (world.substeps * period))
        assert readout.velocities[0, 2] == pytest.approx(expected, rel=1e-12)
        np.testing.assert_allclose(readout.velocities[0, :2], 0.0, atol=1e-15)
    slip = 0.5 * b / 2 - readout.velocities[0, 2] * b / 2  # rim minus ground, right wheel
    np.testing.assert_allclose(readout.wheel_slip, [[-slip, slip]], rtol=1e-9)


def test_wheel_force_saturates_at_half_the_traction_limit_per_wheel():
    # A 0.9 m/s step asks for 414 N per wheel; each gives 135 N until the slip drops below
    # 135 / 460 = 0.293 m/s, so the speed grows by 270 N / 46 kg · h per substep up to
    # 0.607 m/s (0.103 s), then settles exponentially.
    world = World([(0.0, 0.0, 0.0)], robot=UNLIMITED)
    h = world.dt / world.substeps
    world.step([(0.9, 0.0)])
    readout = world.step([(0.9, 0.0)])
    accelerated = 2 * world.substeps * h * 270.0 / 46.0
    assert forward_speed(readout) == pytest.approx(accelerated, rel=1e-12)
    np.testing.assert_allclose(readout.wheel_slip, [[0.9 - accelerated] * 2], rtol=1e-12)
    readout = world.step([(0.9, 0.0)])
    assert 0.9 - 135.0 / 460.0 < forward_speed(readout) < 0.9


def test_single_robot_turning_follows_the_unicycle_without_slip():
    world = World([(1.0, -2.0, 0.3)])
    slips, speeds, rates, directions = [], [], [], []
    for k in range(80):
        readout = world.step([(0.5, 0.8)])
        if k >= 30:  # the first 1.5 s are the drive's response from rest
            vx, vy, rate = readout.velocities[0]
            slips.append(readout.lateral_slip[0])
            speeds.append(math.hypot(vx, vy))
            rates.append(rate)
            directions.append(math.atan2(vy, vx) - readout.poses[0, 2])
    assert np.max(np.abs(slips)) < 1e-6
    # Each substep the groove turns the velocity by ω h and drops its component across the
    # heading, a relative loss (ω h)²/2 that the wheels make up with a steady slip
    # v ω² h m / (4 k): 7e-5 of the speed here.
    np.testing.assert_allclose(speeds, 0.5, rtol=1.5e-4)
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


def test_formation_driving_straight_with_payload_has_no_lateral_slip(square_poses):
    poses = rotated(square_poses, 0.7)
    world = World(poses, payload_mounted=True, substeps=10, iterations=10)
    speeds = [ramped(0.5, k) for k in range(120)]
    readouts = [world.step(np.tile((speed, 0.0), (4, 1))) for speed in speeds]
    assert np.max(np.abs([r.lateral_slip for r in readouts])) < 1e-6
    final = world.readout
    travelled = final.poses[:, :2] - poses[:, :2]
    heading = np.array((math.cos(0.7), math.sin(0.7)))
    # The plate moves rigidly: every robot went the same way by the same distance, which
    # the drive's lag keeps below the commanded ∫ v dt.
    np.testing.assert_allclose(travelled - travelled[0], 0.0, atol=1e-9)
    np.testing.assert_allclose(travelled @ np.array((-heading[1], heading[0])), 0.0, atol=1e-9)
    ideal = world.dt * sum(speeds)
    assert ideal - 0.05 < travelled[0] @ heading < ideal
    np.testing.assert_allclose(final.poses[:, 2], 0.7, atol=1e-9)
    np.testing.assert_allclose([forward_speed(final, i) for i in range(4)], 0.5, rtol=1e-9)
    assert np.max(np.abs(final.wheel_slip)) < 1e-9


def test_robot_pushed_sideways_slides_beyond_the_traction_limit():
    # Two robots side by side, the left one turned to drive into the right one's flank: the
    # lateral constraint gives at most the traction limit, so the pushed robot slides.
    world = World([(0.0, 0.0, 0.0), (0.0, 1.2, -math.pi / 2)])
    for _ in range(60):
        readout = world.step([(0.0, 0.0), (0.6, 0.0)])
    assert readout.contacts.robot_robot == ((0, 1),)
    assert readout.poses[0, 1] < -0.05  # the robot standing still was pushed sideways
    assert abs(readout.lateral_slip[0]) > 1e-3


def test_pin_forces_zero_before_motion_and_absent_without_payload(square_poses):
    free = World(square_poses)
    assert free.step(np.zeros((4, 2))).pin_forces is None
    mounted = World(square_poses, payload_mounted=True)
    readout = mounted.step(np.zeros((4, 2)))
    assert np.max(readout.pin_forces) < 1e-9
    np.testing.assert_array_equal(readout.poses, square_poses)
    np.testing.assert_array_equal(readout.wheel_slip, np.zeros((4, 2)))


def test_too_stiff_a_drive_for_the_substep_is_refused():
    stiff = RobotSpec(slip_stiffness=3000.0)  # 2 k h / m = 0.65 at 10 substeps of 0.05 s
    World([(0.0, 0.0, 0.0)], robot=stiff)
    with pytest.raises(ValueError, match=r"slip_stiffness = 3000.0 N s/m is too stiff.*2 k h"):
        World([(0.0, 0.0, 0.0)], robot=stiff, substeps=5)
    with pytest.raises(ValueError, match="must be finite and > 0"):
        RobotSpec(slip_stiffness=0.0)
