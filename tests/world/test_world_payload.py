"""The payload: plate geometry, pins at the offset points, and the forces the pins carry."""

import math

import numpy as np
import pytest

from hqp_env import Stage, TransportController
from hqp_env.common.unicycle import offset_points
from hqp_env.control.kinematics import offset_jacobian_blocks
from hqp_env.control.tasks import FormationTask
from hqp_env.world import Disturbances, PayloadSpec, RobotSpec, World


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


# --- Pin forces: consistent commands load the pins little, inconsistent ones to the limit ---

SUBSTEPS, ITERATIONS = 10, 10  # pin forces depend on them in the over-constrained chain
RAMP_STEPS = 40  # start every run with a 2 s speed ramp, as a careful operator would
SHAPE = np.array([[1.0, 1.0], [1.0, -1.0], [-1.0, -1.0], [-1.0, 1.0]])  # 2 m square


def carried(poses: np.ndarray, traction_scale: float = 1.0) -> World:
    return World(
        poses,
        payload_mounted=True,
        substeps=SUBSTEPS,
        iterations=ITERATIONS,
        disturbances=Disturbances(traction_scale=traction_scale),
    )


def ramp(step: int) -> float:
    return min(1.0, step / RAMP_STEPS)


def rigid_commands(poses: np.ndarray, velocity, omega: float, l: float) -> np.ndarray:
    """u_i = B(θ_i)^{-1} ṗ_i with ṗ_i = velocity + ω × (p_i - centroid): a rigid motion."""
    points = offset_points(poses, l)
    arm = points - points.mean(axis=0)
    rates = np.asarray(velocity) + omega * np.column_stack((-arm[:, 1], arm[:, 0]))
    blocks = offset_jacobian_blocks(poses[:, 2], l)
    return np.linalg.solve(blocks, rates[:, :, np.newaxis])[:, :, 0]


def pulled_apart(poses: np.ndarray, traction_scale: float = 1.0) -> tuple[np.ndarray, World]:
    """Front robots forward, rear robots backward at 0.3 m/s for 4 s: pin forces per step."""
    world = carried(poses, traction_scale)
    front = poses[:, 0] > poses[:, 0].mean()
    forces = []
    for k in range(80):
        speeds = np.where(front, 0.3, -0.3) * ramp(k)
        forces.append(world.step(np.column_stack((speeds, np.zeros(4)))).pin_forces)
    return np.array(forces), world


def test_pin_forces_small_for_rigid_translation_large_when_pulling_apart(square_poses):
    poses = square_poses.copy()
    poses[:, 2] = -0.4
    world = carried(poses)
    calm = []
    for k in range(80):
        readout = world.step(np.tile((0.4 * ramp(k), 0.0), (4, 1)))
        calm.append(readout.pin_forces)
    calm = np.array(calm)
    torn, apart = pulled_apart(square_poses)
    print(f"translation: max pin force {calm.max():.3g} N, final {calm[-1].max():.3g} N")
    print(f"pulling apart: pin forces over the last second {torn[-20:].min():.4g} N")
    assert calm.max() < 2.0
    assert calm[-1].max() < 1e-3
    # The traction limit (270 N, half per wheel) resists the pull; the pins hold, the
    # wheels slip at the commanded speed instead.
    np.testing.assert_allclose(torn[-20:], 270.0, rtol=1e-3)
    assert torn[-20:].min() > 100 * calm.max()
    np.testing.assert_allclose(np.abs(apart.readout.wheel_slip), 0.3, atol=1e-4)
    assert np.max(np.abs(apart.readout.poses[:, :2] - square_poses[:, :2])) < 0.01
    assert np.max(np.abs(readout.wheel_slip)) < 1e-6


def test_reduced_traction_lowers_the_pull_on_the_pins(square_poses):
    torn, _ = pulled_apart(square_poses, traction_scale=0.5)
    np.testing.assert_allclose(torn[-20:], 135.0, rtol=1e-3)


def equilibrium_headings(l: float) -> np.ndarray:
    """Robot poses at the square's corners, headed as in a steady counter-clockwise turn.

    In a steady rotation about the centroid c each robot centre moves on a circle, so its
    heading h_i is perpendicular to its centre's arm: (p_i - c) · h_i = l, with the centre
    l behind p_i and the robot driving forwards.
    """
    angles = np.arctan2(SHAPE[:, 1], SHAPE[:, 0]) + np.arccos(l / math.sqrt(2.0))
    return np.column_stack(
        (SHAPE[:, 0] - l * np.cos(angles), SHAPE[:, 1] - l * np.sin(angles), angles)
    )


def rotate(world: World, omega: float, steps: int) -> tuple[np.ndarray, np.ndarray]:
    """Turn the formation about its centroid: pin forces and lateral slips per step."""
    forces, slips = [], []
    for k in range(steps):
        commands = rigid_commands(
            world.readout.poses, (0.0, 0.0), omega * ramp(k), world.params.offset_length
        )
        readout = world.step(commands)
        forces.append(readout.pin_forces)
        slips.append(readout.lateral_slip)
    return np.array(forces), np.array(slips)


def test_pin_forces_small_for_a_rigid_rotation(params, square_poses):
    # The square turns about its centroid at 0.3 rad/s for 10 s, the commands being
    # recomputed every period from the rigid velocity field at the current poses. They are
    # held over the period while the headings turn: consistent to first order only.
    world = carried(equilibrium_headings(params.offset_length))
    start = world.readout.payload_pose
    turning, slips = rotate(world, 0.3, 200)
    torn, _ = pulled_apart(square_poses)
    print(f"rotation: max pin force {turning.max():.3g} N, lateral slip {np.abs(slips).max():.2g}")
    turned = world.readout.payload_pose - start
    commanded = 0.3 * world.dt * sum(ramp(k) for k in range(200))  # 2.69 rad
    assert turned[2] == pytest.approx(commanded, abs=0.02)
    assert np.hypot(*turned[:2]) < 0.01
    assert turning.max() < 2.0
    assert torn[-20:].min() > 100 * turning.max()
    assert np.abs(slips).max() < 1e-6


def test_rotation_from_misaligned_headings_loads_the_pins_until_the_robots_align(square_poses):
    # All robots start headed +x; to follow the turning square some must first swing round
    # at up to ~1.7 rad/s. Their own inertia during that swing, which the velocity-error
    # force law follows only with a lag, then passes through the pins; once they are
    # aligned the load drops to that of the aligned start.
    world = carried(square_poses)
    turning, _ = rotate(world, 0.3, 200)
    settled = turning[120:].max()
    print(f"rotation from +x: max pin force {turning.max():.3g} N, after 6 s {settled:.3g} N")
    assert turning.max() < 0.5 * 270.0
    assert settled < 1.0


def naive_commands(poses: np.ndarray, targets: np.ndarray, l: float) -> np.ndarray:
    """Each robot on its own: ṗ_i = 0.5 (g_i - p_i), at most 0.5 m/s, u_i = B(θ_i)^{-1} ṗ_i."""
    rates = 0.5 * (targets - offset_points(poses, l))
    norms = np.linalg.norm(rates, axis=1, keepdims=True)
    rates *= np.minimum(1.0, 0.5 / np.maximum(norms, 1e-12))
    blocks = offset_jacobian_blocks(poses[:, 2], l)
    return np.linalg.solve(blocks, rates[:, :, np.newaxis])[:, :, 0]


def test_hqp_controller_keeps_pin_forces_small_unlike_independent_robots(params):
    # The S2 stack in the loop carries the square to (4 m, 2 m, 90°) in 20 s; a naive
    # controller sends every robot straight to its own place in the goal formation.
    goal = np.array((4.0, 2.0, math.pi / 2))
    start = np.column_stack((SHAPE[:, 0] - params.offset_length, SHAPE[:, 1], np.zeros(4)))
    c, s = math.cos(goal[2]), math.sin(goal[2])
    targets = SHAPE @ np.array([[c, s], [-s, c]]) + goal[:2]
    controller = TransportController(SHAPE, [0.5, 0.5, 0.0, 0.0], stage=Stage.CARRYING)
    hqp, naive = carried(start), carried(start)
    hqp_forces, naive_forces = [], []
    for _ in range(400):
        commands = controller.step(hqp.readout.poses, goal).commands
        hqp_forces.append(hqp.step(commands).pin_forces)
        commands = naive_commands(naive.readout.poses, targets, params.offset_length)
        naive_forces.append(naive.step(commands).pin_forces)
    hqp_forces, naive_forces = np.array(hqp_forces), np.array(naive_forces)
    after_start = hqp_forces[10:]
    print(
        f"HQP: max pin force {hqp_forces.max():.3g} N (after 0.5 s {after_start.max():.3g} N), "
        f"mean {hqp_forces.mean():.3g} N; naive: max {naive_forces.max():.3g} N, "
        f"mean {naive_forces.mean():.3g} N"
    )
    assert controller.stage is Stage.CARRYING
    points = offset_points(hqp.readout.poses, params.offset_length)
    np.testing.assert_allclose(points.mean(axis=0), goal[:2], atol=2e-3)
    # The first command is a speed step from rest. The robots' speed limiters ramp the
    # setpoints at 3 m/s², which the team follows with its drive's lag: each pin carries a
    # quarter of the plate's inertia, at most 20 kg · 3 m/s² / 4 = 15 N, whatever the
    # controller.
    print(f"HQP: pin forces over the first 0.5 s {hqp_forces[:10].max(axis=1).round(2)} N")
    start_up = 20.0 * RobotSpec().max_acceleration / 4
    assert 0.5 * start_up < hqp_forces[:10].max() <= start_up * 1.05
    assert hqp_forces.max() < 30.0
    assert after_start.max() < 25.0
    assert naive_forces.max() > 250.0
    assert naive_forces[10:].max() > 10 * after_start.max()
    assert naive_forces.mean() > 20 * hqp_forces.mean()


def test_pin_holes_in_the_desired_shape_pull_the_robots_into_it(square_poses, params):
    l = params.offset_length
    corners = offset_points(square_poses, l)
    nudged = square_poses.copy()
    nudged[0, :2] += (0.03, -0.02)  # 3.6 cm off its corner
    world = World(nudged, params=params)
    world.mount_payload(corners)
    for _ in range(40):  # 2 s at rest
        readout = world.step(np.zeros((4, 2)))
    square = FormationTask(corners)
    assert np.abs(square.evaluate(offset_points(nudged, l))[1]).max() > 0.02
    shape_error = square.evaluate(offset_points(readout.poses, l))[1]
    assert np.abs(shape_error).max() < 2e-3, "the robots were pulled into the plate's shape"
    holes_at_offsets = World(nudged, params=params)
    holes_at_offsets.mount_payload()
    for _ in range(40):
        kept = holes_at_offsets.step(np.zeros((4, 2)))
    drift = np.linalg.norm(offset_points(kept.poses, l)[0] - offset_points(nudged, l)[0])
    assert drift < 1e-6, "by default the plate keeps the offsets as they are"


@pytest.mark.parametrize(
    ("holes", "match"),
    [
        (np.zeros((3, 2)), r"one \(x, y\) per robot, shape \(4, 2\)"),
        (np.full((4, 2), np.nan), "must be finite"),
        (None, r"pin hole 0 is 0.2 m from robot 0's offset point \(at most 0.1 m\)"),
    ],
)
def test_bad_pin_holes_are_refused(square_poses, params, holes, match):
    corners = offset_points(square_poses, params.offset_length)
    if holes is None:
        holes = corners.copy()
        holes[0, 0] += 0.2
    world = World(square_poses, params=params)
    with pytest.raises(ValueError, match=match):
        world.mount_payload(holes)
    assert not world.payload_mounted


def test_a_given_yaw_sets_the_plate_axes(square_poses):
    # Robots heading 10 degrees off the square's axes: by default the plate follows their mean
    # heading (a larger box round the square), with yaw = 0 it is the square's own plate.
    turned = square_poses.copy()
    turned[:, 2] = math.radians(10.0)
    holes = offset_points(square_poses, 0.2)  # the square's corners, unchanged
    turned[:, :2] = holes - 0.2 * np.column_stack((np.cos(turned[:, 2]), np.sin(turned[:, 2])))
    by_heading, by_yaw = World(turned), World(turned)
    by_heading.mount_payload(holes)
    by_yaw.mount_payload(holes, yaw=0.0)
    margin = PayloadSpec().margin
    np.testing.assert_allclose(by_yaw.payload_size, [2.0 + 2 * margin] * 2, atol=1e-12)
    assert by_heading.payload_size.min() > 2.0 + 2 * margin + 0.1
    assert by_yaw.readout.payload_pose[2] == 0.0


def test_a_non_finite_yaw_is_refused(square_poses):
    world = World(square_poses)
    with pytest.raises(ValueError, match="yaw must be a finite angle"):
        world.mount_payload(yaw=math.nan)
    assert not world.payload_mounted
