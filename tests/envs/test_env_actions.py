"""What the action modes send to the robots, and what the safe residual keeps."""

import dataclasses

import numpy as np
import pytest

from hqp_env import transport_v0
from hqp_env.common.unicycle import unicycle_from_wheel_speeds, wheel_speeds
from hqp_env.envs import TransportEnv
from hqp_env.envs.actions import ActionMap, largest_speeds
from hqp_env.sim.simulation import TransportSimulation

# How far more the bodies may lag behind a safe-residual command than behind the HQP's own:
# each body follows its command through the slip law with the time constant
# τ = m / (2 k) = 0.05 s (RobotSpec), so at the largest speed v_max ≈ 0.99 m/s it trails its
# commanded motion by about τ v_max ≈ 0.05 m (measured: up to 0.025 m).
FORMATION_TOLERANCE = 0.05


def sent_commands(env):
    """The (v, ω) of the last period, from the wheel speeds the world was asked for."""
    simulation = env.core.simulation
    params = simulation.params
    wheels = simulation.world.readout.wheel_speeds_commanded
    return unicycle_from_wheel_speeds(wheels, params.wheel_radius, params.track_width)


@pytest.mark.parametrize("mode", ["residual", "gain_residual", "safe_residual"])
@pytest.mark.parametrize(
    ("scenario", "start", "steps"),
    [("sim2", "mission", 300), ("experiment", "carrying", 200)],
)
def test_zero_residual_reproduces_the_hqp_baseline_exactly(mode, scenario, start, steps):
    env = TransportEnv(scenario, action_mode=mode, start=start, position_noise=0.0)
    env.reset(seed=0)
    baseline = TransportSimulation(env.core.simulation.scenario)
    zero = np.zeros(env.action_space.shape)
    stages = set()
    for _ in range(steps):
        *_, terminated, truncated, info = env.step(zero)
        record = baseline.advance()
        world = env.core.simulation.world.readout
        np.testing.assert_array_equal(world.poses, record.readout.poses)
        np.testing.assert_array_equal(
            world.wheel_speeds_commanded,
            wheel_speeds(
                record.output.commands, baseline.params.wheel_radius, baseline.params.track_width
            ),
        )
        stages.add(info["stage"])
        assert not (terminated or truncated)
    assert stages == ({"S1", "S2"} if start == "mission" else {"S2"})
    assert baseline.mount_time == env.core.simulation.mount_time


def run_with_residuals(scenario, mode, amplitude, steps=250):
    env = TransportEnv(
        scenario, action_mode=mode, start="mission", position_noise=0.0, formation_limit=5.0
    )
    env.reset(seed=0)
    rng = np.random.default_rng(3)
    errors, stages, rate_gaps, wheels = [], [], [], []
    for _ in range(steps):
        output = env.core.output
        action = amplitude * rng.uniform(-1, 1, env.action_space.shape)
        *_, terminated, truncated, info = env.step(action)
        formation_rate = output.levels[0].A  # J_f J_x at the step's state
        gap = formation_rate @ sent_commands(env).ravel() - formation_rate @ output.commands.ravel()
        rate_gaps.append(np.abs(gap).max())
        wheels.append(env.core.simulation.world.readout.wheel_speeds_commanded)
        errors.append(info["formation_error"])
        stages.append(info["stage"])
        if terminated or truncated:
            break
    return np.array(errors), np.array(stages), np.array(rate_gaps), np.array(wheels), env


@pytest.mark.parametrize("scenario", ["sim2", "experiment"])
def test_large_safe_residuals_keep_the_formation_rate_and_the_wheel_limits(scenario):
    hqp_errors, hqp_stages, *_ = run_with_residuals(scenario, "residual", 0.0)
    errors, stages, rate_gaps, wheels, env = run_with_residuals(scenario, "safe_residual", 1.0)
    assert len(errors) == len(hqp_errors) == 250  # no breach, no collision
    # Exact, kinematic: the formation's rate J_f J_x u of the command is the HQP's own.
    assert rate_gaps.max() < 1e-9
    # Hard at every level: no wheel is asked for more than its limit (solver tolerance).
    params = env.core.simulation.params
    assert wheels.max() <= params.wheel_speed_max + 1e-6
    assert wheels.min() >= params.wheel_speed_min - 1e-6
    # Physical, not guaranteed: step by step in S1, the true error stays within what the
    # bodies' lag may add (FORMATION_TOLERANCE) to the HQP alone's at the same step.
    forming = (stages == "S1") & (hqp_stages == "S1")
    assert forming[:5].all() and "S2" in set(stages)
    assert np.all(errors[forming] <= hqp_errors[forming] + FORMATION_TOLERANCE)


def test_large_plain_residuals_do_break_what_the_safe_residual_keeps():
    hqp_errors, hqp_stages, *_ = run_with_residuals("sim2", "residual", 0.0)
    errors, stages, rate_gaps, *_ = run_with_residuals("sim2", "residual", 1.0)
    assert rate_gaps.max() > 0.1
    steps = min(len(errors), len(hqp_errors))
    forming = (stages[:steps] == "S1") & (hqp_stages[:steps] == "S1")
    gaps = errors[:steps][forming] - hqp_errors[:steps][forming]
    assert gaps.max() > 2 * FORMATION_TOLERANCE


def test_a_failed_track_is_reported_as_a_fallback(monkeypatch):
    env = TransportEnv("sim1", action_mode="safe_residual")
    env.reset(seed=0)
    controller = env.core.simulation.controller
    track = controller.track

    def failing_track(output, reference):  # the tracking QP fails: zero commands
        tracked = track(output, reference)
        return dataclasses.replace(tracked, commands=np.zeros_like(tracked.commands), fallback=True)

    monkeypatch.setattr(controller, "track", failing_track)
    info = env.step(np.ones(8))[-1]
    assert info["fallback"]
    np.testing.assert_array_equal(sent_commands(env), np.zeros((4, 2)))
    monkeypatch.setattr(controller, "track", track)
    assert not env.step(np.ones(8))[-1]["fallback"]


def test_direct_mode_sends_the_scaled_action_and_residual_adds_it():
    for mode, fraction in (("direct", 1.0), ("residual", 0.5)):
        env = TransportEnv("sim1", action_mode=mode)
        env.reset(seed=0)
        hqp = env.core.output.commands
        action = np.tile([0.5, -0.25], 4)
        env.step(action)
        scale = fraction * largest_speeds(env.core.simulation.params)
        expected = action.reshape(4, 2) * scale + (0.0 if mode == "direct" else hqp)
        np.testing.assert_allclose(sent_commands(env), expected, atol=1e-12)


def test_gain_residual_scales_the_hqp_command_robot_by_robot():
    env = TransportEnv("sim1", action_mode="gain_residual", start="carrying")
    env.reset(seed=0)
    np.testing.assert_array_equal(env.core.action_scale, [0.25, 0.25])
    for action in (np.tile([0.5, -0.25], 4), np.array([1.0, 1.0, -1.0, -1.0, 0.4, 0, 0, 0.8])):
        hqp = env.core.output.commands
        env.step(action)
        gains = 1.0 + 0.25 * action.reshape(4, 2)
        np.testing.assert_allclose(sent_commands(env), hqp * gains, atol=1e-12)


def test_gain_residual_vanishes_where_the_hqp_command_does():
    env = TransportEnv("sim1", action_mode="gain_residual", start="carrying")
    env.reset(seed=0)
    zero = dataclasses.replace(env.core.output, commands=np.zeros((4, 2)))
    gains = ActionMap("gain_residual", env.core.action_scale)
    sent = gains.commands(np.ones((4, 2)), zero, env.core.simulation.controller)
    np.testing.assert_array_equal(sent.commands, np.zeros((4, 2)))


def test_gain_residual_takes_gains_of_at_most_one():
    env = TransportEnv("sim1", action_mode="gain_residual", action_scale=(1.0, 0.1))
    env.reset(seed=0)
    np.testing.assert_array_equal(env.core.action_scale, [1.0, 0.1])
    with pytest.raises(ValueError, match="action_scale\\[0\\] is a gain in gain_residual mode"):
        TransportEnv("sim1", action_mode="gain_residual", action_scale=(1.5, 0.1))


def test_actions_are_clipped_to_the_unit_box():
    env = TransportEnv("sim1", action_mode="direct")
    env.reset(seed=0)
    env.step(np.full(8, 5.0))
    np.testing.assert_allclose(
        sent_commands(env), np.tile(largest_speeds(env.core.simulation.params), (4, 1))
    )


def test_huge_finite_actions_are_clipped_not_rejected():
    env = TransportEnv("sim1", action_mode="direct")
    env.reset(seed=0)
    env.step(np.full(8, 1e308))
    np.testing.assert_allclose(
        sent_commands(env), np.tile(largest_speeds(env.core.simulation.params), (4, 1))
    )


def test_an_explicit_action_scale_is_used():
    env = TransportEnv("sim1", action_mode="direct", action_scale=(0.2, 0.5))
    env.reset(seed=0)
    env.step(np.tile([1.0, -1.0], 4))
    np.testing.assert_allclose(sent_commands(env), np.tile([0.2, -0.5], (4, 1)), atol=1e-12)


@pytest.mark.parametrize(
    ("action", "message"),
    [
        (np.full(8, np.nan), "must be finite; entries \\[0, 1"),
        (np.r_[np.zeros(7), np.inf], "entries \\[7\\]"),
        (np.zeros(6), "shape \\(8,\\)"),
        (np.zeros((4, 2)), "shape \\(8,\\)"),
        (np.zeros(8) + 1j, "must be real numbers, got complex"),
    ],
)
def test_nan_or_wrongly_shaped_actions_are_clear_errors(action, message):
    env = TransportEnv("sim1")
    env.reset(seed=0)
    with pytest.raises(ValueError, match=message):
        env.step(action)


def test_parallel_env_actions_are_checked_per_agent():
    env = transport_v0.parallel_env(scenario="sim1")
    env.reset(seed=0)
    actions = {agent: np.zeros(2) for agent in env.agents}
    with pytest.raises(ValueError, match="missing \\['robot_3'\\]"):
        env.step({agent: a for agent, a in actions.items() if agent != "robot_3"})
    with pytest.raises(ValueError, match="unknown \\['robot_9'\\]"):
        env.step({**actions, "robot_9": np.zeros(2)})
    with pytest.raises(ValueError, match="action of robot_1 must be finite"):
        env.step({**actions, "robot_1": np.array([np.nan, 0.0])})


def test_stepping_before_reset_or_after_the_end_is_a_clear_error():
    env = TransportEnv("sim1", time_limit=0.1)
    with pytest.raises(RuntimeError, match="call reset"):
        env.step(np.zeros(8))
    env.reset(seed=0)
    env.step(np.zeros(8))
    *_, truncated, _ = env.step(np.zeros(8))
    assert truncated
    with pytest.raises(RuntimeError, match="has ended"):
        env.step(np.zeros(8))
