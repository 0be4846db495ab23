"""The default sensing range fits the team; wide teams of 5 to 8 robots run to their goals.

Before the default came from the team it was 3 m, and every team below, whose safety distance
exceeds 3 m, was refused at load as soon as its scenario had an obstacle.
"""

import math
import re

import numpy as np
import pytest
import yaml

from hqp_env.common.unicycle import offset_points
from hqp_env.control.tasks import NavigationTask
from hqp_env.scenarios import Scenario, builtin_scenario, load_scenario, random_scenario
from hqp_env.scenarios.geometry import passing_clearance, placed_shape
from hqp_env.scenarios.scenario import SENSOR_MARGIN
from hqp_env.sim.mission import run_mission
from hqp_env.world import Circle, PayloadSpec

OFFSET = 0.2  # [m], the default offset length l
SAFETY = 0.8  # [m], the default individual safety distance d_si
MARGIN = PayloadSpec().margin


def arrow(n: int) -> np.ndarray:
    """A head (tip and barbs, pointing +x) and a shaft of the remaining robots behind the tip."""
    head = [(2.4, 0.0), (1.2, 1.5), (1.2, -1.5)]
    shaft = [(-1.3 * k, 0.0) for k in range(n - 3)]
    return np.array(head + shaft)


def line_abreast(n: int) -> np.ndarray:
    """Robots side by side across the direction of travel, 1.4 m apart, staggered by 0.4 m."""
    index = np.arange(n)
    return np.column_stack((np.where(index % 2 == 0, 0.2, -0.2), 1.4 * (index - (n - 1) / 2)))


def wedge(n: int) -> np.ndarray:
    """A V with its tip ahead (+x): arms 1 m back and 1.3 m out per robot."""
    points = [(0.0, 0.0)]
    for k in range(1, n):
        points.append((-1.0 * ((k + 1) // 2), 1.3 * ((k + 1) // 2) * (1 if k % 2 else -1)))
    return np.array(points)


def ring(n: int) -> np.ndarray:
    """A regular n-gon of circumradius 2.2 m."""
    angle = 2.0 * math.pi * np.arange(n) / n
    return 2.2 * np.column_stack((np.cos(angle), np.sin(angle)))


def _weights(shape: np.ndarray) -> np.ndarray:
    weights = np.zeros(len(shape))
    weights[np.argsort(-shape[:, 0], kind="stable")[:2]] = 0.5  # the two front robots
    return weights


def _team(shape: np.ndarray, goal, obstacles=()) -> dict:
    """File form of the team in its shape at (0, 0, 0), heading θ_0, with no sensor_range."""
    weights = _weights(shape)
    heading = NavigationTask(weights, shape).reference_heading
    points = placed_shape(shape, (0.0, 0.0, 0.0))
    centres = points - OFFSET * np.array([math.cos(heading), math.sin(heading)])
    robots = np.column_stack((centres, np.full(len(shape), heading)))
    return {
        "robots": robots.tolist(),
        "shape": shape.tolist(),
        "heading_weights": weights.tolist(),
        "goals": [list(goal)],
        "obstacles": [
            {"circle": {"center": list(center), "radius": radius}} for center, radius in obstacles
        ],
    }


def _beside_the_path(shape: np.ndarray, goal) -> list[tuple[tuple[float, float], float]]:
    """Two discs by the straight path: one within d_st of it (the team must swerve), one on the
    other side just outside d_st (sensed, passed)."""
    clearance = passing_clearance(shape, MARGIN, SAFETY)
    length = math.hypot(goal[0], goal[1])
    along = np.array(goal[:2]) / length
    across = np.array([-along[1], along[0]])
    near = 0.45 * length * along + (clearance - 0.2) * across  # surface 0.6 m inside d_st
    far = 0.7 * length * along - (clearance + 1.0) * across  # surface 0.5 m outside d_st
    return [(tuple(near.tolist()), 0.4), (tuple(far.tolist()), 0.5)]


WIDE_TEAMS = {
    "arrow-5": (arrow(5), (14.0, 0.0, 0.0)),
    "wedge-5": (wedge(5), (12.0, -3.0, 0.2)),
    "line-abreast-6": (line_abreast(6), (14.0, 0.0, 0.3)),
    "arrow-7": (arrow(7), (12.0, 4.0, 0.0)),
    "wedge-7": (wedge(7), (14.0, 0.0, 0.0)),
    "ring-8": (ring(8), (14.0, 0.0, -0.4)),
    "line-abreast-8": (line_abreast(8), (13.0, 2.0, 0.0)),
}


@pytest.mark.parametrize(("shape", "goal"), WIDE_TEAMS.values(), ids=WIDE_TEAMS.keys())
def test_a_wide_team_without_a_sensor_range_reaches_its_goal(shape, goal):
    obstacles = _beside_the_path(shape, goal)
    data = _team(shape, goal, obstacles)
    team_safety = passing_clearance(shape, MARGIN, SAFETY)
    assert 5 <= len(shape) <= 8 and team_safety > 3.0  # the old default, 3 m, was too small
    with pytest.raises(ValueError, match=r"sensor_range \(3\.0 m\) must exceed"):
        Scenario.from_dict({**data, "sensor_range": 3.0})

    scenario = Scenario.from_dict(data)
    assert scenario.params.team_safety_distance == team_safety
    assert scenario.sensor_range == pytest.approx(team_safety + SENSOR_MARGIN)
    log = run_mission(scenario, settle_time=1.0)

    assert log.reached_all_goals, f"goal reached at {log.goal_times}"
    assert not log.contacts.any(), "no robot or plate touched an obstacle or another robot"
    assert not log.fallbacks.any()
    carrying = log.stages == 2
    assert carrying.any()
    assert np.abs(log.formation_errors[carrying]).max() < 1e-3  # [m], while carrying
    assert np.abs(log.formation_errors[-1]).max() < 1e-4
    assert abs(log.navigation_errors[-1][2]) < math.radians(2.0)
    # The obstacles were sensed, in time: the centroid kept the team safety distance from each.
    assert np.isfinite(log.nearest_obstacle).any()
    centroids = np.array([offset_points(poses, OFFSET).mean(axis=0) for poses in log.poses])
    for center, radius in obstacles:
        gaps = np.linalg.norm(centroids - np.array(center), axis=1) - radius
        assert gaps.min() > team_safety - 0.05, (center, gaps.min())


def test_the_issues_case_a_five_robot_arrow_in_a_file_of_ones_own(tmp_path):
    shape, goal = WIDE_TEAMS["arrow-5"]
    path = tmp_path / "my_arrow.yaml"
    path.write_text(yaml.safe_dump(_team(shape, goal, _beside_the_path(shape, goal))))
    scenario = load_scenario(path)
    assert scenario.sensor_range > scenario.params.team_safety_distance > 3.0
    log = run_mission(scenario)
    assert log.reached_all_goals and log.collision_steps == 0


def _smallest_valid(message: str) -> float:
    found = re.search(r"smallest valid value, to the millimetre, is ([0-9.]+) m", message)
    assert found, message
    return float(found.group(1))


@pytest.mark.parametrize(
    "shape", [arrow(5), ring(8), line_abreast(6)], ids=["arrow", "ring", "line"]
)
def test_a_too_small_sensor_range_names_the_smallest_valid_value(shape):
    data = _team(shape, (14.0, 0.0, 0.0), _beside_the_path(shape, (14.0, 0.0, 0.0)))
    team_safety = passing_clearance(shape, MARGIN, SAFETY)
    with pytest.raises(ValueError) as error:
        Scenario.from_dict({**data, "sensor_range": 3.0})
    message = str(error.value)
    assert f"the team safety distance ({team_safety:.6g} m" in message
    assert f"= {team_safety + SENSOR_MARGIN:.6g} m" in message  # the default it offers
    assert "omit sensor_range" in message
    smallest = _smallest_valid(message)
    assert team_safety < smallest <= team_safety + 0.001
    assert Scenario.from_dict({**data, "sensor_range": smallest}).sensor_range == smallest
    with pytest.raises(ValueError, match=r"must exceed the team safety distance"):
        Scenario.from_dict({**data, "sensor_range": round(smallest - 0.001, 3)})


def test_the_smallest_valid_value_of_an_explicit_safety_distance(valid_data):
    # d_st = 3 m exactly: the smallest valid value in millimetres is 3.001 m, not 3.0 m.
    data = {**valid_data, "controller": {"team_safety_distance": 3.0}, "sensor_range": 2.0}
    with pytest.raises(ValueError) as error:
        Scenario.from_dict(data)
    assert _smallest_valid(str(error.value)) == 3.001
    assert Scenario.from_dict({**data, "sensor_range": 3.001}).sensor_range == 3.001
    # Without a sensor_range, the range follows the explicit safety distance.
    del data["sensor_range"]
    assert Scenario.from_dict(data).sensor_range == 3.0 + SENSOR_MARGIN


def test_an_explicit_range_is_checked_once_there_are_obstacles(valid_data):
    free = Scenario.from_dict({**valid_data, "obstacles": [], "sensor_range": 1.0})
    assert free.sensor_range == 1.0  # nothing to sense: any range will do
    with pytest.raises(ValueError, match=r"sensor_range \(1\.0 m\) must exceed"):
        free.with_changes(obstacles=(Circle((5.0, 5.0), 0.5),))


def test_a_derived_range_follows_the_team_through_changes_and_files(tmp_path, valid_data):
    scenario = Scenario.from_dict(valid_data)
    square = passing_clearance(scenario.shape, MARGIN, SAFETY)
    assert scenario.sensor_range == square + SENSOR_MARGIN
    assert scenario.to_dict()["sensor_range"] is None  # saved as "derive it"
    path = tmp_path / "derived.yaml"
    path.write_text(yaml.safe_dump(scenario.to_dict()))
    assert load_scenario(path) == scenario
    # A wider shape gets a longer range, unless the range is given.
    wider = scenario.with_changes(shape=scenario.shape * 1.5, robots=_wider_robots(scenario))
    assert wider.sensor_range == passing_clearance(wider.shape, MARGIN, SAFETY) + SENSOR_MARGIN
    assert wider.sensor_range > scenario.sensor_range
    safer = scenario.with_changes(controller={"team_safety_distance": 4.0})
    assert safer.sensor_range == 4.0 + SENSOR_MARGIN
    fixed = scenario.with_changes(sensor_range=7.0)
    assert fixed.sensor_range == 7.0 and fixed.to_dict()["sensor_range"] == 7.0
    assert fixed.with_changes(shape=scenario.shape * 1.5).sensor_range == 7.0
    assert fixed.with_changes(sensor_range=None) == scenario


def _wider_robots(scenario: Scenario) -> np.ndarray:
    robots = scenario.robots.copy()
    robots[:, :2] = scenario.shape * 1.5 - [OFFSET, 0.0]
    return robots


@pytest.mark.parametrize("name", ["sim1", "sim2", "experiment", "u_trap"])
def test_the_builtins_keep_their_three_metre_range(name):
    scenario = builtin_scenario(name)
    assert scenario.sensor_range == 3.0
    assert scenario.to_dict()["sensor_range"] == 3.0
    # Explicit: a changed scenario keeps it (a derived range would become 3.42 m or more).
    assert scenario.with_changes(obstacles=(), seed=1).sensor_range == 3.0


def test_random_scenarios_keep_their_range():
    for seed in range(40):
        scenario = random_scenario(seed)
        clearance = passing_clearance(scenario.shape, MARGIN, SAFETY)
        assert scenario.sensor_range == max(3.0, clearance + 1.0)
        assert scenario.to_dict()["sensor_range"] == scenario.sensor_range
