"""Random scenarios and random actions: no exception, no NaN, observations in bounds."""

import numpy as np
import pytest

from hqp_env import transport_v0
from hqp_env.envs import TransportEnv

EPISODES = 6
STEPS = 200  # per episode: at most 6 x 200 x 3 modes = 3600 Gymnasium steps
SEEDS = {"residual": 1, "direct": 2, "safe_residual": 3}


@pytest.mark.parametrize("mode", ["residual", "direct", "safe_residual"])
def test_random_scenarios_and_actions_never_fail_or_give_nan(mode):
    start = "mission" if mode == "direct" else "carrying"
    env = TransportEnv(
        "random",
        action_mode=mode,
        n_robots=4 if mode != "direct" else 5,
        start=start,
        terminate_on_collision=False,
        formation_limit=5.0,  # let random direct actions pull the team apart for long
    )
    env.reset(seed=SEEDS[mode])
    rng = np.random.default_rng(0)
    steps = 0
    for _ in range(EPISODES):
        for _ in range(STEPS):
            action = rng.uniform(-1.5, 1.5, env.action_space.shape)  # beyond the box too
            observation, reward, terminated, truncated, info = env.step(action)
            steps += 1
            assert env.observation_space.contains(observation)
            assert np.isfinite(reward) and np.isfinite(info["formation_error"])
            if terminated or truncated:
                break
        env.reset()
    assert steps > EPISODES * STEPS / 2


def test_random_parallel_env_steps_never_fail_or_give_nan():
    env = transport_v0.parallel_env(scenario="random", action_mode="safe_residual", n_robots=6)
    env.reset(seed=1)
    rng = np.random.default_rng(1)
    for _ in range(300):
        if not env.agents:
            env.reset()
        observations, rewards, *_ = env.step({agent: rng.uniform(-1, 1, 2) for agent in env.agents})
        for agent, observation in observations.items():
            assert env.observation_space(agent).contains(observation)
        assert all(np.isfinite(reward) for reward in rewards.values())
