"""Same seed, same rollout: for every registered id and action mode, and in subprocesses."""

import pickle

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.vec_env import SubprocVecEnv

from hqp_env import transport_v0
from hqp_env.envs import ENV_IDS, TransportEnv
from hqp_env.sim.simulation import TransportSimulation

MODES = ("residual", "gain_residual", "direct", "safe_residual")


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("env_id", sorted(ENV_IDS))
def test_two_envs_with_the_same_seed_give_identical_rollouts(
    env_id, mode, rollout, assert_same_rollouts
):
    first = rollout(gym.make(env_id, action_mode=mode), 40, seed=7, action_seed=3)
    second = rollout(gym.make(env_id, action_mode=mode), 40, seed=7, action_seed=3)
    assert len(first) > 20  # random direct actions in S1 may end it early (formation breach)
    assert_same_rollouts(first, second)


def test_a_different_seed_gives_different_noise(rollout):
    # experiment has 0.034 m of localisation noise: the seed changes the HQP's commands.
    first = rollout(gym.make("hqp_env/Transport-v0"), 10, seed=1, action_seed=0, scale=0.0)
    second = rollout(gym.make("hqp_env/Transport-v0"), 10, seed=2, action_seed=0, scale=0.0)
    assert not np.array_equal(first[-1][0], second[-1][0])


def test_the_noise_comes_from_the_env_seed_not_the_scenario_seed():
    env = TransportEnv("experiment", start="mission")
    env.reset(seed=5)
    scenario = env.core.simulation.scenario
    noise = np.random.default_rng(int(np.random.default_rng(5).integers(2**63 - 1)))
    same = TransportSimulation(scenario, dt=0.05, rng=noise)
    own_seed = TransportSimulation(scenario, dt=0.05)  # what run_mission(scenario) uses
    zero = np.zeros(env.action_space.shape)
    gaps = []
    for _ in range(30):
        env.step(zero)
        np.testing.assert_array_equal(
            env.core.simulation.world.readout.poses, same.advance().readout.poses
        )
        gaps.append(np.abs(own_seed.advance().readout.poses - same.world.readout.poses).max())
    assert max(gaps) > 1e-6


def test_random_scenarios_are_redrawn_per_reset_and_reproducible(rollout, assert_same_rollouts):
    env = TransportEnv("random", n_robots=5)
    env.reset(seed=11)
    names = [env.core.simulation.scenario.name]
    for _ in range(2):
        env.reset()
        names.append(env.core.simulation.scenario.name)
    assert len(set(names)) == 3
    assert {env.core.simulation.scenario.n} == {5}
    again = TransportEnv("random", n_robots=5)
    again.reset(seed=11)
    assert again.core.simulation.scenario.name == names[0]
    assert_same_rollouts(rollout(env, 20, 4, 5), rollout(again, 20, 4, 5))


def test_parallel_env_rollouts_are_deterministic_over_many_steps():
    def run():
        env = transport_v0.parallel_env(scenario="sim2", action_mode="safe_residual")
        observations, _ = env.reset(seed=5)
        rng = np.random.default_rng(9)
        rows = [observations]
        for _ in range(60):
            actions = {agent: rng.uniform(-1, 1, 2) for agent in env.agents}
            step = env.step(actions)
            rows.append(step)
            if not env.agents:
                break
        return rows

    first, second = run(), run()
    assert len(first) == 61
    for a, b in zip(first, second, strict=True):
        a, b = (a,) if isinstance(a, dict) else a, (b,) if isinstance(b, dict) else b
        for part_a, part_b in zip(a, b, strict=True):
            assert part_a.keys() == part_b.keys()
            for key in part_a:
                if isinstance(part_a[key], np.ndarray):
                    np.testing.assert_array_equal(part_a[key], part_b[key])
                else:
                    assert part_a[key] == part_b[key]


def test_the_env_pickles_into_an_equivalent_env(rollout, assert_same_rollouts):
    env = TransportEnv("sim2", action_mode="direct", formation_limit=0.4)
    clone = pickle.loads(pickle.dumps(env))
    assert clone.core.episode == env.core.episode
    assert_same_rollouts(rollout(env, 15, 2, 2), rollout(clone, 15, 2, 2))
    parallel = transport_v0.parallel_env(scenario="sim2")
    assert pickle.loads(pickle.dumps(parallel)).possible_agents == parallel.possible_agents


def make_env():
    return gym.make("hqp_env/Transport-v0", scenario="sim1", action_mode="safe_residual")


def test_runs_under_subproc_vec_env_as_in_one_process():
    vec = SubprocVecEnv([make_env, make_env])
    try:
        vec.seed(3)
        observations = vec.reset()
        actions = np.zeros((2, 8), dtype=np.float32)
        for _ in range(10):
            observations, _, dones, infos = vec.step(actions)
        assert observations.shape == (2, 13 * 4 + 14) and np.isfinite(observations).all()
        assert not dones.any() and all(info["stage"] == "S2" for info in infos)
    finally:
        vec.close()
    local = make_env()
    local.reset(seed=3)
    for _ in range(10):
        observation = local.step(actions[0])[0]
    np.testing.assert_array_equal(observations[0], observation)
