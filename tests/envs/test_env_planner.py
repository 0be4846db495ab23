"""The ``planner`` keyword: the episodes track the planner's waypoints before each goal."""

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from hqp_env import transport_v0
from hqp_env.envs import TransportEnv
from hqp_env.planning import plan_waypoints
from hqp_env.scenarios import builtin_scenario
from hqp_env.sim.simulation import TransportSimulation
from hqp_env.world.obstacles import Box


def hqp_episode(env):
    """Step a = 0 (the HQP alone) to the end; the last step's flags and info."""
    env.reset(seed=0)
    zero = np.zeros(env.action_space.shape, np.float32)
    while True:
        _, _, terminated, truncated, info = env.step(zero)
        if terminated or truncated:
            return terminated, truncated, info


def walled_off_sim1():
    """sim1 with its goal moved to (9, 3) m, inside a closed square of walls 3 m around it."""
    x, y = 9.0, 3.0
    walls = (
        Box((x, y + 3.0), (6.4, 0.4)),
        Box((x, y - 3.0), (6.4, 0.4)),
        Box((x - 3.0, y), (0.4, 6.4)),
        Box((x + 3.0, y), (0.4, 6.4)),
    )
    return builtin_scenario("sim1").with_changes(goals=((x, y, 0.0),), obstacles=walls)


def test_u_trap_reaches_its_goal_with_the_planner_and_is_truncated_without():
    # The reactive HQP stops in front of the U (the paper's limitation); the planner's
    # waypoints lead the team around it, with zero residuals.
    terminated, truncated, info = hqp_episode(TransportEnv("u_trap", planner=True))
    assert terminated and not truncated
    assert info["is_success"] and info["goals_reached"] == 1
    assert not info["collided"] and not info["formation_breach"]
    terminated, truncated, info = hqp_episode(TransportEnv("u_trap"))
    assert truncated and not terminated
    assert not info["is_success"] and info["goals_reached"] == 0


def test_the_episode_is_the_simulation_with_the_planners_waypoints():
    # As ``baselines.evaluate --planner on``: plan_waypoints of the episode's scenario.
    env = TransportEnv("u_trap", planner=True)
    env.reset(seed=3)
    scenario = env.core.simulation.scenario
    waypoints = plan_waypoints(scenario)
    noise = np.random.default_rng(int(np.random.default_rng(3).integers(2**63 - 1)))
    same = TransportSimulation(scenario, dt=0.05, rng=noise, waypoints=waypoints)
    assert len(env.core.simulation.targets) == len(same.targets) == len(waypoints[0]) + 1
    zero = np.zeros(env.action_space.shape)
    for _ in range(200):
        env.step(zero)
        np.testing.assert_array_equal(
            env.core.simulation.world.readout.poses, same.advance().readout.poses
        )
    assert env.core.simulation.target is not env.core.simulation.targets[0]


def test_the_goal_block_observes_the_first_waypoint_at_reset():
    env = TransportEnv("u_trap", planner=True)
    env.reset(seed=0)
    target = env.core.simulation.target
    first = plan_waypoints(env.core.simulation.scenario)[0][0]
    assert not target.is_goal
    np.testing.assert_array_equal(target.pose[:2], first)
    goal_block = env.core.features().goal
    without = TransportEnv("u_trap")
    without.reset(seed=0)
    assert not np.array_equal(goal_block, without.core.features().goal)


def test_the_planner_gives_identical_rollouts_for_the_same_seed(rollout, assert_same_rollouts):
    first = rollout(gym.make("hqp_env/Transport-v0", scenario="u_trap", planner=True), 60, 7, 3)
    second = rollout(gym.make("hqp_env/Transport-v0", scenario="u_trap", planner=True), 60, 7, 3)
    assert len(first) > 20
    assert_same_rollouts(first, second)


def test_random_scenarios_are_planned_per_reset(rollout, assert_same_rollouts):
    env = TransportEnv("random", n_robots=4, planner=True)
    env.reset(seed=5)
    for _ in range(3):
        simulation = env.core.simulation
        planned = plan_waypoints(simulation.scenario)
        assert len(simulation.targets) == sum(len(legs) for legs in planned) + len(planned)
        env.reset()
    again = TransportEnv("random", n_robots=4, planner=True)
    assert_same_rollouts(rollout(env, 20, 4, 5), rollout(again, 20, 4, 5))


def test_a_walled_off_goal_is_a_clear_error_naming_the_scenario_and_goal():
    with pytest.raises(ValueError, match=r"planner keyword: sim1 leg 0 \(to goals\[0\]\): no path"):
        TransportEnv(walled_off_sim1(), planner=True)
    TransportEnv(walled_off_sim1())  # without the planner the scenario is valid


def test_check_env_passes_with_the_planner():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(TransportEnv("u_trap", planner=True), skip_render_check=True)


def test_parallel_env_tracks_the_planners_waypoints():
    team = transport_v0.parallel_env(scenario="u_trap", planner=True)
    team.reset(seed=0)
    zero = dict.fromkeys(team.possible_agents, np.zeros(2, np.float32))
    while team.agents:
        _, _, terminations, truncations, infos = team.step(zero)
    assert terminations["robot_0"] and not truncations["robot_0"]
    assert infos["robot_0"]["is_success"]
