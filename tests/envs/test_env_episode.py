"""Reward components, safety cost, and how episodes end."""

import math

import numpy as np
import pytest

from hqp_env.envs import TransportEnv
from hqp_env.envs.actions import largest_speeds
from hqp_env.envs.reward import mean_pin_force
from hqp_env.scenarios import builtin_scenario
from hqp_env.world import Box

COMPONENTS = ("progress", "formation", "pin_force", "collision", "success")


def run(env, action, steps=10_000):
    env.reset(seed=0)
    infos, rewards = [], []
    for _ in range(steps):
        _, reward, terminated, truncated, info = env.step(action)
        infos.append(info)
        rewards.append(reward)
        if terminated or truncated:
            break
    return infos, rewards, terminated, truncated


def test_the_hqp_alone_completes_sim1_and_earns_its_progress_and_bonus():
    env = TransportEnv("sim1", success_bonus=7.0)
    infos, rewards, terminated, truncated = run(env, np.zeros(8))
    assert terminated and not truncated
    assert infos[-1]["is_success"] and infos[-1]["success"] == 7.0
    assert not any(info["is_success"] for info in infos[:-1])
    for info, reward in zip(infos, rewards, strict=True):
        assert reward == pytest.approx(sum(info[name] for name in COMPONENTS))
        assert info["cost"] == 0.0 and info["collision"] == 0.0
    # Progress telescopes: the start is 5.83 m from the goal at the right heading, the end
    # within the goal tolerances (0.05 m, 2 degrees).
    progress = sum(info["progress"] for info in infos)
    assert progress == pytest.approx(math.hypot(5.0, 3.0), abs=0.09)
    assert max(info["formation"] for info in infos) <= 0.0
    assert infos[-1]["goals_reached"] == 1 and infos[-1]["time"] == pytest.approx(12.0)


def test_weights_scale_their_components_and_zero_drops_them():
    action = np.tile([1.0, 0.0, -1.0, 0.0], 2)  # robots pull against each other: pin forces
    plain, _, _, _ = run(TransportEnv("sim1", action_mode="direct"), action, 20)
    scaled, _, _, _ = run(
        TransportEnv("sim1", action_mode="direct", pin_force_weight=0.1, formation_weight=0),
        action,
        20,
    )
    assert min(info["pin_force"] for info in plain) < -1e-3
    for a, b in zip(plain, scaled, strict=True):
        assert b["pin_force"] == pytest.approx(2.0 * a["pin_force"])
        assert b["formation"] == 0.0 and b["progress"] == a["progress"]


def blocked_sim1():
    return builtin_scenario("sim1").with_changes(obstacles=(Box((3.2, 0.0), (0.5, 2.8)),))


def test_a_collision_terminates_with_penalty_and_cost():
    env = TransportEnv(blocked_sim1(), action_mode="direct", collision_penalty=3.0)
    infos, _, terminated, truncated = run(env, np.tile([1.0, 0.0], 4), 200)
    assert terminated and not truncated
    last = infos[-1]
    assert last["collided"] and last["cost"] == 1.0 and last["collision"] == -3.0
    assert not last["is_success"] and not last["formation_breach"]
    assert all(info["cost"] == 0.0 for info in infos[:-1])


def test_collisions_can_be_only_penalised():
    env = TransportEnv(blocked_sim1(), action_mode="direct", terminate_on_collision=False)
    infos, _, terminated, _ = run(env, np.tile([1.0, 0.0], 4), 120)
    costs = [info["cost"] for info in infos]
    assert not terminated and len(infos) == 120
    assert costs.count(1.0) > 10  # pushing against the wall, period after period


def test_a_formation_breach_is_measured_from_the_lowest_error_so_far():
    env = TransportEnv("sim2", action_mode="direct", start="mission", formation_limit=0.2)
    start_error = env.reset(seed=0)[1]["formation_error"]
    infos, _, terminated, _ = run(env, np.tile([1.0, 0.0, -1.0, 0.0], 3), 200)
    errors = np.array([start_error] + [info["formation_error"] for info in infos])
    lowest = np.minimum.accumulate(errors)
    last = infos[-1]
    assert terminated and last["formation_breach"] and last["cost"] == 1.0
    assert errors[-1] > lowest[-2] + 0.2
    assert np.all(errors[1:-1] <= lowest[:-2] + 0.2)
    assert not any(info["formation_breach"] for info in infos[:-1])


def test_pulling_a_formed_team_out_of_shape_is_a_breach():
    # Direct actions first bring the team with the HQP's own commands to 10 cm, above the
    # 0.02 m switch to S2 (in S2 the pins would hold the shape and pulling would show as pin
    # forces instead), then turn the robots in place, alternately left and right: their
    # offset points swing apart. The speed limiters first finish the forming motion (the
    # error dips to about 4 cm), so the breach counts from the lowest error reached.
    env = TransportEnv("sim2", action_mode="direct", start="mission")
    start_error = env.reset(seed=0)[1]["formation_error"]
    scale = largest_speeds(env.core.simulation.params)  # the direct mode's default scale
    errors = [start_error]
    while errors[-1] > 0.1:
        info = env.step((env.core.output.commands / scale).ravel())[-1]
        errors.append(info["formation_error"])
    assert not env.core.simulation.world.payload_mounted and not info["cost"]
    apart = np.tile([0.0, 1.0, 0.0, -1.0], 3)
    steps = 0
    terminated = truncated = False
    while not (terminated or truncated) and steps < 40:
        *_, terminated, truncated, info = env.step(apart)
        errors.append(info["formation_error"])
        steps += 1
    assert terminated and info["formation_breach"] and info["cost"] == 1.0
    assert not info["collided"] and info["stage"] == "S1"
    lowest = min(errors[:-1])
    assert lowest + 0.25 < errors[-1] < start_error  # the old rule (above the start) missed it
    assert max(errors[errors.index(lowest) : -1]) <= lowest + 0.25  # the first step past it
    assert steps < 10


def test_the_time_limit_truncates():
    env = TransportEnv("sim1", time_limit=1.0)
    infos, _, terminated, truncated = run(env, np.zeros(8))
    assert truncated and not terminated and len(infos) == 20
    assert infos[-1]["time"] == pytest.approx(1.0)


def test_the_default_time_limit_is_the_scenario_duration():
    scenario = builtin_scenario("sim1").with_changes(time_limit=2.5)
    infos, _, _, truncated = run(TransportEnv(scenario), np.zeros(8))
    assert truncated and len(infos) == 50


def test_infos_hold_plain_deterministic_values():
    env = TransportEnv("experiment")
    _, reset_info = env.reset(seed=0)
    assert reset_info == {
        "stage": "S2",
        "formation_error": pytest.approx(0.0, abs=1e-9),
        "time": 0.0,
        "scenario": "experiment",
    }
    info = env.step(np.zeros(8))[-1]
    assert {type(value) for value in info.values()} <= {float, bool, int, str}


@pytest.mark.parametrize("n", [1, 3, 4, 7, 8, 9, 13])
def test_the_mean_pin_force_is_numpys_mean_bit_for_bit(n):
    pins = np.random.default_rng(n).uniform(0.0, 300.0, n)
    assert mean_pin_force(pins) == float(pins.mean())
    assert mean_pin_force(None) == 0.0
