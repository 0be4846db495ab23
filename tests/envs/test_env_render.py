"""Rendering through hqp_env.rendering.render: frames of the documented shape, a headless window."""

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from hqp_env import transport_v0
from hqp_env.envs import TransportEnv


def test_rgb_array_frames_have_the_documented_shape_and_change(headless):
    env = gym.make("hqp_env/Transport-v0", scenario="sim2", render_mode="rgb_array")
    env.reset(seed=0)
    first = env.render()
    assert first.shape == (480, 640, 3) and first.dtype == np.uint8
    for _ in range(10):
        env.step(env.action_space.sample())
    assert not np.array_equal(env.render(), first)
    env.close()


def test_frame_size_is_a_keyword_and_the_parallel_env_renders_too(headless):
    env = transport_v0.parallel_env(
        scenario="random", render_mode="rgb_array", render_width=320, render_height=240
    )
    env.reset(seed=2)
    assert env.render().shape == (240, 320, 3)
    env.reset()  # a new random scenario: the renderer refits its view
    assert env.render().shape == (240, 320, 3)
    env.close()


def test_human_mode_shows_frames_in_a_window_and_returns_none(headless):
    env = TransportEnv("sim1", render_mode="human", dt=0.2)  # 5 frames per second
    env.reset(seed=0)
    env.step(np.zeros(8))
    assert env.render() is None
    env.close()
    env.close()


def test_no_render_mode_renders_nothing():
    env = TransportEnv("sim1")
    env.reset(seed=0)
    assert env.render() is None


def test_the_metadata_names_both_modes():
    assert TransportEnv.metadata["render_modes"] == ["human", "rgb_array"]
    assert TransportEnv.metadata["render_fps"] == 20
    with pytest.raises(ValueError, match="render_mode"):
        TransportEnv("sim1", render_mode="rgb")


def test_each_env_shows_real_time_at_its_own_period():
    slow = TransportEnv("sim1", dt=0.1)
    team = transport_v0.parallel_env(scenario="sim1", dt=0.025)
    assert slow.metadata["render_fps"] == pytest.approx(10.0)
    assert team.metadata["render_fps"] == pytest.approx(40.0)
    assert team.metadata["name"] == "transport_v0"
    assert TransportEnv.metadata["render_fps"] == type(team).metadata["render_fps"] == 20


def test_gymnasium_check_env_accepts_the_rendering(headless):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env = gym.make("hqp_env/Transport-v0", scenario="sim1", render_mode="rgb_array")
        check_env(env.unwrapped)  # also renders in the other mode, human
