"""A noisy scenario's S1/S2 thresholds: the noise rule where the scenario sets none."""

import math

import numpy as np
import pytest

from hqp_env.common.params import ControllerParams
from hqp_env.scenarios import Noise, builtin_scenario
from hqp_env.scenarios.thresholds import noise_thresholds
from hqp_env.sim.mission import run_mission


def test_noise_thresholds_follow_the_seen_error_of_a_perfect_formation():
    # n = 4: m = 6 edges, a perfect formation is seen at about √12 σ.
    carry, reform = noise_thresholds(4, Noise(0.034), 0.2)
    assert carry == pytest.approx(1.3 * math.sqrt(12) * 0.034)
    assert reform == pytest.approx(3.0 * math.sqrt(12) * 0.034)
    # A heading error moves the offset point by l δθ.
    assert noise_thresholds(4, Noise(0.0, 0.17), 0.2) == pytest.approx((carry, reform))


def test_a_noisy_scenario_without_thresholds_takes_the_noise_rule():
    sim1 = builtin_scenario("sim1")
    noisy = sim1.with_changes(noise=Noise(position_std=0.034))
    carry, reform = noise_thresholds(4, noisy.noise, noisy.params.offset_length)
    assert (noisy.params.carry_threshold, noisy.params.reform_threshold) == (carry, reform)
    # Without noise, or with little of it, the defaults stay.
    defaults = ControllerParams()
    assert sim1.params.carry_threshold == defaults.carry_threshold
    quiet = sim1.with_changes(noise=Noise(position_std=1e-4))
    assert quiet.params.carry_threshold == defaults.carry_threshold
    assert quiet.params.reform_threshold == defaults.reform_threshold


def test_thresholds_the_scenario_sets_are_kept():
    experiment = builtin_scenario("experiment")  # 0.034 m of noise, its own 0.15 / 0.35 m
    assert dict(experiment.controller)["carry_threshold"] == 0.15
    assert (experiment.params.carry_threshold, experiment.params.reform_threshold) == (0.15, 0.35)
    # Setting one of them leaves both to the scenario.
    one = builtin_scenario("sim1").with_changes(
        noise=Noise(position_std=0.034), controller={"reform_threshold": 0.5}
    )
    assert (one.params.carry_threshold, one.params.reform_threshold) == (0.02, 0.5)


def test_a_noisy_mission_leaves_s1_and_reaches_its_goal():
    # With the paper's 0.02 / 0.1 m, 3.4 cm of noise is seen as about 0.12 m of formation
    # error: the team would fall back to S1 at once and never reach the goal.
    noisy = builtin_scenario("sim1").with_changes(noise=Noise(position_std=0.034))
    log = run_mission(noisy)
    assert np.isfinite(log.goal_times).all()
    assert np.all(log.stages == 2)
