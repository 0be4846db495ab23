"""The shipped API checkers accept the environments, without a single warning."""

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import hqp_env
from hqp_env import transport_v0
from hqp_env.envs import ENV_IDS, TransportEnv

with warnings.catch_warnings():
    # pettingzoo.test imports PettingZoo's own classic envs through a deprecated path.
    warnings.simplefilter("ignore", DeprecationWarning)
    from pettingzoo.test import api_test, parallel_api_test

MODES = ("residual", "gain_residual", "direct", "safe_residual")


@pytest.mark.parametrize("mode", MODES)
def test_gymnasium_check_env_passes_without_warnings(mode):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(TransportEnv("sim2", action_mode=mode), skip_render_check=True)


@pytest.mark.parametrize("env_id", sorted(ENV_IDS))
def test_passive_checker_of_gym_make_raises_no_warning(env_id):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env = gym.make(env_id)  # wrapped in gymnasium's PassiveEnvChecker
        observation, _ = env.reset(seed=1)
        assert env.observation_space.contains(observation)
        for _ in range(5):
            observation, reward, *_ = env.step(env.action_space.sample())
            assert env.observation_space.contains(observation)
            assert isinstance(reward, float)
        env.close()


def test_stable_baselines3_check_env_passes_without_warnings():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3_check_env(TransportEnv("experiment", action_mode="residual"), warn=True)


def test_pettingzoo_parallel_api_test_passes():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        parallel_api_test(transport_v0.parallel_env(scenario="sim2"), num_cycles=30)


def test_pettingzoo_aec_api_test_passes():
    api_test(transport_v0.env(scenario="experiment"), num_cycles=20)


def test_import_registers_every_id_and_exports_transport_v0():
    assert set(ENV_IDS) <= set(gym.registry)
    assert hqp_env.transport_v0 is transport_v0
    env = gym.make("hqp_env/TransportMission-v0", scenario="sim2")
    assert env.unwrapped.core.episode.start == "mission"


def test_spaces_have_the_documented_sizes():
    env = TransportEnv("sim2", obstacle_slots=2)  # 6 robots
    assert env.action_space.shape == (12,)
    assert env.observation_space.shape == (13 * 6 + 3 * 2 + 5,)
    parallel = transport_v0.parallel_env(scenario="sim2", obstacle_slots=2)
    assert parallel.possible_agents == [f"robot_{i}" for i in range(6)]
    assert parallel.observation_space("robot_3").shape == (10 + 3 * 2 + 4 * 5 + 5,)
    assert parallel.action_space("robot_0").shape == (2,)
    assert parallel.state_space.shape == env.observation_space.shape
    assert np.all(env.action_space.low == -1) and np.all(env.action_space.high == 1)
