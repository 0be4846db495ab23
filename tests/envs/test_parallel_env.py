"""The PettingZoo environment is the Gymnasium one seen robot by robot."""

import numpy as np
import pytest

from hqp_env import transport_v0
from hqp_env.envs import TransportEnv


@pytest.mark.parametrize("mode", ["residual", "direct", "safe_residual"])
def test_parallel_env_follows_the_gymnasium_env_step_for_step(mode):
    single = TransportEnv("sim2", action_mode=mode, start="mission")
    team = transport_v0.parallel_env(scenario="sim2", action_mode=mode, start="mission")
    single.reset(seed=4)
    team.reset(seed=4)
    rng = np.random.default_rng(0)
    for _ in range(30):
        action = 0.3 * rng.uniform(-1, 1, 12)
        state, reward, terminated, truncated, info = single.step(action)
        actions = {agent: action[2 * i : 2 * i + 2] for i, agent in enumerate(team.agents)}
        _, rewards, terminations, truncations, infos = team.step(actions)
        np.testing.assert_array_equal(team.state(), state)
        assert set(rewards.values()) == {reward}
        assert set(terminations.values()) == {terminated}
        assert set(truncations.values()) == {truncated}
        assert all(agent_info == info for agent_info in infos.values())
        if terminated or truncated:
            break


def test_agents_leave_together_at_the_end():
    env = transport_v0.parallel_env(scenario="sim1", time_limit=0.1)  # two periods
    env.reset(seed=0)
    for expected in (True, True, False):
        assert bool(env.agents) is expected
        if env.agents:
            env.step({agent: np.zeros(2) for agent in env.agents})
    with pytest.raises(RuntimeError, match="call reset"):
        env.step({})
    env.reset()
    assert env.agents == env.possible_agents


def test_aec_env_applies_the_team_action_after_the_last_robot():
    env = transport_v0.env(scenario="sim1", action_mode="direct")
    env.reset(seed=0)
    first = env.unwrapped.core.simulation.world.readout.time
    for _ in env.agent_iter(max_iter=4):
        assert env.unwrapped.core.simulation.world.readout.time == first
        env.step(np.array([1.0, 0.0], dtype=np.float32))
    assert env.unwrapped.core.simulation.world.readout.time == pytest.approx(first + 0.05)


def test_state_before_reset_is_the_clear_error():
    env = transport_v0.parallel_env(scenario="sim1")
    with pytest.raises(RuntimeError, match="call reset"):
        env.state()
