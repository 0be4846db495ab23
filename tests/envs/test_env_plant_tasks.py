"""The tasks with headroom: plants the HQP does not know, the history that reveals them, the
privileged plant, the time penalty, and the radius oracle."""

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

from baselines.oracle import RadiusOracle
from hqp_env import transport_v0
from hqp_env.common.params import ControllerParams
from hqp_env.envs.actions import largest_speeds
from hqp_env.envs.layouts import centralised_size, local_size
from hqp_env.envs.radius_estimate import RadiusEstimate

with warnings.catch_warnings():
    warnings.simplefilter("ignore", DeprecationWarning)
    from pettingzoo.test import parallel_api_test

MISCALIBRATED = "hqp_env/TransportMiscalibrated-v0"
RANDOM_PLANT = "hqp_env/TransportRandomPlant-v0"
NEW_IDS = (MISCALIBRATED, RANDOM_PLANT)
RATIOS = (1.10, 0.90, 1.05, 0.95)


def plant_of(env):
    scenario = env.unwrapped.core.simulation.scenario
    return scenario.disturbances.for_robots(scenario.n)


@pytest.mark.parametrize("env_id", NEW_IDS)
def test_new_ids_pass_the_gymnasium_and_sb3_checkers(env_id):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env = gym.make(env_id, time_limit=2.0).unwrapped
        check_env(env, skip_render_check=True)
        sb3_check_env(gym.make(env_id, time_limit=2.0).unwrapped, warn=True)


def test_parallel_env_takes_the_plant_keywords_and_passes_its_api_test():
    env = transport_v0.parallel_env(
        scenario="random",
        n_robots=4,
        wheel_radius_ratio=list(RATIOS),
        history=2,
        radius_estimate=True,
        privileged=True,
    )
    assert env.observation_space("robot_0").shape == (local_size(4, 3, 8 * 2 + 1 + 3),)
    assert env.state_space.shape == (centralised_size(4, 3, 20),)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        parallel_api_test(env, num_cycles=20)


def test_miscalibrated_has_the_fixed_radii_and_a_new_scenario_per_reset():
    env = gym.make(MISCALIBRATED)
    env.reset(seed=3)
    first = env.unwrapped.core.simulation.scenario
    plant = plant_of(env)
    np.testing.assert_array_equal(plant.wheel_radius_ratio, RATIOS)
    np.testing.assert_array_equal(plant.actuator_lag, np.zeros(4))
    np.testing.assert_array_equal(plant.traction_scale, np.ones(4))
    env.reset()
    second = env.unwrapped.core.simulation.scenario
    assert not np.array_equal(first.goals, second.goals)
    np.testing.assert_array_equal(plant_of(env).wheel_radius_ratio, RATIOS)


def test_random_plant_is_reproducible_by_seed_differs_across_resets_and_stays_in_range():
    env = gym.make(RANDOM_PLANT)
    plants = []
    for _ in range(2):
        env.reset(seed=11)
        plants.append(plant_of(env))
        env.reset()
        plants.append(plant_of(env))
    for a, b in zip(plants[0], plants[2], strict=True):  # the same seed, the same plant
        np.testing.assert_array_equal(a, b)
    for a, b in zip(plants[0], plants[1], strict=True):  # the next reset, another plant
        assert not np.array_equal(a, b)
    draws = []
    for seed in range(30):
        env.reset(seed=seed)
        draws.append(plant_of(env))
    ratios = np.array([d.wheel_radius_ratio for d in draws])
    lags = np.array([d.actuator_lag for d in draws])
    tractions = np.array([d.traction_scale for d in draws])
    assert ratios.min() >= 0.9 and ratios.max() <= 1.1
    assert lags.min() >= 0.0 and lags.max() <= 0.2
    assert tractions.min() >= 0.6 and tractions.max() <= 1.0
    assert np.ptp(ratios[0]) > 0  # drawn robot by robot
    assert ratios.std() > 0.04  # spread over the range (uniform: 0.058)


def test_plant_draws_leave_the_scenario_stream_alone():
    """The same reset seed gives the same scenario with and without plant draws."""
    plain = gym.make("hqp_env/Transport-v0", scenario="random")
    drawn = gym.make(RANDOM_PLANT)
    plain.reset(seed=5)
    drawn.reset(seed=5)
    np.testing.assert_array_equal(
        plain.unwrapped.core.simulation.scenario.goals,
        drawn.unwrapped.core.simulation.scenario.goals,
    )


@pytest.mark.parametrize(
    ("ranges", "message"),
    [
        ({"wheel_radius": [0.9, 1.1]}, "unknown field"),
        ({"wheel_radius_ratio": [1.1, 0.9]}, "low <= high"),
        ({"wheel_radius_ratio": [0.9]}, r"must be \[low, high\]"),
        ({"actuator_lag": [-0.1, 0.2]}, "must be >= 0"),
        ({"traction_scale": [0.0, 1.0]}, "must be > 0"),
        ({"traction_scale": [0.5, float("nan")]}, "finite"),
        ([0.9, 1.1], "must be a mapping"),
    ],
)
def test_bad_plant_ranges_are_refused_with_a_message(ranges, message):
    with pytest.raises(ValueError, match=message):
        gym.make("hqp_env/Transport-v0", scenario="sim2", plant_ranges=ranges)


def test_existing_ids_keep_their_observation_and_reward():
    env = gym.make("hqp_env/Transport-v0", scenario="sim2")
    assert env.observation_space.shape == (centralised_size(6, 3),)
    env.reset(seed=0)
    _, reward, _, _, info = env.step(np.zeros(12, np.float32))
    assert info["duration"] == 0.0
    components = ("progress", "formation", "pin_force", "collision", "success", "duration")
    assert reward == pytest.approx(sum(info[name] for name in components))


def test_time_penalty_is_w_t_dt_per_period():
    env = gym.make(MISCALIBRATED)
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.zeros(8, np.float32))
    assert info["duration"] == pytest.approx(-0.2 * 0.05)
    assert info["payload_mounted"] is True
    pins = env.unwrapped.core.simulation.world.readout.pin_forces
    assert info["mean_pin_force"] == pytest.approx(float(pins.mean()))
    assert info["pin_force"] == pytest.approx(-1.0 * pins.mean() / 100.0 * 0.05)


def test_history_records_action_command_and_achieved_motion_newest_first():
    env = gym.make(MISCALIBRATED)
    observation, _ = env.reset(seed=2)
    n, base = 4, centralised_size(4, 3)
    assert observation.shape == (base + n * 24,)
    np.testing.assert_array_equal(observation[base:], 0.0)  # no period yet
    speed, turn = largest_speeds(ControllerParams()).tolist()
    core = env.unwrapped.core
    scale = core.action_scale
    actions = [np.full(8, 0.25, np.float32), np.tile(np.float32([-0.5, 0.1]), 4)]
    for action in actions:
        hqp = core.output.commands.copy()
        observation, *_ = env.step(action)
    readout = core.simulation.world.readout
    history = observation[base:].reshape(n, 3, 8)
    np.testing.assert_allclose(history[:, 0, 0:2], actions[1].reshape(4, 2))
    sent = hqp + actions[1].reshape(4, 2) * scale
    np.testing.assert_allclose(history[:, 0, 2:4], sent / [speed, turn], rtol=1e-6, atol=1e-7)
    heading = readout.poses[:, 2]
    forward = readout.velocities[:, 0] * np.cos(heading) + readout.velocities[:, 1] * np.sin(
        heading
    )
    np.testing.assert_allclose(history[:, 0, 4], forward / speed, rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(history[:, 0, 5], readout.velocities[:, 2] / turn, atol=1e-6)
    np.testing.assert_allclose(history[:, 0, 6:8], readout.wheel_slip / 0.1, rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(history[:, 1, 0:2], actions[0].reshape(4, 2))  # one period older
    np.testing.assert_array_equal(history[:, 2], 0.0)


def test_history_reveals_the_wheel_radius_ratio_through_the_slip_not_the_motion():
    """Mounted, every robot moves with the team; its wheels slip by about (ρ - 1) r ω."""
    env = gym.make(MISCALIBRATED, scenario="sim1", n_robots=None)
    observation, _ = env.reset(seed=0)
    base = env.observation_space.shape[0] - 4 * 24
    for _ in range(60):
        observation, *_ = env.step(np.zeros(8, np.float32))
    history = observation[base:].reshape(4, 3, 8)[:, 0]
    achieved_over_commanded = history[:, 4] / history[:, 2]
    assert np.ptp(achieved_over_commanded) < 0.02  # the team's motion, whatever the radius
    slip = history[:, 6:8].mean(axis=1) * 0.1  # [m/s]
    command = history[:, 2] * largest_speeds(ControllerParams())[0]  # [m/s]
    np.testing.assert_allclose(slip, (np.array(RATIOS) - 1) * command, atol=0.02)


def test_privileged_adds_the_true_plant_after_the_history():
    env = gym.make(RANDOM_PLANT, privileged=True)
    plain = gym.make(RANDOM_PLANT)
    assert env.observation_space.shape[0] == plain.observation_space.shape[0] + 4 * 3
    observation, _ = env.reset(seed=4)
    plant = plant_of(env)
    rows = observation[-4 * 27 :].reshape(4, 27)[:, 24:]
    expected = np.column_stack(
        (
            (plant.wheel_radius_ratio - 1) / 0.1,
            plant.actuator_lag / 0.1,
            plant.traction_scale,
        )
    )
    np.testing.assert_allclose(rows, expected, rtol=1e-6)


def test_radius_estimate_is_the_least_squares_ratio_of_rim_speed_to_command():
    """Synthetic periods: the rim speed is ρ times the command, wheel by wheel."""
    b = 0.5
    estimate = RadiusEstimate(2, b)
    np.testing.assert_array_equal(estimate.ratios(), 1.0)  # the prior before any motion
    ratios = np.array([1.08, 0.93])
    rng = np.random.default_rng(0)
    for _ in range(200):
        commands = rng.uniform([0.2, -0.5], [1.0, 0.5], (2, 2))
        wheels = commands[:, :1] + np.outer([1, 1], [-b / 2, b / 2]) * commands[:, 1:]
        rim = ratios[:, None] * wheels
        ground = rim - rng.uniform(-0.05, 0.05, (2, 1))  # the slip makes up the difference
        poses = np.column_stack((np.zeros((2, 2)), rng.uniform(-3, 3, 2)))
        forward = ground.mean(axis=1)
        turn = (ground[:, 1] - ground[:, 0]) / b
        heading = poses[:, 2]
        velocities = np.column_stack((forward * np.cos(heading), forward * np.sin(heading), turn))
        estimate.record(commands, poses, velocities, rim - ground)
    np.testing.assert_allclose(estimate.ratios(), ratios, rtol=2e-3)  # only the prior is off
    np.testing.assert_allclose(estimate.features()[:, 0], (ratios - 1) / 0.1, atol=0.02)
    estimate.clear()
    np.testing.assert_array_equal(estimate.ratios(), 1.0)


def test_radius_estimate_ranks_the_robots_by_their_true_radius():
    """On the random plant, under the HQP: robot i's ρ̂ / mean ρ̂ is close to ρ_i / mean ρ."""
    env = gym.make(RANDOM_PLANT, radius_estimate=True)
    plain = gym.make(RANDOM_PLANT)
    assert env.observation_space.shape[0] == plain.observation_space.shape[0] + 4
    observation, _ = env.reset(seed=3)
    np.testing.assert_array_equal(observation[-4 * 25 :].reshape(4, 25)[:, 24], 0.0)
    for _ in range(200):
        observation, _, terminated, truncated, _ = env.step(np.zeros(8, np.float32))
        assert not (terminated or truncated)
    estimate = 1 + 0.1 * observation[-4 * 25 :].reshape(4, 25)[:, 24]
    truth = plant_of(env).wheel_radius_ratio
    np.testing.assert_allclose(estimate / estimate.mean(), truth / truth.mean(), atol=0.02)
    assert np.argsort(estimate).tolist() == np.argsort(truth).tolist()
    observation, _ = env.reset(seed=4)
    np.testing.assert_array_equal(observation[-4 * 25 :].reshape(4, 25)[:, 24], 0.0)


@pytest.mark.parametrize(
    ("name", "value"), [("history", -1), ("privileged", 1), ("radius_estimate", "yes")]
)
def test_bad_observation_keywords_are_refused(name, value):
    with pytest.raises(ValueError, match=name):
        gym.make("hqp_env/Transport-v0", scenario="sim2", **{name: value})


def mean_mounted_pin_force(env, policy, seed, steps):
    observation, _ = env.reset(seed=seed)
    forces = []
    for _ in range(steps):
        observation, _, terminated, truncated, info = env.step(policy(observation))
        if info["payload_mounted"]:
            forces.append(info["mean_pin_force"])
        if terminated or truncated:
            break
    return float(np.mean(forces))


def test_the_radius_oracle_lowers_the_pin_force_on_a_fixed_scenario():
    env = gym.make(MISCALIBRATED, scenario="sim1", n_robots=None)
    zero = np.zeros(8, np.float32)
    hqp = mean_mounted_pin_force(env, lambda _: zero, seed=0, steps=150)
    oracle = mean_mounted_pin_force(env, RadiusOracle(env), seed=0, steps=150)
    assert oracle < 0.6 * hqp


def test_the_radius_oracle_sends_the_commands_divided_by_the_ratios():
    env = gym.make(MISCALIBRATED)
    oracle = RadiusOracle(env)
    observation, _ = env.reset(seed=1)
    core = env.unwrapped.core
    hqp = core.output.commands.copy()
    action = oracle(observation)
    sent = hqp + action.reshape(4, 2) * core.action_scale
    np.testing.assert_allclose(sent, hqp / np.array(RATIOS)[:, None], rtol=1e-5, atol=1e-6)


def test_the_radius_oracle_is_the_hqp_on_the_nominal_plant():
    env = gym.make("hqp_env/Transport-v0", scenario="sim2")
    oracle = RadiusOracle(env)
    observation, _ = env.reset(seed=0)
    for _ in range(5):
        action = oracle(observation)
        np.testing.assert_array_equal(action, 0.0)
        observation, *_ = env.step(action)


def test_the_radius_oracle_refuses_the_direct_mode():
    with pytest.raises(ValueError, match="action_mode='residual'"):
        RadiusOracle(gym.make(MISCALIBRATED, action_mode="direct"))


def test_miscalibrated_reward_weights_make_the_pin_force_a_real_share():
    """The HQP's pin-force penalty over an episode is comparable to the success bonus."""
    env = gym.make(MISCALIBRATED)
    env.reset(seed=7)
    penalty, duration, success = 0.0, 0.0, False
    while True:
        _, _, terminated, truncated, info = env.step(np.zeros(8, np.float32))
        penalty += info["pin_force"]
        duration += info["duration"]
        if terminated or truncated:
            success = info["is_success"]
            break
    assert success
    assert 3.0 < -penalty < 30.0
    assert math.isclose(duration, -0.2 * info["time"], rel_tol=1e-6)
