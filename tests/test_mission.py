"""Missions in the physical world: the HQP controller through the built-in scenarios."""

import numpy as np
import pytest

from hqp_env.scenarios import builtin_scenario, random_scenario
from hqp_env.sim.mission import run_mission


@pytest.mark.parametrize("name", ["sim1", "sim2", "experiment"])
def test_hqp_reaches_every_goal_of_the_built_in_scenarios_without_collision(name):
    scenario = builtin_scenario(name)
    log = run_mission(scenario)
    assert log.reached_all_goals, f"goals reached at {log.goal_times}"
    assert log.collision_steps == 0
    assert not log.fallbacks.any()
    params = scenario.params
    asked = log.wheel_speeds_commanded
    assert asked.min() >= params.wheel_speed_min - 1e-6
    assert asked.max() <= params.wheel_speed_max + 1e-6
    carrying = log.stages == 2
    assert carrying.any() and np.isfinite(log.mount_time)
    assert np.all(np.isfinite(log.pin_forces[log.times >= log.mount_time + log.dt]))


def test_the_reactive_controller_is_trapped_by_the_u_shaped_obstacle():
    scenario = builtin_scenario("u_trap")
    log = run_mission(scenario.with_changes(time_limit=60.0))
    assert not log.reached_all_goals
    assert log.collision_steps == 0
    final = np.hypot(*log.navigation_errors[-1][:2])
    assert final > 1.0, "still far from the goal behind the U"


def test_same_scenario_and_seed_give_identical_logs():
    scenario = builtin_scenario("experiment").with_changes(time_limit=8.0)
    first, second = run_mission(scenario), run_mission(scenario)
    assert first == second
    other_seed = run_mission(scenario.with_changes(seed=1))
    assert not np.array_equal(first.commands, other_seed.commands)


def test_log_rows_line_up_and_the_payload_is_mounted_at_the_switch():
    scenario = builtin_scenario("experiment").with_changes(time_limit=10.0)
    log = run_mission(scenario)
    steps = log.times.shape[0]
    n = scenario.n
    assert log.poses.shape == (steps, n, 3)
    assert log.commands.shape == (steps, n, 2)
    assert log.formation_errors.shape == (steps, log.edges.shape[0])
    np.testing.assert_allclose(np.diff(log.times), log.dt)
    assert log.stages[0] == 1, "the experiment starts forming"
    switch = int(np.argmax(log.stages == 2))
    assert log.mount_time == pytest.approx(log.times[switch])
    assert np.isnan(log.pin_forces[:switch]).all()
    assert np.isfinite(log.pin_forces[switch:]).all()


def test_bad_tolerances_are_rejected():
    with pytest.raises(ValueError, match="tolerances must be > 0"):
        run_mission(builtin_scenario("sim1"), position_tolerance=0.0)


@pytest.mark.parametrize("seed", [11, 13, 14, 30])
def test_random_scenarios_are_completed_without_collision(seed):
    # Seed 13 (six robots) once grazed an obstacle with the plate, sensed only inside the
    # team safety distance; seeds 11, 14 and 30 (three robots) stalled a few degrees short of
    # the goal heading while the pins held the formation error left at mounting.
    scenario = random_scenario(seed)
    assert scenario.sensor_range > scenario.params.team_safety_distance
    log = run_mission(scenario)
    assert log.reached_all_goals
    assert log.collision_steps == 0
    assert not log.fallbacks.any()
