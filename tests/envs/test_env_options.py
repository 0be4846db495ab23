"""Scenario sources, start modes, disturbances and keyword checks."""

import numpy as np
import pytest

from hqp_env.envs import TransportEnv
from hqp_env.envs.config import DISTURBED_PRESET
from hqp_env.kinematics import offset_points
from hqp_env.scenarios import builtin_scenario, save_scenario
from hqp_env.scenarios.geometry import placed_shape
from hqp_env.tasks import FormationTask, NavigationTask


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


def mean_pin_force(env, steps=150):
    env.reset(seed=0)
    forces = []
    for _ in range(steps):
        env.step(np.zeros(env.action_space.shape))
        forces.append(env.core.simulation.world.readout.pin_forces.mean())
    return float(np.mean(forces))


def test_the_disturbed_preset_makes_the_hqp_alone_visibly_imperfect():
    nominal = mean_pin_force(TransportEnv("sim1"))
    disturbed = mean_pin_force(TransportEnv("sim1", disturbances="disturbed"))
    assert disturbed > 5.0 * nominal  # the pins fight the mismatched, lagging wheels
    env = TransportEnv("sim1", disturbances="disturbed")
    env.reset(seed=0)
    slip = []
    for _ in range(40):
        info = env.step(np.zeros(8))[-1]
        slip.append(np.abs(env.core.simulation.world.readout.wheel_slip).max())
    assert max(slip) > 0.01 and info["stage"] == "S2"
    # ... and still gets there.
    while not (info["is_success"] or env.core.finished):
        info = env.step(np.zeros(8))[-1]
    assert info["is_success"]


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
        ({"progress_weight": -1}, "progress_weight must be a finite number >= 0"),
        ({"n_robots": 2}, "n_robots must be an integer >= 3"),
        ({"dt": 0}, "dt must be finite and > 0"),
        ({"formation_limit": float("nan")}, "formation_limit must be finite"),
        ({"terminate_on_collision": 1}, "terminate_on_collision must be True or False"),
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
