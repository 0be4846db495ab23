"""Scenario sources, start modes, disturbances and keyword checks."""

import itertools
import math

import gymnasium as gym
import numpy as np
import pytest

import hqp_env  # noqa: F401  (registers the ids)
from hqp_env.common.unicycle import offset_points
from hqp_env.control.tasks import FormationTask, NavigationTask
from hqp_env.envs import TransportEnv
from hqp_env.envs.config import DISTURBED_PRESET
from hqp_env.scenarios import Noise, builtin_scenario, save_scenario
from hqp_env.scenarios.geometry import placed_shape
from hqp_env.scenarios.thresholds import noise_thresholds


def test_carrying_start_places_the_team_in_the_shape_at_the_scenario_start():
    scenario = builtin_scenario("sim2")  # starts in S1 from a perturbed formation
    env = TransportEnv(scenario)
    env.reset(seed=0)
    prepared = env.core.simulation.scenario
    assert prepared.payload_mounted and env.core.simulation.world.payload_mounted
    l = scenario.params.offset_length
    navigation = NavigationTask(scenario.heading_weights, scenario.shape)
    start = navigation.formation_pose(offset_points(scenario.robots, l))
    points = offset_points(prepared.robots, l)
    np.testing.assert_allclose(points, placed_shape(scenario.shape, start), atol=1e-12)
    np.testing.assert_allclose(prepared.robots[:, 2], navigation.reference_heading + start[2])
    assert np.linalg.norm(FormationTask(scenario.shape).evaluate(points)[1]) < 1e-9
    np.testing.assert_array_equal(prepared.goals, scenario.goals)


def test_mission_start_keeps_the_scenario():
    scenario = builtin_scenario("sim2")
    env = TransportEnv(scenario, start="mission")
    _, info = env.reset(seed=0)
    assert env.core.simulation.scenario == scenario and info["stage"] == "S1"


def test_the_disturbed_preset_and_keywords_change_the_plant():
    env = TransportEnv("sim2", disturbances="disturbed", traction_scale=0.7)
    env.reset(seed=0)
    scenario = env.core.simulation.scenario
    assert scenario.disturbances.actuator_lag == DISTURBED_PRESET["actuator_lag"]
    assert scenario.disturbances.traction_scale == 0.7  # the keyword wins
    assert scenario.disturbances.wheel_radius_ratio == (1.05, 0.95) * 3  # repeated over 6
    assert scenario.noise == builtin_scenario("sim2").noise  # the preset leaves the noise
    noisy = TransportEnv("experiment", disturbances="disturbed", heading_noise=0.01)
    noisy.reset(seed=0)
    assert noisy.core.simulation.scenario.noise.position_std == 0.034  # the scenario's
    assert noisy.core.simulation.scenario.noise.heading_std == 0.01
    plain = TransportEnv("experiment", position_noise=0.0)
    plain.reset(seed=0)
    assert plain.core.simulation.scenario.noise.position_std == 0.0


def hqp_episode(env):
    """Run the HQP alone (a = 0) to the end: its last info, stages, mean pin force and slip."""
    env.reset(seed=0)
    stages, forces, slips = [], [], []
    while True:
        *_, terminated, truncated, info = env.step(np.zeros(env.action_space.shape))
        readout = env.unwrapped.core.simulation.world.readout
        stages.append(info["stage"])
        forces.append(0.0 if readout.pin_forces is None else readout.pin_forces.mean())
        slips.append(np.abs(readout.wheel_slip).max())
        if terminated or truncated:
            return info, stages, float(np.mean(forces)), float(np.mean(slips))


def test_the_registered_disturbed_id_makes_the_hqp_alone_visibly_imperfect():
    # Its default scenario is noise-free sim2: on a noisy one the lag would filter the noise.
    disturbed = gym.make("hqp_env/TransportDisturbed-v0")
    scenario = disturbed.unwrapped.core.source.draw(np.random.default_rng(0)).scenario
    assert scenario.name == "sim2" and scenario.noise == Noise()
    nominal_info, _, nominal_force, nominal_slip = hqp_episode(
        gym.make("hqp_env/Transport-v0", scenario="sim2")
    )
    info, stages, force, slip = hqp_episode(disturbed)
    assert nominal_info["is_success"] and info["is_success"]  # ... and still gets there
    assert set(stages) == {"S2"}
    assert force >= 5.0 * nominal_force  # the pins fight the mismatched, lagging wheels
    assert slip >= 3.0 * nominal_slip


def test_the_noise_rule_gives_the_experiment_scenarios_own_thresholds():
    experiment = builtin_scenario("experiment")
    carry, reform = noise_thresholds(4, Noise(0.034), experiment.params.offset_length)
    assert carry == pytest.approx(experiment.params.carry_threshold, abs=0.005)
    assert reform == pytest.approx(experiment.params.reform_threshold, abs=0.005)
    # σ = √(σ_p² + (l σ_θ)²): a heading noise counts through the offset length.
    assert noise_thresholds(4, Noise(0.0, 0.17), 0.2) == pytest.approx((carry, reform), rel=0.01)


@pytest.mark.parametrize(
    ("scenario", "keywords"),
    [
        ("sim1", {"position_noise": 0.02}),
        ("sim1", {"position_noise": 0.05}),
        ("sim2", {"start": "mission", "position_noise": 0.01}),
    ],
)
def test_the_hqp_alone_succeeds_under_the_noise_keywords(scenario, keywords):
    env = TransportEnv(scenario, **keywords)
    params = env.core.source.params
    n = env.core.n
    sigma = keywords["position_noise"]
    assert params.carry_threshold >= 1.3 * math.sqrt(n * (n - 1)) * sigma - 1e-12
    assert params.reform_threshold >= 3.0 * math.sqrt(n * (n - 1)) * sigma - 1e-12
    info, stages, _, _ = hqp_episode(env)
    assert info["is_success"]
    assert env.core.simulation.world.payload_mounted
    switches = sum(before != after for before, after in itertools.pairwise(stages))
    assert switches == (1 if keywords.get("start") == "mission" else 0)  # no chattering


def test_the_noise_rule_never_lowers_a_scenarios_thresholds():
    own = builtin_scenario("experiment").params
    env = TransportEnv("experiment", position_noise=0.001)
    params = env.core.source.params
    assert (params.carry_threshold, params.reform_threshold) == (
        own.carry_threshold,
        own.reform_threshold,
    )
    quiet = TransportEnv("sim1").core.source.params  # no noise keyword: no change
    assert quiet.carry_threshold == builtin_scenario("sim1").params.carry_threshold


def test_the_controller_keyword_overrides_the_scenario_and_the_noise_rule():
    env = TransportEnv("sim1", position_noise=0.05, controller={"carry_threshold": 0.1})
    env.reset(seed=0)
    params = env.core.simulation.params
    assert params.carry_threshold == 0.1  # explicit wins
    assert params.reform_threshold == pytest.approx(3.0 * math.sqrt(12) * 0.05)  # the rule
    assert env.core.simulation.controller.params.carry_threshold == 0.1
    gains = TransportEnv("sim2", start="mission", controller={"formation_gain": 2.0})
    assert gains.core.source.params.formation_gain == 2.0
    random = TransportEnv("random", controller={"reform_threshold": 0.5})
    random.reset(seed=0)
    assert random.core.simulation.params.reform_threshold == 0.5


def test_n_robots_must_match_a_fixed_scenario():
    with pytest.raises(ValueError, match="n_robots=4 but the scenario 'sim2' has 6 robots"):
        TransportEnv("sim2", n_robots=4)
    assert TransportEnv("sim2", n_robots=6).action_space.shape == (12,)
    assert TransportEnv("random").action_space.shape == (8,)  # 4 robots by default


def test_numpy_arrays_are_accepted_like_lists():
    env = TransportEnv(
        "sim1", action_scale=np.array([0.2, 0.5]), wheel_radius_ratio=np.array([1.02, 0.98])
    )
    env.reset(seed=0)
    assert env.core.episode.action_scale == (0.2, 0.5)
    assert env.core.simulation.scenario.disturbances.wheel_radius_ratio == (1.02, 0.98) * 2


def test_scenarios_come_from_names_files_objects_and_the_generator(tmp_path):
    path = tmp_path / "mine.yaml"
    save_scenario(builtin_scenario("sim2"), path)
    for spec in ("sim2", str(path), path, builtin_scenario("sim2")):
        env = TransportEnv(spec)
        env.reset(seed=0)
        assert env.core.simulation.scenario.n == 6
    env = TransportEnv("random", n_robots=3)
    env.reset(seed=0)
    assert env.core.simulation.scenario.name.startswith("random-")
    assert env.action_space.shape == (6,)


@pytest.mark.parametrize(
    ("keywords", "message"),
    [
        ({"colour": "red"}, "unknown environment keyword 'colour'.*action_scale"),
        ({"action_mode": "fast"}, "action_mode must be one of"),
        ({"start": "later"}, "start must be one of"),
        ({"render_mode": "ascii"}, "render_mode must be None or one of"),
        ({"disturbances": "bad"}, "disturbances must be 'scenario' or 'disturbed'"),
        ({"traction_scale": -1.0}, "disturbance keywords: traction_scale"),
        ({"position_noise": -0.1}, "position_std must be finite and >= 0"),
        ({"action_scale": (1.0,)}, "action_scale must be a pair"),
        ({"action_scale": (1.0, 0.0)}, "action_scale\\[1\\] must be finite and > 0"),
        ({"action_scale": (1e300, 1.0)}, "action_scale\\[0\\] must be at most 10 times.*9.9"),
        ({"action_scale": (1.0, 35.0)}, "action_scale\\[1\\] must be at most 10 times"),
        ({"dt": 1.0}, "dt must be > 0 and <= 0.5 s"),
        ({"controller": {"carry_gain": 1.0}}, "controller keyword: .*carry_gain"),
        ({"controller": {"carry_threshold": 0.5}}, "controller keyword: .*reform_threshold"),
        ({"controller": 0.1}, "controller must be a mapping"),
        ({"render_mode": "rgb_array", "render_width": 100}, "render_width must be .* >= 320"),
        ({"render_mode": "rgb_array", "render_height": 480.0}, "render_height must be an integer"),
        ({"progress_weight": -1}, "RewardWeights.progress_weight must be finite and >= 0"),
        ({"success_bonus": True}, "RewardWeights.success_bonus must be a number, got True"),
        ({"n_robots": 2}, "n_robots must be an integer >= 3"),
        ({"dt": 0}, "dt must be finite and > 0"),
        ({"formation_limit": float("nan")}, "formation_limit must be finite"),
        ({"terminate_on_collision": 1}, "terminate_on_collision must be True or False"),
        ({"planner": "on"}, "planner must be True or False"),
        ({"scenario": "nowhere"}, "cannot resolve the scenario 'nowhere'"),
    ],
)
def test_bad_keywords_are_clear_errors(keywords, message):
    keywords = {"scenario": "sim1", **keywords}
    with pytest.raises(ValueError, match=message):
        TransportEnv(**keywords)


def test_reset_rejects_options():
    env = TransportEnv("sim1")
    with pytest.raises(ValueError, match="reset\\(\\) takes no options"):
        env.reset(seed=0, options={"start": "mission"})
