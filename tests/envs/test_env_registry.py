"""Every id is in Gymnasium's registry and in PettingZoo's, with the same keywords."""

import gymnasium as gym
import numpy as np
import pettingzoo
import pytest

import hqp_env  # noqa: F401 (registers the ids)
from hqp_env.envs import ENV_IDS, TransportParallelEnv


@pytest.mark.parametrize("env_id", sorted(ENV_IDS))
def test_every_id_is_in_both_pettingzoo_registries_with_the_gymnasium_keywords(env_id):
    assert gym.spec(env_id).kwargs == ENV_IDS[env_id]
    for kind in ("parallel", "aec"):
        assert pettingzoo.spec(kind, env_id).kwargs == ENV_IDS[env_id]


def test_pettingzoo_make_parallel_builds_the_parallel_env_with_keywords():
    env = pettingzoo.make("parallel", "hqp_env/Transport-v0", scenario="sim2")
    assert isinstance(env, TransportParallelEnv)
    assert env.possible_agents == [f"robot_{i}" for i in range(6)]  # sim2's six robots
    env.reset(seed=0)
    actions = {agent: np.zeros(2, np.float32) for agent in env.agents}
    _, rewards, *_ = env.step(actions)
    assert set(rewards) == set(env.possible_agents)


def test_pettingzoo_make_aec_builds_the_aec_form_of_a_registered_variant():
    env = pettingzoo.make("aec", "hqp_env/TransportMiscalibrated-v0", time_limit=1.0)
    env.reset(seed=0)
    assert env.agents == [f"robot_{i}" for i in range(4)]
    plant = env.unwrapped.core.simulation.scenario.disturbances
    assert plant.wheel_radius_ratio == (1.10, 0.90, 1.05, 0.95)
    for _ in env.agent_iter(max_iter=8):
        *_, terminated, truncated, _ = env.last()
        env.step(None if terminated or truncated else np.zeros(2, np.float32))
