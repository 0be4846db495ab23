"""random_scenario: deterministic, varied, and always valid with a clear corridor."""

import math

import numpy as np
import pytest

from hqp_env.common.unicycle import offset_points
from hqp_env.scenarios import Scenario, random_scenario
from hqp_env.scenarios.geometry import ObstacleMap, overlapping_footprints
from hqp_env.world import Box, Circle, RobotSpec

SEEDS = range(60)


@pytest.fixture(scope="module")
def scenarios() -> dict[int, Scenario]:
    return {seed: random_scenario(seed) for seed in SEEDS}


def test_same_seed_same_scenario(scenarios):
    for seed in (0, 17, 59):
        again = random_scenario(seed)
        assert again == scenarios[seed]
        np.testing.assert_array_equal(again.robots, scenarios[seed].robots)


def test_different_seeds_different_scenarios(scenarios):
    robots = {scenario.robots.tobytes() for scenario in scenarios.values()}
    goals = {scenario.goals.tobytes() for scenario in scenarios.values()}
    assert len(robots) == len(goals) == len(scenarios)


def test_defaults_cover_the_documented_ranges(scenarios):
    counts = {scenario.n for scenario in scenarios.values()}
    obstacle_counts = {len(scenario.obstacles) for scenario in scenarios.values()}
    assert counts == {3, 4, 5, 6}
    assert obstacle_counts == {1, 2, 3, 4}
    kinds = {type(o) for scenario in scenarios.values() for o in scenario.obstacles}
    assert kinds == {Circle, Box}


@pytest.mark.parametrize("seed", SEEDS)
def test_every_draw_is_valid_and_passable(scenarios, seed):
    scenario = scenarios[seed]
    assert scenario.name == f"random-{seed}" and scenario.seed == seed
    assert not scenario.payload_mounted
    # Valid: rebuilding it runs the whole validation again.
    assert Scenario(**{key: getattr(scenario, key) for key in scenario.to_dict()}) == scenario
    assert overlapping_footprints(scenario.robots, RobotSpec()) == []
    first, second = np.flatnonzero(scenario.heading_weights)
    assert scenario.heading_weights[first] == scenario.heading_weights[second] == 0.5
    assert second - first in (1, scenario.n - 1)  # two adjacent robots
    q = scenario.shape
    radius = float(np.linalg.norm(q - q.mean(axis=0), axis=1).max())
    assert 0.9 <= radius <= 2.0 * 1.1 + 0.1
    start = offset_points(scenario.robots, scenario.params.offset_length).mean(axis=0)
    assert np.hypot(*start) < 0.5 * math.sqrt(2) + 0.2
    ((gx, gy, _),) = scenario.goals
    assert 6.0 <= math.hypot(gx - start[0], gy - start[1]) <= 15.0
    # The documented corridor: 2 * max(R + 0.8 m, √2 (R + 0.3 m)) + 0.5 m wide.
    half_width = max(radius + 0.8, math.sqrt(2) * (radius + 0.3)) + 0.25
    assert ObstacleMap(scenario.obstacles).near_segment(start, (gx, gy), half_width) == []


def test_counts_and_ranges_can_be_chosen():
    scenario = random_scenario(5, n_robots=8, n_obstacles=0, goal_distance=(20.0, 20.0))
    assert scenario.n == 8 and scenario.obstacles == ()
    start = offset_points(scenario.robots, 0.2).mean(axis=0)
    assert np.hypot(*(scenario.goals[0, :2] - start)) == pytest.approx(20.0)
    many = random_scenario(5, n_obstacles=12, corridor_margin=1.0)
    assert len(many.obstacles) == 12
    small = random_scenario(2, n_robots=3, team_radius=(1.2, 1.2), perturbation=0.0)
    q = small.shape
    assert np.linalg.norm(q - q.mean(axis=0), axis=1).max() < 1.2 * 1.1 + 0.2


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"seed": -1}, r"seed must be an integer >= 0"),
        ({"seed": 0, "n_robots": 2}, r"n_robots must be an integer >= 3"),
        ({"seed": 0, "n_obstacles": -1}, r"n_obstacles must be an integer >= 0"),
        ({"seed": 0, "team_radius": (2.0, 1.0)}, r"team_radius must satisfy 0 < low <= high"),
        ({"seed": 0, "goal_distance": 5.0}, r"goal_distance must be a pair"),
        ({"seed": 0, "perturbation": -0.1}, r"perturbation must be finite and >= 0 \[m\]"),
    ],
)
def test_bad_arguments(kwargs, message):
    with pytest.raises(ValueError, match=message):
        random_scenario(**kwargs)
