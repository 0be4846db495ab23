"""Metrics on a small hand-made log whose answers are known."""

import math

import numpy as np
import pytest

from baselines.clearance import ClearanceGauge, min_clearance, plate_half_extents
from baselines.metrics import METRIC_NAMES, mission_metrics
from hqp_env.scenarios import Scenario, builtin_scenario
from hqp_env.sim.mission import MissionLog, run_mission
from hqp_env.sim.simulation import TransportSimulation
from hqp_env.world.obstacles import Box, Circle

NAN = math.nan
OBSTACLE = Circle((10.0, 0.0), 1.0)


def _scenario():
    return Scenario(
        robots=[[-0.2, -1.0, 0.0], [-0.2, 1.0, 0.0]],
        shape=[[0.0, -1.0], [0.0, 1.0]],
        heading_weights=[1.0, 0.0],
        goals=[[0.0, 0.0, 0.0], [5.0, 0.0, 0.0]],
        obstacles=(OBSTACLE,),
    )


def _log(**changes):
    """Four periods of two robots, dt 0.5 s: S1, S2, S2, S1."""
    far = [[-20.0, -1.0, 0.0], [-20.0, 1.0, 0.0]]
    fields = dict(
        times=np.array([0.0, 0.5, 1.0, 1.5]),
        stages=np.array([1, 2, 2, 1]),
        goal_index=np.array([0, 0, 1, 1]),
        commands=np.zeros((4, 2, 2)),
        # Row 1: offset points (0, -1), (0, 1) under the plate at (0, 0, 0); row 2: robot 0
        # at (7, 0) heading +x, its body's front 10 - 1 - 7 - 0.495 = 1.505 m from the disc.
        poses=np.array(
            [far, [[-0.2, -1.0, 0.0], [-0.2, 1.0, 0.0]], [[7.0, 0.0, 0.0], far[1]], far]
        ),
        velocities=np.zeros((4, 2, 3)),
        # The plate, 0.6 x 2.6 m (margin 0.3), at (8, 0) in row 3: 10 - 1 - 8.3 = 0.7 m.
        payload_poses=np.array([[NAN] * 3, [0.0, 0.0, 0.0], [-20.0, 0.0, 0.0], [8.0, 0.0, 0.0]]),
        pin_forces=np.array([[NAN, NAN], [3.0, 4.0], [5.0, 1.0], [2.0, 2.0]]),
        lateral_slip=np.array([[0.0, 0.1], [0.1, -0.3], [0.0, 0.0], [0.2, 0.0]]),
        wheel_slip=np.array(
            [[[0.0, 0.0]] * 2, [[0.05, -0.5], [0.0, 0.0]], [[0.1, 0.0]] * 2, [[0.0, 0.0]] * 2]
        ),
        wheel_speeds_commanded=np.array(
            [[[1.0, 2.0]] * 2, [[-5.5, 0.0]] * 2, [[0.0, 0.0]] * 2, [[3.0, 3.0]] * 2]
        ),
        wheel_speeds_achieved=np.zeros((4, 2, 2)),
        # A robot touches in row 0, the plate in row 2, robots touch each other in row 3.
        contacts=np.array([[1, 0, 0], [0, 0, 0], [0, 1, 0], [0, 0, 2]]),
        formation_errors=np.array([[0.5], [0.01], [-0.03], [0.2]]),
        navigation_errors=np.array(
            [[1.0, 0.0, 0.0], [0.5, 0.0, 0.1], [0.0, 0.0, 0.0], [0.3, 0.4, math.radians(-2.0)]]
        ),
        targets=np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [5.0, 0.0, 0.0], [5.0, 0.0, 0.0]]),
        nearest_obstacle=np.full(4, np.inf),
        solver_iterations=np.zeros(4, dtype=int),
        fallbacks=np.array([False, True, True, False]),
        edges=np.array([[0, 1]]),
        goals=np.array([[0.0, 0.0, 0.0], [5.0, 0.0, 0.0]]),
        goal_times=np.array([1.0, NAN]),
        mount_time=0.5,
        payload_size=np.array([0.6, 2.6]),
        dt=0.5,
    )
    fields.update(changes)
    return MissionLog(**fields)


def test_metrics_of_a_hand_made_log():
    metrics = mission_metrics(_log(), _scenario(), median_control_step_us=12.5)
    assert tuple(metrics) == METRIC_NAMES
    expected = {
        "reached_goal": False,
        "goals_reached": 1,
        "time_to_goal_s": None,
        "goal_times_s": [1.0, None],
        "max_interdistance_error_s2_m": 0.03,
        "rms_interdistance_error_s2_m": math.sqrt((0.01**2 + 0.03**2) / 2),
        "max_interdistance_error_s2_after_1s_m": None,  # S2 ends before 0.5 + 1 s
        "final_heading_error_deg": 2.0,
        "final_position_error_m": 0.5,
        "min_goal_distance_m": 0.0,  # rows 2 and 3 track the last goal (5, 0, 0)
        "s1_duration_s": 0.5,
        "reforming_events": 1,
        "min_clearance_m": 0.0,  # rows 0 and 2 have contacts; the poses alone give 0.7 m
        "collisions": 2,
        "collision_steps": 2,
        "max_pin_force_N": 5.0,
        "max_pin_force_after_1s_N": 2.0,
        "max_slip_mps": 0.3,
        "max_wheel_slip_mps": 0.5,
        "max_wheel_speed_radps": 5.5,
        "solver_failures": 2,
        "median_control_step_us": 12.5,
        "simulated_time_s": 2.0,
    }
    for key, value in expected.items():
        assert metrics[key] == pytest.approx(value), key
    assert min_clearance(_log(), _scenario().obstacles) == pytest.approx(0.7)


def test_settled_metrics_leave_out_the_first_second_after_mounting():
    log = _log(formation_errors=np.array([[0.5], [0.04], [-0.03], [0.2]]), mount_time=0.0)
    metrics = mission_metrics(log, _scenario())
    assert metrics["max_interdistance_error_s2_m"] == pytest.approx(0.04)
    assert metrics["max_interdistance_error_s2_after_1s_m"] == pytest.approx(0.03)
    assert metrics["max_pin_force_after_1s_N"] == pytest.approx(5.0)


def test_reached_goals_contact_episodes_and_a_run_never_mounted():
    log = _log(
        goal_times=np.array([1.0, 2.0]),
        contacts=np.array([[1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 0]]),
        stages=np.ones(4, dtype=int),
        payload_poses=np.full((4, 3), NAN),
        pin_forces=np.full((4, 2), NAN),
        mount_time=NAN,
    )
    metrics = mission_metrics(log, _scenario())
    assert metrics["reached_goal"] is True
    assert metrics["time_to_goal_s"] == 2.0
    assert (metrics["collisions"], metrics["collision_steps"]) == (1, 3)
    for key in (
        "max_interdistance_error_s2_m",
        "rms_interdistance_error_s2_m",
        "s1_duration_s",
        "max_pin_force_N",
        "median_control_step_us",
    ):
        assert metrics[key] is None, key
    # Without the plate only the robots count: robot 0's body in row 2; contacts cap it at 0.
    assert min_clearance(log, _scenario().obstacles) == pytest.approx(1.505)
    assert metrics["min_clearance_m"] == 0.0


def test_plate_extents_are_the_logged_plate_size():
    np.testing.assert_allclose(plate_half_extents(_log()), [0.3, 1.3])
    assert plate_half_extents(_log(payload_size=np.full(2, np.nan))) is None


def test_a_logged_plate_is_the_worlds_plate():
    scenario = builtin_scenario("experiment").with_changes(time_limit=2.0)
    simulation = TransportSimulation(scenario)
    while not simulation.world.payload_mounted:
        simulation.advance()
    plate = next(s for s in simulation.world.space.shapes if s.body.mass == scenario.payload.mass)
    corners = np.array(plate.get_vertices())
    np.testing.assert_allclose(simulation.world.payload_size, np.ptp(corners, axis=0))
    # The plate is the 2 m square's, 0.3 m wider on every side, along the formation's axes.
    np.testing.assert_allclose(simulation.world.payload_size, [2.6, 2.6], atol=1e-12)
    np.testing.assert_array_equal(run_mission(scenario).payload_size, simulation.world.payload_size)


def test_a_contact_caps_the_clearance_at_zero():
    scenario = _scenario()
    far = mission_metrics(_log(contacts=np.zeros((4, 3), dtype=int)), scenario)
    touching = mission_metrics(_log(), scenario)
    assert far["min_clearance_m"] > 0
    assert touching["min_clearance_m"] == 0.0


def test_clearance_of_boxes_outside_and_inside_obstacles():
    gauge = ClearanceGauge([Circle((2.0, 0.0), 0.5), Box((0.0, 3.0), (1.0, 1.0))])
    body = (0.99, 0.57)
    assert gauge.box_distance(Box((0.0, 0.0), body)) == pytest.approx(2.0 - 0.495 - 0.5)
    assert gauge.box_distance(Box((1.5, 0.0), body)) == pytest.approx(-0.495)  # into the disc
    assert gauge.box_distance(Box((0.0, 2.0), body)) == pytest.approx(2.5 - 2.285)
    assert gauge.box_distance(Box((0.0, 2.6), body)) == pytest.approx(-(2.885 - 2.5))
    # Turned by atan2(w, l), the body's corner (-l/2, w/2) points along -x, at the half
    # diagonal from its centre: 0.1 m from the square's side x = 0.5.
    corner = 0.5 * math.hypot(*body)
    turned = Box((0.6 + corner, 3.0), body, math.atan2(body[1], body[0]))
    assert gauge.box_distance(turned) == pytest.approx(0.1)
    assert min_clearance(_log(), []) == math.inf
