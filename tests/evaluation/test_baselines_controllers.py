"""The baseline controllers: interface, stages, and the behaviour each one's maths promises."""

import numpy as np
import pytest

from baselines import (
    CONTROLLER_NAMES,
    LeaderFollowerController,
    NullSpaceController,
    WeightedQPController,
    make_controller,
)
from baselines.saturation import saturate_wheels
from hqp_env import ControllerParams, Stage, TransportController
from hqp_env.common.unicycle import wheel_speeds
from hqp_env.control.team import TeamController
from hqp_env.scenarios import BUILTIN_NAMES, builtin_scenario
from hqp_env.sim.mission import run_mission

SQUARE = np.array([[1.0, 1.0], [1.0, -1.0], [-1.0, -1.0], [-1.0, 1.0]])
WEIGHTS = [0.5, 0.5, 0.0, 0.0]
# Robot centres 0.2 m behind the square's corners: the offset points are exactly the shape.
IN_SHAPE = np.array([[0.8, 1.0, 0.0], [0.8, -1.0, 0.0], [-1.2, -1.0, 0.0], [-1.2, 1.0, 0.0]])
PERTURBED = IN_SHAPE + np.array(
    [[0.03, -0.02, 0.02], [0.0, 0.02, -0.01], [-0.02, 0.0, 0.0], [0, 0, 0]]
)


@pytest.mark.parametrize("scenario_name", BUILTIN_NAMES)
@pytest.mark.parametrize("controller_name", CONTROLLER_NAMES)
def test_every_controller_runs_every_built_in_scenario(scenario_name, controller_name):
    scenario = builtin_scenario(scenario_name).with_changes(time_limit=1.5)
    log = run_mission(scenario, controller=make_controller(controller_name, scenario))
    assert log.times.shape[0] == 30
    assert np.isfinite(log.commands).all()
    params = scenario.params
    asked = log.wheel_speeds_commanded
    assert asked.min() >= params.wheel_speed_min - 1e-6
    assert asked.max() <= params.wheel_speed_max + 1e-6
    assert not log.fallbacks.any()


@pytest.mark.parametrize(
    "kind", [LeaderFollowerController, WeightedQPController, NullSpaceController]
)
def test_baselines_switch_stages_on_the_hqp_thresholds(kind):
    params = ControllerParams()
    baseline, hqp = kind(SQUARE, WEIGHTS, params), TransportController(SQUARE, WEIGHTS, params)
    goal = np.array([5.0, 0.0, 0.0])
    far = IN_SHAPE + np.array([[0.2, 0.0, 0.0], [0, 0, 0], [0, 0, 0], [0, 0, 0]])
    for poses in (far, IN_SHAPE, PERTURBED, far, IN_SHAPE):
        assert baseline.step(poses, goal).stage is hqp.step(poses, goal).stage
    assert baseline.stage is Stage.CARRYING
    baseline.reset()
    assert baseline.stage is Stage.FORMING


def test_nullspace_equals_the_hqp_when_no_inequality_is_active():
    goal = np.array([0.05, 0.02, 0.01])  # close: no wheel limit is reached
    hqp = TransportController(SQUARE, WEIGHTS, stage=Stage.CARRYING)
    nullspace = NullSpaceController(SQUARE, WEIGHTS, stage=Stage.CARRYING)
    expected = hqp.step(PERTURBED, goal)
    got = nullspace.step(PERTURBED, goal)
    assert got.stage is expected.stage is Stage.CARRYING
    np.testing.assert_allclose(got.commands, expected.commands, atol=1e-8)
    assert got.result is None and got.levels == ()


def test_saturation_scales_each_robot_into_the_limits_and_keeps_its_curvature():
    params = ControllerParams()
    commands = np.array([[3.0, 1.0], [0.2, 0.1], [-2.0, 4.0]])
    saturated = saturate_wheels(commands, params)
    wheels = wheel_speeds(saturated, params.wheel_radius, params.track_width)
    assert np.abs(wheels).max() <= params.wheel_speed_max + 1e-12
    np.testing.assert_allclose(saturated[1], commands[1])  # within the limits: untouched
    np.testing.assert_allclose(saturated[:, 1] * commands[:, 0], saturated[:, 0] * commands[:, 1])
    # The first and last robots hit a wheel limit exactly.
    assert np.isclose(np.abs(wheels[[0, 2]]).max(axis=1), params.wheel_speed_max).all()


def _formation_residual(controller, poses, commands=None):
    """||A_f u - b_f|| of the formation level; its least-squares optimum when commands is None."""
    points, jx = controller.tasks.kinematics.evaluate(poses)
    jacobian, error = controller.formation.evaluate(points)
    A, b = jacobian @ jx, -controller.params.formation_gain * error
    u = np.linalg.lstsq(A, b, rcond=None)[0] if commands is None else commands.ravel()
    return np.linalg.norm(A @ u - b)


def test_the_weighted_qp_trades_formation_for_navigation_and_the_hqp_does_not():
    goal = np.array([8.0, 0.0, 0.5])
    hqp = TransportController(SQUARE, WEIGHTS, stage=Stage.CARRYING)
    weighted = WeightedQPController(SQUARE, WEIGHTS, stage=Stage.CARRYING)
    hqp_commands = hqp.step(PERTURBED, goal).commands
    weighted_output = weighted.step(PERTURBED, goal)
    assert weighted_output.result is not None and weighted_output.result.success
    hqp_residual = _formation_residual(hqp, PERTURBED, hqp_commands)
    weighted_residual = _formation_residual(weighted, PERTURBED, weighted_output.commands)
    best = _formation_residual(hqp, PERTURBED)  # J_f is rank deficient: best > 0
    assert hqp_residual == pytest.approx(best, rel=1e-6)
    assert weighted_residual > 2 * best + 1e-3


def test_the_weighted_qp_is_the_hqp_in_s1():
    goal = np.array([8.0, 0.0, 0.5])
    hqp, weighted = TransportController(SQUARE, WEIGHTS), WeightedQPController(SQUARE, WEIGHTS)
    far = IN_SHAPE + np.array([[0.2, 0.0, 0.0], [0, 0, 0], [0, 0, 0], [0, 0, 0]])
    np.testing.assert_allclose(weighted.step(far, goal).commands, hqp.step(far, goal).commands)


def test_followers_react_to_the_leader_only():
    goal = np.array([5.0, 3.0, 0.0])
    controller = LeaderFollowerController(SQUARE, WEIGHTS, stage=Stage.CARRYING)
    base = controller.step(PERTURBED, goal).commands
    moved = PERTURBED.copy()
    moved[2] += [0.05, -0.04, 0.03]  # follower 3 moves: the other robots do not react
    shifted = controller.step(moved, goal).commands
    np.testing.assert_allclose(np.delete(shifted, 2, axis=0), np.delete(base, 2, axis=0))
    leader_moved = PERTURBED.copy()
    leader_moved[0] += [0.05, 0.0, 0.0]
    assert not np.allclose(controller.step(leader_moved, goal).commands[1:], base[1:])


def test_the_leader_waits_in_s1_while_the_followers_form_around_it():
    controller = LeaderFollowerController(SQUARE, WEIGHTS, leader=1)
    far = IN_SHAPE + np.array([[0.2, 0.0, 0.0], [0, 0, 0], [0, 0, 0], [0, 0, 0]])
    output = controller.step(far, np.array([5.0, 3.0, 0.0]))
    assert output.stage is Stage.FORMING
    np.testing.assert_array_equal(output.commands[1], 0.0)
    assert output.commands[0, 0] < 0, "robot 1 is 0.2 m too far ahead: it backs up"


def test_a_formed_team_follows_the_leader_rigidly():
    controller = LeaderFollowerController(SQUARE, WEIGHTS, stage=Stage.CARRYING)
    output = controller.step(IN_SHAPE, np.array([1.5, 0.0, 0.0]))  # straight ahead, slow
    np.testing.assert_allclose(output.commands, np.tile(output.commands[0], (4, 1)), atol=1e-12)
    assert output.commands[0, 0] > 0


def test_bad_arguments_are_rejected_with_the_fix():
    with pytest.raises(ValueError, match=r"leader must be a robot index in 0\.\.3"):
        LeaderFollowerController(SQUARE, WEIGHTS, leader=4)
    with pytest.raises(ValueError, match="formation_weight must be finite and > 0"):
        WeightedQPController(SQUARE, WEIGHTS, formation_weight=0.0)
    with pytest.raises(ValueError, match="unknown controller 'pid'; choose one of hqp"):
        make_controller("pid", builtin_scenario("sim1"))
    baseline = NullSpaceController(SQUARE, WEIGHTS)
    baseline.step(IN_SHAPE, np.zeros(3))
    with pytest.raises(ValueError, match="poses must have shape"):
        baseline.step(IN_SHAPE[:3], np.zeros(3))


@pytest.mark.parametrize("name", [name for name in CONTROLLER_NAMES if name != "hqp"])
def test_baselines_share_the_tasks_and_stages_not_the_hqp_controller(name):
    baseline = make_controller(name, builtin_scenario("sim1"))
    assert TransportController not in type(baseline).__mro__
    assert isinstance(baseline, TeamController) and not hasattr(baseline, "track")
