"""Shared helpers of the environment tests."""

import numpy as np
import pytest


@pytest.fixture
def headless(monkeypatch):
    """No screen: pygame draws to a dummy video driver."""
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    monkeypatch.setenv("SDL_AUDIODRIVER", "dummy")


def run_rollout(env, steps, seed, action_seed, scale=1.0):
    """Observations, rewards, flags and infos of ``steps`` seeded random steps (or fewer)."""
    observation, _ = env.reset(seed=seed)
    env.action_space.seed(action_seed)
    rows = [observation]
    for _ in range(steps):
        action = scale * env.action_space.sample()
        observation, reward, terminated, truncated, info = env.step(action)
        rows.append((observation, reward, terminated, truncated, info))
        if terminated or truncated:
            break
    return rows


def check_same_rollouts(first, second):
    assert len(first) == len(second)
    np.testing.assert_array_equal(first[0], second[0])
    for (obs_a, *rest_a), (obs_b, *rest_b) in zip(first[1:], second[1:], strict=True):
        np.testing.assert_array_equal(obs_a, obs_b)
        assert rest_a == rest_b


@pytest.fixture
def rollout():
    """``rollout(env, steps, seed, action_seed, scale=1.0)``: seeded random steps."""
    return run_rollout


@pytest.fixture
def assert_same_rollouts():
    """``assert_same_rollouts(first, second)``: equal observations, rewards, flags, infos."""
    return check_same_rollouts
