"""Wheel saturation (method.md section 5) and the plant disturbances."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from hqp_env.kinematics import unicycle_from_wheel_speeds, wheel_speeds
from hqp_env.params import ControllerParams
from hqp_env.world import Disturbances, World
from hqp_env.world.wheels import WheelModel

PARAMS = ControllerParams()
R, B = PARAMS.wheel_radius, PARAMS.track_width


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
    np.testing.assert_allclose(model.rim_speeds, R * np.array([[ratio], [1.0]]) * model.speeds)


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
    lagged = World([(0.0, 0.0, 0.0)], disturbances=Disturbances(actuator_lag=tau))
    prompt = World([(0.0, 0.0, 0.0)])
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
    full = World([(0.0, 0.0, 0.0)]).step(command)
    slippery = World([(0.0, 0.0, 0.0)], disturbances=Disturbances(traction_scale=0.5)).step(command)
    # From rest, each wheel pushes with half the (scaled) traction limit for the whole period:
    # the slip stays above (limit / 2) / k, 0.29 m/s (0.15 m/s slippery).
    np.testing.assert_allclose(full.velocities[0, 0], 270.0 * 0.05 / 46.0, rtol=1e-9)
    np.testing.assert_allclose(slippery.velocities[0, 0], 0.5 * 270.0 * 0.05 / 46.0, rtol=1e-9)
