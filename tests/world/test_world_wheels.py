"""Wheel saturation (docs/method.md §5) and the plant disturbances."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hqp_env.common.params import ControllerParams
from hqp_env.common.unicycle import unicycle_from_wheel_speeds, wheel_speeds
from hqp_env.world import Disturbances, RobotSpec, World
from hqp_env.world.wheels import WheelModel

PARAMS = ControllerParams()
R, B = PARAMS.wheel_radius, PARAMS.track_width
#: The wheels alone: no speed limiter between the command and the wheels.
UNLIMITED = RobotSpec(max_acceleration=math.inf, max_angular_acceleration=math.inf)


def run(world: World, command, steps: int):
    for _ in range(steps):
        readout = world.step(command)
    return readout


def test_too_fast_command_is_saturated_at_both_wheels():
    readout = run(World([(0.0, 0.0, 0.0)]), [(2.0, 0.0)], 40)
    np.testing.assert_allclose(readout.wheel_speeds_commanded, [[2.0 / R, 2.0 / R]])
    np.testing.assert_array_equal(readout.wheel_speeds_achieved, [[6.0, 6.0]])
    np.testing.assert_allclose(readout.velocities[0], (6.0 * R, 0.0, 0.0), atol=1e-12)


def test_sharp_turn_saturates_only_the_outer_wheel():
    command = np.array([(0.9, 2.0)])
    left, right = wheel_speeds(command, R, B)[0]
    assert left < PARAMS.wheel_speed_max < right
    readout = run(World([(0.0, 0.0, 0.0)]), command, 40)
    np.testing.assert_allclose(readout.wheel_speeds_commanded, [[left, right]])
    np.testing.assert_allclose(readout.wheel_speeds_achieved, [[left, PARAMS.wheel_speed_max]])
    v, omega = unicycle_from_wheel_speeds(readout.wheel_speeds_achieved, R, B)[0]
    vx, vy, rate = readout.velocities[0]
    # The speed keeps a steady slip of v ω² h m / (4 k) (test_world_drive): 2e-4 here.
    np.testing.assert_allclose(math.hypot(vx, vy), v, rtol=5e-4)
    np.testing.assert_allclose(rate, omega, rtol=1e-9)
    assert omega < 2.0  # clipping one wheel also reduced the curvature


@settings(max_examples=60, deadline=None)
@given(
    v=st.floats(-5.0, 5.0),
    omega=st.floats(-20.0, 20.0),
    lag=st.sampled_from([0.0, 0.01, 0.3]),
    ratio=st.floats(0.8, 1.2),
)
def test_achieved_wheel_speeds_stay_within_the_limits(v, omega, lag, ratio):
    model = WheelModel(PARAMS, np.array([lag, 0.0]), np.array([ratio, 1.0]), 0.005)
    commands = np.array([(v, omega), (-v, omega)])
    for _ in range(3):
        plan = model.plan(commands, 10)
    assert np.all(model.speeds >= PARAMS.wheel_speed_min)
    assert np.all(model.speeds <= PARAMS.wheel_speed_max)
    wheels = wheel_speeds(commands, R, B)
    inside = (wheels >= PARAMS.wheel_speed_min) & (wheels <= PARAMS.wheel_speed_max)
    if lag == 0.0:
        np.testing.assert_allclose(model.speeds[inside], wheels[inside])
    # The last substep's rim speeds are those of the wheel speeds at the end of the period
    # for the robot without lag; with a lag they lie between the period's start and end.
    np.testing.assert_allclose(plan.rim_speeds[-1, 1], R * model.speeds[1])
    np.testing.assert_array_equal(model.rim_speeds, R * np.array([[ratio], [1.0]]) * model.speeds)


@pytest.mark.parametrize("lag", [0.0, 0.2])
def test_rim_speeds_follow_the_speeds_bit_for_bit(lag):
    ratio = np.array([1.0, 1.1, 0.9])
    model = WheelModel(PARAMS, np.array([lag, 0.0, 0.0]), ratio, 0.005, 3.0, 6.0)
    radius = R * ratio[:, np.newaxis]
    np.testing.assert_array_equal(model.rim_speeds, np.zeros((3, 2)))
    commands = np.random.default_rng(2).uniform(-2.0, 2.0, (12, 3, 2))
    for command in commands:
        plan = model.plan(command, 10)
        np.testing.assert_array_equal(model.rim_speeds, radius * model.speeds)
        if lag == 0.0:  # constant over the period: one row, the speeds at its end
            assert plan.rim_speeds.shape == (1, 3, 2)
            np.testing.assert_array_equal(plan.rim_speeds[0], model.rim_speeds)
        else:
            assert plan.rim_speeds.shape == (10, 3, 2)


def test_wheel_radius_error_makes_the_robot_travel_further():
    # Two robots side by side; the second one's wheels are 10 % larger than assumed. The
    # wheel slips stay below the traction limit, where the drive is linear: from rest, 10 %
    # faster rims give 10 % more speed at every instant, so 10 % more distance.
    start = np.array([(0.0, 0.0, 0.0), (0.0, 3.0, 0.0)])
    disturbances = Disturbances(wheel_radius_ratio=(1.0, 1.1))
    straight = run(World(start, disturbances=disturbances), [(0.2, 0.0), (0.2, 0.0)], 60)
    nominal, larger = straight.poses[:, 0] - start[:, 0]
    assert nominal > 0.5
    np.testing.assert_allclose(larger / nominal, 1.1, rtol=1e-9)
    np.testing.assert_allclose(straight.velocities[:, 0], (0.2, 0.22), rtol=1e-9)
    turning = run(World(start, disturbances=disturbances), [(0.0, 0.5), (0.0, 0.5)], 60)
    nominal, larger = turning.poses[:, 2]
    np.testing.assert_allclose(larger / nominal, 1.1, rtol=1e-9)
    np.testing.assert_allclose(turning.velocities[:, 2], (0.5, 0.55), rtol=1e-9)
    # The encoders still read the commanded wheel speeds: the error is invisible to them.
    np.testing.assert_allclose(turning.wheel_speeds_achieved[0], turning.wheel_speeds_achieved[1])


def test_actuator_lag_follows_the_first_order_response():
    tau, speed, steps = 0.2, 0.02, 20
    lagged = World([(0.0, 0.0, 0.0)], robot=UNLIMITED, disturbances=Disturbances(actuator_lag=tau))
    prompt = World([(0.0, 0.0, 0.0)], robot=UNLIMITED)
    target = speed / R
    for k in range(1, steps + 1):
        readout = lagged.step([(speed, 0.0)])
        expected = target * (1.0 - math.exp(-k * lagged.dt / tau))
        np.testing.assert_allclose(
            readout.wheel_speeds_achieved, [[expected, expected]], rtol=1e-12
        )
    reference = run(prompt, [(speed, 0.0)], steps)
    # Over T = 1 s a first-order lag loses v τ (1 - e^{-T/τ}) of distance.
    deficit = reference.poses[0, 0] - readout.poses[0, 0]
    np.testing.assert_allclose(deficit, speed * tau * (1.0 - math.exp(-1.0 / tau)), rtol=1e-2)


def test_traction_scale_limits_the_acceleration():
    command = [(0.9, 0.0)]
    full = World([(0.0, 0.0, 0.0)], robot=UNLIMITED).step(command)
    slippery = World(
        [(0.0, 0.0, 0.0)], robot=UNLIMITED, disturbances=Disturbances(traction_scale=0.5)
    ).step(command)
    # From rest, each wheel pushes with half the (scaled) traction limit for the whole period:
    # the slip stays above (limit / 2) / k, 0.29 m/s (0.15 m/s slippery).
    np.testing.assert_allclose(full.velocities[0, 0], 270.0 * 0.05 / 46.0, rtol=1e-9)
    np.testing.assert_allclose(slippery.velocities[0, 0], 0.5 * 270.0 * 0.05 / 46.0, rtol=1e-9)


# --- The speed limiter: setpoints ramp at the robot's acceleration limits ---


def test_speed_step_from_rest_ramps_at_the_acceleration_limit():
    spec = RobotSpec()
    world = World([(0.0, 0.0, 0.0)], robot=spec)
    per_period = spec.max_acceleration * world.dt  # 0.15 m/s per 0.05 s period
    previous = 0.0
    for k in range(1, 11):
        readout = world.step([(0.9, 0.0)])
        setpoint = min(0.9, k * per_period)
        np.testing.assert_allclose(readout.wheel_speeds_achieved, [[setpoint / R] * 2], rtol=1e-12)
        np.testing.assert_allclose(readout.wheel_speeds_commanded, [[0.9 / R] * 2])
        speed = readout.velocities[0, 0]
        # The body follows the setpoint with its drive's lag: never faster than the ramp.
        assert speed - previous <= per_period * (1 + 1e-12)
        previous = speed


def test_yaw_rate_step_ramps_at_the_angular_acceleration_limit():
    spec = RobotSpec()
    world = World([(0.0, 0.0, 0.0)], robot=spec)
    per_period = spec.max_angular_acceleration * world.dt  # 0.3 rad/s per period
    for k in range(1, 6):
        readout = world.step([(0.0, 1.0)])
        omega = min(1.0, k * per_period)
        expected = wheel_speeds(np.array([(0.0, omega)]), R, B)
        np.testing.assert_allclose(readout.wheel_speeds_achieved, expected, rtol=1e-12)


def test_limiter_clamps_speed_and_yaw_rate_each_on_its_own():
    # A period of 10 substeps of 5 ms allows 0.15 m/s and 0.3 rad/s: the yaw-rate change is
    # within reach at once, the speed change takes four periods.
    model = WheelModel(PARAMS, np.zeros(1), np.ones(1), 0.005, 3.0, 6.0)
    for k in range(1, 6):
        model.plan(np.array([(0.5, 0.2)]), 10)
        np.testing.assert_allclose(model.setpoints, [(min(0.5, 0.15 * k), 0.2)], rtol=1e-12)


def test_commands_within_reach_pass_through_bit_for_bit():
    model = WheelModel(PARAMS, np.zeros(2), np.ones(2), 0.005, 3.0, 6.0)
    model.setpoints = np.array([(0.3, 0.1), (-0.2, 0.0)])
    commands = model.setpoints + np.array([(0.149, -0.299), (-0.1, 0.3)])
    model.plan(commands, 10)
    assert np.array_equal(model.setpoints, commands)
    # A ramp ends on the command exactly, too.
    far = commands + np.array([(0.2, 0.0), (0.0, -0.5)])
    model.plan(far, 10)
    assert not np.array_equal(model.setpoints, far)
    model.plan(far, 10)
    assert np.array_equal(model.setpoints, far)


def test_the_setpoint_does_not_wind_up_beyond_the_wheel_limits():
    # 2 s of a 5 m/s command leaves the setpoint at the wheels' top speed, 6 r = 0.99 m/s,
    # not at 5 m/s: a stop then slows the wheels at once, by 0.15 m/s a period.
    world = World([(0.0, 0.0, 0.0)])
    top = PARAMS.wheel_speed_max * R
    for _ in range(40):
        readout = world.step([(5.0, 0.0)])
    np.testing.assert_allclose(readout.wheel_speeds_achieved, [[PARAMS.wheel_speed_max] * 2])
    readout = world.step([(0.0, 0.0)])
    np.testing.assert_allclose(readout.wheel_speeds_achieved, [[(top - 0.15) / R] * 2])
    # A turn past the limits keeps its clipped curvature as the target (saturation per wheel).
    world = World([(0.0, 0.0, 0.0)])
    for _ in range(40):
        readout = world.step([(2.0, 5.0)])
    expected = np.clip(wheel_speeds(np.array([(2.0, 5.0)]), R, B), -6.0, 6.0)
    np.testing.assert_allclose(readout.wheel_speeds_achieved, expected, rtol=1e-12)


def reference_wheels(commands, tau: float, h: float, substeps: int):
    """Rim speeds per substep and end wheel speeds of one robot, substep by substep.

    Each period the limiter moves the setpoint q by at most (3, 6) T with T = substeps h
    towards the twist of the saturated wheel speeds, the wheels saturate, and the lag
    ω(t) = u + (ω_k - u) e^{-t/τ} runs on the input u held over each substep.
    """
    decay, step = math.exp(-h / tau), np.array([3.0, 6.0]) * substeps * h
    setpoint, speed, periods = np.zeros(2), np.zeros(2), []
    for command in commands:
        wheels = wheel_speeds(np.array([command]), R, B)
        saturated = np.clip(wheels, -6.0, 6.0)
        clipped = np.abs(saturated - wheels).max() > 1e-6
        target = unicycle_from_wheel_speeds(saturated, R, B)[0] if clipped else command
        setpoint = setpoint + np.clip(np.asarray(target) - setpoint, -step, step)
        u = np.clip(wheel_speeds(setpoint[np.newaxis], R, B)[0], -6.0, 6.0)
        means = []
        for _ in range(substeps):
            means.append(R * (u + (speed - u) * tau / h * (1.0 - decay)))
            speed = u + (speed - u) * decay
        periods.append((np.array(means), speed))
    return periods


@settings(max_examples=30, deadline=None)
@given(v=st.floats(-1.0, 1.0), omega=st.floats(-3.0, 3.0), tau=st.sampled_from([0.02, 0.3]))
def test_limiter_and_lag_match_the_substep_recursion(v, omega, tau):
    h, substeps = 0.005, 10
    commands = [(v, omega), (-v, 0.5 * omega), (v, omega), (v, omega)]
    model = WheelModel(PARAMS, np.array([tau]), np.array([1.0]), h, 3.0, 6.0)
    for command, (means, speed) in zip(
        commands, reference_wheels(commands, tau, h, substeps), strict=True
    ):
        plan = model.plan(np.array([command]), substeps)
        np.testing.assert_allclose(plan.rim_speeds[:, 0], means, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(model.speeds[0], speed, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        (
            {"max_acceleration": 0.0},
            r"RobotSpec.max_acceleration must be finite or math.inf and > 0",
        ),
        ({"max_angular_acceleration": -6.0}, "max_angular_acceleration must be finite or math.inf"),
        ({"max_acceleration": math.nan}, "max_acceleration must be finite or math.inf"),
        ({"max_acceleration": -math.inf}, "max_acceleration must be finite or math.inf"),
    ],
)
def test_bad_acceleration_limits_are_refused(changes, message):
    with pytest.raises(ValueError, match=message):
        RobotSpec(**changes)
