"""The simulation core's targets: goals in order, each preceded by its waypoints."""

import math

import numpy as np
import pytest

from hqp_env.common.unicycle import offset_points
from hqp_env.control.controller import Stage
from hqp_env.scenarios import builtin_scenario
from hqp_env.sim.simulation import TransportSimulation

# The 2 m square of sim1 (payload mounted, start formation pose (0, 0, 0)), two goals.
GOALS = [[3.0, 0.0, 0.3], [3.0, 2.5, -0.2]]


def _square(goals=GOALS):
    return builtin_scenario("sim1").with_changes(goals=goals)


def _run(simulation, limit=60.0):
    records = []
    while not simulation.done and simulation.time < limit:
        records.append(simulation.advance())
    return records


def test_targets_are_each_goals_waypoints_then_the_goal_with_the_goals_heading():
    waypoints = [[[1.0, 1.0], [2.0, 1.0]], [[3.5, 1.0]]]
    simulation = TransportSimulation(_square(), waypoints=waypoints)
    expected = [
        ([1.0, 1.0, 0.3], 0, False),
        ([2.0, 1.0, 0.3], 0, False),
        (GOALS[0], 0, True),
        ([3.5, 1.0, -0.2], 1, False),
        (GOALS[1], 1, True),
    ]
    got = [(t.pose.tolist(), t.goal_index, t.is_goal) for t in simulation.targets]
    assert got == expected
    assert simulation.target is simulation.targets[0]


def test_without_waypoints_the_targets_are_the_goals():
    simulation = TransportSimulation(_square())
    assert [(t.pose.tolist(), t.is_goal) for t in simulation.targets] == [
        (GOALS[0], True),
        (GOALS[1], True),
    ]


def test_a_goal_with_an_empty_waypoint_array_is_still_a_target():
    simulation = TransportSimulation(_square(), waypoints=[np.zeros((0, 2)), [[3.5, 1.0]]])
    assert [(t.goal_index, t.is_goal) for t in simulation.targets] == [
        (0, True),
        (1, False),
        (1, True),
    ]


@pytest.mark.parametrize("tolerance", [0.3, 0.1])
def test_a_waypoint_is_passed_within_its_tolerance_then_the_goal_is_reached(tolerance):
    waypoint = np.array([1.5, 1.0])
    simulation = TransportSimulation(
        _square(GOALS[:1]), waypoints=[[waypoint]], waypoint_tolerance=tolerance
    )
    records = _run(simulation)
    assert simulation.done
    on_waypoint = [not record.target.is_goal for record in records]
    switch = on_waypoint.index(False) - 1  # the period that passed the waypoint
    assert all(on_waypoint[: switch + 1]) and not any(on_waypoint[switch + 1 :])
    distances = [math.hypot(*record.navigation_error[:2]) for record in records[: switch + 1]]
    assert distances[-1] < tolerance <= min(distances[:-1])
    np.testing.assert_allclose(records[switch].target.pose, [*waypoint, GOALS[0][2]])
    assert not records[switch].goal_reached
    assert [record.goal_reached for record in records].count(True) == 1
    last = records[-1]
    assert last.goal_reached and last.target.is_goal
    assert simulation.goal_times[0] == pytest.approx(last.readout.time)
    assert math.hypot(*last.navigation_error[:2]) < simulation.position_tolerance
    assert abs(last.navigation_error[2]) < simulation.heading_tolerance
    assert simulation.target is None
    with pytest.raises(RuntimeError, match="every goal is reached"):
        simulation.control()


def test_goal_times_are_recorded_in_order_and_stay_nan_for_goals_not_reached():
    simulation = TransportSimulation(_square())
    records = _run(simulation)
    reached = [record for record in records if record.goal_reached]
    assert [record.target.goal_index for record in reached] == [0, 1]
    np.testing.assert_allclose(simulation.goal_times, [r.readout.time for r in reached])
    assert simulation.goal_times[0] < simulation.goal_times[1]
    short = TransportSimulation(_square())
    _run(short, limit=0.5 * simulation.goal_times[0])
    assert np.isnan(short.goal_times).all() and not short.done


def test_a_waypoint_counts_as_passed_only_once_carrying():
    scenario = builtin_scenario("experiment")
    start = scenario.goals[1, :2]  # the mission starts (and ends) here, forming first
    simulation = TransportSimulation(scenario, waypoints=[[start], [[7.0, -3.0]]])
    records = []
    while not records or records[-1].output.stage is Stage.FORMING:
        records.append(simulation.advance())
    forming, first_carrying = records[:-1], records[-1]
    assert forming, "the experiment starts in S1"
    for record in forming:
        assert not record.target.is_goal
        assert math.hypot(*record.navigation_error[:2]) < simulation.waypoint_tolerance
    assert math.hypot(*first_carrying.navigation_error[:2]) < simulation.waypoint_tolerance
    assert simulation.target.is_goal and simulation.target.goal_index == 0


@pytest.mark.parametrize(
    ("waypoints", "message"),
    [
        ([[[1.0, 1.0]]], r"one array per goal \(2\), got 1"),
        ([[[1.0, 1.0, 0.0]], []], r"waypoints for goal 0 must be finite \(x, y\) rows"),
        ([[1.0, 1.0], []], r"waypoints for goal 0 must be finite \(x, y\) rows"),
        ([[], [[1.0, math.nan]]], r"waypoints for goal 1 must be finite \(x, y\) rows"),
        ([[], [[math.inf, 0.0]]], r"waypoints for goal 1 must be finite"),
    ],
)
def test_bad_waypoints_raise_a_clear_error(waypoints, message):
    with pytest.raises(ValueError, match=message):
        TransportSimulation(_square(), waypoints=waypoints)


def test_a_non_positive_waypoint_tolerance_is_rejected():
    with pytest.raises(ValueError, match="tolerances must be > 0"):
        TransportSimulation(_square(), waypoint_tolerance=0.0)


def test_a_settle_time_holds_the_last_goal_after_it_is_reached():
    simulation = TransportSimulation(_square(GOALS[:1]), settle_time=1.0)
    records = _run(simulation)
    reached = [record.goal_reached for record in records]
    assert reached.count(True) == 1
    at = reached.index(True)
    assert simulation.goal_times[0] == pytest.approx(records[at].readout.time)
    held = records[at + 1 :]
    assert len(held) == round(1.0 / simulation.world.dt)
    assert all(record.target is records[at].target for record in held)
    assert simulation.done
    # The hold shows the steady state: the heading keeps converging below the tolerance.
    assert abs(held[-1].navigation_error[2]) < abs(records[at].navigation_error[2])


def test_a_negative_settle_time_is_rejected():
    with pytest.raises(ValueError, match="settle_time"):
        TransportSimulation(_square(), settle_time=-1.0)


def test_the_true_points_are_the_readouts_offset_points_computed_once_per_state():
    simulation = TransportSimulation(_square())
    length = simulation.params.offset_length
    points = simulation.true_points()
    np.testing.assert_array_equal(points, offset_points(simulation.world.readout.poses, length))
    assert simulation.true_points() is points and not points.flags.writeable
    simulation.advance()
    moved = simulation.true_points()
    assert moved is not points
    np.testing.assert_array_equal(moved, offset_points(simulation.world.readout.poses, length))


def test_a_goal_at_the_right_place_but_the_wrong_heading_is_not_reached():
    simulation = TransportSimulation(_square([[0.0, 0.0, 0.3]]))  # sim1 starts at (0, 0, 0)
    record = simulation.advance()
    assert math.hypot(*record.navigation_error[:2]) < simulation.position_tolerance
    assert record.goal_reached is False  # a plain bool, as every record field and env info
    assert simulation.target is simulation.targets[0]
