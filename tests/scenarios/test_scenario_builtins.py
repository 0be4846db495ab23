"""The built-in scenarios: valid, faithful to the paper, and passable (or trapping) as stated."""

import itertools
import math

import numpy as np
import pytest

from hqp_env.common.params import ControllerParams
from hqp_env.common.unicycle import offset_points
from hqp_env.control.tasks import FormationTask, NavigationTask
from hqp_env.scenarios import BUILTIN_NAMES, Scenario, builtin_scenario
from hqp_env.scenarios.geometry import ObstacleMap, passing_clearance
from hqp_env.world import Box, Circle, Compound, World
from hqp_env.world.layers import Layer

SQUARE = np.array([[1.0, 1.0], [1.0, -1.0], [-1.0, -1.0], [-1.0, 1.0]])
PASSABLE = ("sim1", "sim2", "experiment")


def _start_pose(scenario: Scenario) -> np.ndarray:
    points = offset_points(scenario.robots, scenario.params.offset_length)
    return NavigationTask(scenario.heading_weights, scenario.shape).formation_pose(points)


def _team_radius(scenario: Scenario) -> float:
    q = scenario.shape
    return float(np.linalg.norm(q - q.mean(axis=0), axis=1).max())


def _legs(scenario: Scenario) -> list[tuple[np.ndarray, np.ndarray]]:
    stops = [_start_pose(scenario)[:2], *scenario.goals[:, :2]]
    return list(itertools.pairwise(stops))


@pytest.mark.parametrize("name", BUILTIN_NAMES)
def test_every_builtin_loads_and_validates(name):
    scenario = builtin_scenario(name)
    assert isinstance(scenario, Scenario)
    assert scenario.name == name
    # Building it again from its own fields runs the whole validation again.
    assert Scenario(**{key: getattr(scenario, key) for key in scenario.to_dict()}) == scenario


def test_unknown_builtin_lists_the_names():
    with pytest.raises(
        ValueError, match=r"unknown built-in scenario 'sim3'; built-ins: sim1, sim2"
    ):
        builtin_scenario("sim3")


def test_sim1_is_the_papers_first_simulation():
    scenario = builtin_scenario("sim1")
    l = ControllerParams().offset_length
    np.testing.assert_array_equal(scenario.shape, SQUARE)
    np.testing.assert_array_equal(scenario.heading_weights, [0.5, 0.5, 0.0, 0.0])
    np.testing.assert_allclose(scenario.robots[:, :2], SQUARE - [l, 0.0], atol=1e-12)
    np.testing.assert_array_equal(scenario.robots[:, 2], 0.0)
    np.testing.assert_allclose(_start_pose(scenario), [0.0, 0.0, 0.0], atol=1e-12)
    np.testing.assert_array_equal(scenario.goals, [[5.0, 3.0, 0.0]])
    assert scenario.payload_mounted and scenario.obstacles == ()


def test_sim2_is_the_pentagon_of_fig_9_with_three_obstacles():
    scenario = builtin_scenario("sim2")
    q = scenario.shape
    assert scenario.n == 6 and not scenario.payload_mounted
    np.testing.assert_allclose(q[5], [0.0, 0.0], atol=1e-9)  # one robot at the centre
    np.testing.assert_allclose(np.linalg.norm(q[:5], axis=1), 1.5, atol=1e-5)
    sides = np.linalg.norm(q[:5] - np.roll(q[:5], -1, axis=0), axis=1)
    np.testing.assert_allclose(sides, 2 * 1.5 * math.sin(math.pi / 5), atol=1e-5)
    # The weighted robots are the two front vertices: the shape's heading is +x.
    assert set(np.flatnonzero(scenario.heading_weights)) == {0, 1}
    assert NavigationTask(scenario.heading_weights, q).reference_heading == pytest.approx(0.0)
    # Perturbed start: every offset point 0.1-0.3 m from its place in the shape at (0, 0, 0).
    moved = np.linalg.norm(offset_points(scenario.robots, 0.2) - q, axis=1)
    assert np.all((moved > 0.1) & (moved < 0.3))
    (goal,) = scenario.goals
    assert goal[2] == pytest.approx(-math.pi / 2)
    assert np.hypot(*(goal[:2] - _start_pose(scenario)[:2])) == pytest.approx(12.0, abs=0.1)
    round_one, square, rotated = scenario.obstacles
    assert isinstance(round_one, Circle)
    assert isinstance(square, Box) and square.size[0] == square.size[1] and square.angle == 0.0
    assert isinstance(rotated, Box) and rotated.size[0] == rotated.size[1]
    assert rotated.angle == pytest.approx(math.pi / 4)


def test_experiment_is_the_papers_experiment():
    scenario = builtin_scenario("experiment")
    np.testing.assert_array_equal(scenario.shape, SQUARE)
    assert scenario.payload.mass == 20.0 and not scenario.payload_mounted
    assert scenario.noise.position_std == 0.034
    np.testing.assert_allclose(_start_pose(scenario), [2.5, -2.0, 0.0], atol=0.05)
    assert not np.allclose(offset_points(scenario.robots, 0.2), SQUARE + np.array([2.5, -2.0]))
    np.testing.assert_allclose(scenario.goals, [[12.0, -4.0, math.pi / 2], [2.5, -2.0, 0.0]])
    assert len(scenario.obstacles) == 2
    assert all(isinstance(o, Circle) and 0.3 <= o.radius <= 0.5 for o in scenario.obstacles)


def test_experiment_switch_thresholds_suit_its_noise():
    """With the noise, a perfect square must reach the S2 switch and stay above the S1 one."""
    scenario = builtin_scenario("experiment")
    formation = FormationTask(scenario.shape)
    rng = np.random.default_rng(1)
    sigma = scenario.noise.position_std
    errors = [
        np.linalg.norm(formation.evaluate(SQUARE + rng.normal(0.0, sigma, (4, 2)))[1])
        for _ in range(4000)
    ]
    params = scenario.params
    assert np.mean(np.less(errors, params.carry_threshold)) > 0.5
    assert max(errors) < params.reform_threshold


@pytest.mark.parametrize("name", PASSABLE)
def test_straight_path_keeps_a_corridor_for_the_team_and_payload(name):
    """Every leg's straight centroid segment keeps what the team and its plate need."""
    scenario = builtin_scenario(name)
    obstacles = ObstacleMap(scenario.obstacles)
    radius = _team_radius(scenario)
    clearance = passing_clearance(scenario.shape, scenario.payload.margin, 0.8)
    assert clearance == max(radius + 0.8, math.sqrt(2) * (radius + scenario.payload.margin))
    for start, end in _legs(scenario):
        assert obstacles.near_segment(start, end, clearance) == []


def test_passing_clearance_covers_the_payload_plate():
    """The plate, whatever its yaw (the robots' mean heading), stays within the clearance."""
    scenario = builtin_scenario("sim2")
    clearance = passing_clearance(scenario.shape, scenario.payload.margin, 0.8)
    points = scenario.shape  # centred at (0, 0)
    reaches = []
    for heading in np.linspace(-math.pi, math.pi, 25):
        centres = points - 0.2 * np.array([math.cos(heading), math.sin(heading)])
        poses = np.column_stack((centres, np.full(6, heading)))
        world = World(poses, payload=scenario.payload, payload_mounted=True)
        (plate,) = [s for s in world.space.shapes if s.collision_type == Layer.PAYLOAD]
        corners = [plate.body.local_to_world(v) for v in plate.get_vertices()]
        reaches.append(max(math.hypot(*corner) for corner in corners))
    # The plate reaches past R + 0.8 m (so the robots' clearance alone would not do), never
    # past the passing clearance.
    assert _team_radius(scenario) + 0.8 < max(reaches) <= clearance


@pytest.mark.parametrize("name", ["sim2", "experiment"])
def test_obstacles_are_on_the_way(name):
    """Each obstacle comes within the sensing range of the centroid's straight path."""
    scenario = builtin_scenario(name)
    obstacles = ObstacleMap(scenario.obstacles)
    sensed = set()
    for start, end in _legs(scenario):
        sensed.update(obstacles.near_segment(start, end, scenario.sensor_range))
    assert sensed == set(range(len(scenario.obstacles)))


def test_u_trap_blocks_the_straight_path_with_its_opening_towards_the_team():
    scenario = builtin_scenario("u_trap")
    assert scenario.payload_mounted
    (u,) = scenario.obstacles
    assert isinstance(u, Compound) and len(u.parts) == 3
    ((start, goal),) = _legs(scenario)
    assert ObstacleMap(scenario.obstacles).near_segment(start, goal, 0.0) == [0]
    corners = np.vstack([part.vertices() for part in u.parts])
    # The goal lies behind the U, the start in front of its opening.
    assert goal[0] > corners[:, 0].max() and start[0] < corners[:, 0].min()
    base, *arms = u.parts
    assert base.center[0] > max(arm.center[0] for arm in arms)  # base on the goal's side
    # The opening lets the whole team (radius + 0.8 m each side) in, so it is a trap rather
    # than a wall it would slide along.
    inner = abs(arms[0].center[1] - arms[1].center[1]) - arms[0].size[1]
    assert inner > 2 * (_team_radius(scenario) + 0.8)
