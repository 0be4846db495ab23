"""The observation: formation frame, order-1 units, obstacle slots, goal and stage."""

import math

import numpy as np
import pytest

from hqp_env import transport_v0
from hqp_env.envs import TransportEnv
from hqp_env.envs.actions import largest_speeds
from hqp_env.envs.observation import OBSERVATION_LIMIT
from hqp_env.envs.reward import ERROR_SCALE, FORCE_SCALE
from hqp_env.scenarios import Scenario, builtin_scenario
from hqp_env.world import Box, Circle

N = 4
ROBOT = 13  # columns per robot in the centralised observation


def moved(scenario: Scenario, angle: float, shift) -> Scenario:
    """The same scenario turned by ``angle`` about the origin, then shifted."""
    c, s = math.cos(angle), math.sin(angle)
    rotation = np.array([[c, -s], [s, c]])

    def place(xy):
        return tuple(rotation @ np.asarray(xy) + shift)

    def pose(row):
        return [*place(row[:2]), row[2] + angle]

    obstacles = []
    for obstacle in scenario.obstacles:
        if isinstance(obstacle, Circle):
            obstacles.append(Circle(place(obstacle.center), obstacle.radius))
        else:
            obstacles.append(Box(place(obstacle.center), obstacle.size, obstacle.angle + angle))
    return scenario.with_changes(
        robots=[pose(row) for row in scenario.robots],
        goals=[pose(row) for row in scenario.goals],
        obstacles=tuple(obstacles),
    )


def with_obstacle_ahead() -> Scenario:
    """sim1 with a circle 2 m ahead of the team, in the middle of its path."""
    return builtin_scenario("sim1").with_changes(obstacles=(Circle((2.0, 0.3), 0.4),))


@pytest.mark.parametrize("start", ["carrying", "mission"])
def test_observations_do_not_depend_on_where_the_team_is_or_heads(start):
    scenario = builtin_scenario("sim2")
    first = TransportEnv(scenario, start=start)
    second = TransportEnv(moved(scenario, 2.1, (-7.0, 4.0)), start=start)
    obs_a, _ = first.reset(seed=0)
    obs_b, _ = second.reset(seed=0)
    np.testing.assert_allclose(obs_a, obs_b, atol=1e-5)
    for _ in range(20):
        obs_a = first.step(np.zeros(12))[0]
        obs_b = second.step(np.zeros(12))[0]
    np.testing.assert_allclose(obs_a, obs_b, atol=1e-4)
    assert np.abs(obs_a).max() > 0.05  # the team moves: the test compares something


def test_carrying_start_observes_the_exact_shape_and_the_goal():
    env = TransportEnv("sim1")  # the goal is 5.83 m away at ψ = 0
    observation, info = env.reset(seed=0)
    robots = observation[: N * ROBOT].reshape(N, ROBOT)
    np.testing.assert_allclose(robots[:, 0:2], 0.0, atol=1e-6)  # in the desired shape
    np.testing.assert_allclose(robots[:, 2:4], [[1.0, 0.0]] * N, atol=1e-6)  # along it
    np.testing.assert_allclose(robots[:, 4:7], 0.0, atol=1e-6)  # at rest
    assert robots[:, 7].min() > 0.1  # the HQP drives forward, towards the goal
    goal = observation[N * ROBOT + 9 : N * ROBOT + 13]
    np.testing.assert_allclose(goal, [0.5, 0.3, 1.0, 0.0], atol=1e-5)  # (5, 3) m in 10 m units
    assert observation[-1] == 1.0 and info["stage"] == "S2"
    assert observation.dtype == np.float32


def test_mission_start_is_in_s1_without_pin_forces():
    env = TransportEnv("sim2", start="mission")
    observation, info = env.reset(seed=0)
    robots = observation[: 6 * ROBOT].reshape(6, ROBOT)
    assert info["stage"] == "S1" and observation[-1] == 0.0
    assert np.abs(robots[:, 0:2]).max() > 0.5  # the robots are off their places
    np.testing.assert_array_equal(robots[:, 9], 0.0)


def test_an_obstacle_ahead_fills_the_nearest_slot_in_the_formation_frame():
    env = TransportEnv(with_obstacle_ahead(), obstacle_slots=2)
    observation, _ = env.reset(seed=0)
    team = observation[N * ROBOT : N * ROBOT + 6].reshape(2, 3)
    distance = math.hypot(2.0, 0.3) - 0.4  # from the centroid, at the origin, to the edge
    proximity = 1.0 - distance / env.core.simulation.scenario.sensor_range
    direction = np.array([2.0, 0.3]) / np.hypot(2.0, 0.3)
    np.testing.assert_allclose(team[0], [*(proximity * direction), proximity], atol=1e-3)
    np.testing.assert_array_equal(team[1], 0.0)  # one obstacle: the second slot is empty
    robots = observation[: N * ROBOT].reshape(N, ROBOT)
    front = robots[[0, 1], 12]  # robots 0 and 1 lead (heading weights)
    back = robots[[2, 3], 12]
    assert front.min() > back.max() >= 0.0  # the leading robots are nearer


def test_observations_stay_in_their_bounds_even_far_from_the_goal():
    scenario = builtin_scenario("sim1").with_changes(goals=[[400.0, 0.0, 0.0]])
    env = TransportEnv(scenario, action_mode="direct")
    observation, _ = env.reset(seed=0)
    assert env.observation_space.contains(observation)
    assert observation[N * ROBOT + 9] == OBSERVATION_LIMIT  # 40 units away: clipped to 10


def test_local_observations_see_the_others_relative_to_themselves():
    env = transport_v0.parallel_env(scenario="sim1", obstacle_slots=1)
    observations, _ = env.reset(seed=0)
    own, slots, others = 10, 3, 4 * (N - 1)
    first = observations["robot_0"]
    neighbours = first[own + slots : own + slots + others].reshape(N - 1, 4)
    # sim1's square, robots 0..3 at (1, 1), (1, -1), (-1, -1), (-1, 1): offsets in 2 m units.
    np.testing.assert_allclose(neighbours[:, :2], [[0, -1], [-1, -1], [-1, 0]], atol=1e-6)
    np.testing.assert_allclose(neighbours[:, 2:], 0.0, atol=1e-6)
    state = env.state()
    for index, agent in enumerate(env.agents):
        np.testing.assert_array_equal(observations[agent][:10], state[13 * index : 13 * index + 10])
        np.testing.assert_array_equal(observations[agent][-5:], state[-5:])


def test_the_features_are_views_of_one_vector_the_observation_is_gathered_from():
    env = TransportEnv(with_obstacle_ahead(), obstacle_slots=2)
    env.reset(seed=0)
    for _ in range(5):
        observation = env.step(np.zeros(2 * N))[0]
    features = env.core.features()
    parts = (features.robots, features.robot_slots, features.team_slots, features.goal)
    assert all(np.shares_memory(part, features.values) for part in parts)
    flat = [part.ravel() for part in parts]
    np.testing.assert_array_equal(features.values, np.concatenate([*flat, [features.stage]]))
    assert features.robot_slots[:, 0, 2].max() > 0.0  # the obstacle is in the robots' slots
    # The layout of hqp_env.envs.layouts, assembled by hand.
    rows = np.hstack((features.robots, features.robot_slots[:, 0]))
    expected = [rows.ravel(), features.team_slots.ravel(), features.goal, [features.stage]]
    bounded = np.clip(np.concatenate(expected), -OBSERVATION_LIMIT, OBSERVATION_LIMIT)
    np.testing.assert_array_equal(observation, bounded.astype(np.float32))


def reference_features(core, slots: int) -> np.ndarray:
    """The feature vector from the module doc's definitions, in numpy (an independent twin)."""
    simulation = core.simulation
    scenario, readout = simulation.scenario, simulation.world.readout
    points = simulation.true_points()
    x_c, y_c, psi = simulation.navigation.formation_pose(points)
    rotation_t = np.array([[math.cos(psi), math.sin(psi)], [-math.sin(psi), math.cos(psi)]])
    v_max, w_max = largest_speeds(scenario.params)
    desired = scenario.shape - scenario.shape.mean(axis=0)
    in_frame = (points - (x_c, y_c)) @ rotation_t.T
    relative = readout.poses[:, 2] - simulation.navigation.reference_heading - psi
    table = np.column_stack((
        (in_frame - desired) / ERROR_SCALE,
        np.cos(relative), np.sin(relative),
        readout.velocities[:, :2] @ rotation_t.T / v_max,
        readout.velocities[:, 2] / w_max,
        core.output.commands / (v_max, w_max),
        (readout.pin_forces if readout.pin_forces is not None else np.zeros(N)) / FORCE_SCALE,
    ))  # fmt: skip
    slot_table = np.zeros((N + 1, slots, 3))
    readings = simulation.true_readings()
    for proximity, owners in ((readings.individual, readings.individual.owners),
                              (readings.team, [N] * len(readings.team))):  # fmt: skip
        for query in range(N + 1):
            mine = [k for k in range(len(proximity)) if owners[k] == query]
            mine.sort(key=lambda k: proximity.distances[k])
            for rank, k in enumerate(mine[:slots]):
                nearness = 1.0 - proximity.distances[k] / scenario.sensor_range
                towards = rotation_t @ -proximity.normals[k] * nearness
                slot_table[query, rank] = (*towards, nearness)
    x, y, goal_psi = simulation.target.pose
    goal = (*(rotation_t @ (x - x_c, y - y_c) / 10.0), math.cos(goal_psi - psi),
            math.sin(goal_psi - psi))  # fmt: skip
    stage = 1.0 if simulation.controller.stage.value == "S2" else 0.0
    return np.concatenate((table.ravel(), slot_table.ravel(), goal, [stage]))


def test_the_features_are_the_documented_formulas_near_obstacles():
    env = TransportEnv(with_obstacle_ahead(), obstacle_slots=2, disturbances="disturbed")
    env.reset(seed=3)
    rng = np.random.default_rng(0)
    checked = 0
    for _ in range(60):
        core = env.core
        readings = core.simulation.true_readings()
        if len(readings.individual):
            np.testing.assert_allclose(
                core.features().values, reference_features(core, 2), rtol=0, atol=1e-12
            )
            checked += 1
        env.step(rng.uniform(-0.3, 0.3, 2 * N).astype(np.float32))
    assert checked > 10
