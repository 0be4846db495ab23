"""resolve_scenario for each kind of input; the default duration and an explicit time limit."""

import math
from pathlib import Path

import numpy as np
import pytest

from hqp_env.control.tasks import NavigationTask
from hqp_env.scenarios import (
    Scenario,
    builtin_scenario,
    random_scenario,
    resolve_scenario,
    save_scenario,
)
from hqp_env.scenarios.geometry import overlapping_footprints, placed_shape
from hqp_env.world import RobotSpec


def test_resolve_each_kind_of_input(tmp_path, valid_data):
    assert resolve_scenario("sim2") == builtin_scenario("sim2")
    assert resolve_scenario("random") == random_scenario(seed=0)
    scenario = Scenario.from_dict(valid_data, name="mine")
    assert resolve_scenario(scenario) is scenario
    path = tmp_path / "mine.json"
    save_scenario(scenario, path)
    assert resolve_scenario(path) == scenario
    assert resolve_scenario(str(path)) == scenario


@pytest.mark.parametrize("spec", ["sim3", "missing.yaml", 3, None, Path("nowhere.yaml")])
def test_resolve_rejects_the_rest_naming_the_builtins(spec):
    builtins = r"give a built-in name \(sim1, sim2, experiment, u_trap\)"
    with pytest.raises(ValueError, match=builtins):
        resolve_scenario(spec)


def test_default_duration_of_sim1():
    # 60 s + |(5, 3) - (0, 0)| / 0.25 m/s, no heading change.
    assert builtin_scenario("sim1").duration == pytest.approx(60.0 + math.hypot(5.0, 3.0) / 0.25)


def test_default_duration_sums_legs_and_wrapped_turns(valid_data):
    valid_data["goals"] = [[10.0, 0.0, 3.0], [10.0, 0.0, -3.0], [10.0, 4.0, -3.0]]
    scenario = Scenario.from_dict(valid_data)
    # Start (0, 0, 0): 10 m then 0 m then 4 m; turns 3 rad, then 2π - 6 rad (not 6), then 0.
    expected = 60.0 + 14.0 / 0.25 + (3.0 + (2 * math.pi - 6.0)) / 0.15
    assert scenario.duration == pytest.approx(expected)


def test_default_duration_starts_from_the_start_formation_pose():
    scenario = builtin_scenario("experiment")
    points = scenario.robots[:, :2] + 0.2 * np.column_stack(
        (np.cos(scenario.robots[:, 2]), np.sin(scenario.robots[:, 2]))
    )
    start = NavigationTask(scenario.heading_weights, scenario.shape).formation_pose(points)
    out, back = scenario.goals
    length = np.hypot(*(out[:2] - start[:2])) + np.hypot(*(back[:2] - out[:2]))
    turn = abs(out[2] - start[2]) + abs(back[2] - out[2])
    assert scenario.duration == pytest.approx(60.0 + length / 0.25 + turn / 0.15)


def test_explicit_time_limit_is_the_duration():
    scenario = builtin_scenario("sim1").with_changes(time_limit=42.0)
    assert scenario.duration == 42.0 and scenario.time_limit == 42.0


def test_placed_shape_has_the_formation_pose():
    q = np.array([[1.5, 0.3], [0.9, -1.2], [-1.0, -0.8], [-0.7, 1.1]])
    navigation = NavigationTask([0.5, 0.5, 0.0, 0.0], q)
    for pose in ([0.0, 0.0, 0.0], [3.0, -2.0, 2.5], [-1.0, 4.0, -math.pi / 2]):
        placed = navigation.formation_pose(placed_shape(q, pose))
        np.testing.assert_allclose(placed, pose, atol=1e-12)


def test_footprints_are_oriented_boxes():
    robot = RobotSpec()
    side_by_side = np.array([[0.0, 0.0, 0.0], [0.0, 0.6, 0.0]])
    assert overlapping_footprints(side_by_side, robot) == []
    assert overlapping_footprints(side_by_side * [1, 0.9, 1], robot) == [(0, 1)]
    end_to_end = np.array([[0.0, 0.0, math.pi / 2], [0.6, 0.0, math.pi / 2]])
    assert overlapping_footprints(end_to_end, robot) == []
    assert overlapping_footprints(end_to_end * [1, 1, 0], robot) == [(0, 1)]
    # Rotated by 45°, two robots 0.8 m apart on the diagonal overlap (their corners meet).
    diagonal = np.array([[0.0, 0.0, math.pi / 4], [0.57, 0.57, math.pi / 4]])
    assert overlapping_footprints(diagonal, robot) == [(0, 1)]
