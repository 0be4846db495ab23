"""The paper's controller on the kinematic simulator: forming, switching, carrying, avoiding."""

import numpy as np
import piqp
import pytest

from hqp_env import ControllerParams, Stage, TransportController
from hqp_env.common.unicycle import offset_points, wheel_speeds
from hqp_env.control.tasks import Proximity, wrap_angle
from hqp_env.control.team import TeamTasks
from hqp_env.hqp import HQPSolver
from hqp_env.hqp.piqp_backend import QPSolveError
from hqp_env.sim.kinematic_sim import KinematicSimulator, run_kinematic

SQUARE = np.array([[1.0, 1.0], [1.0, -1.0], [-1.0, -1.0], [-1.0, 1.0]])  # the 2 m square
FRONT = [0.5, 0.5, 0.0, 0.0]
# The commands are held over each period, so the offset points move on arcs the first-order
# task does not see: the inter-distance drift this causes in S2 scales with dt / formation_gain
# (measured: 9e-4 m at dt = 0.01 s, 4.7e-4 m at dt = 0.005 s with the default gains).
DT = 0.005


def perturbed_start(seed, spread=0.1):
    rng = np.random.default_rng(seed)
    l = ControllerParams().offset_length
    poses = np.column_stack((SQUARE[:, 0] - l, SQUARE[:, 1], np.zeros(4)))
    return poses + rng.normal(0.0, spread, (4, 3))


def within_wheel_limits(commands, params, tol=1e-6):
    wheels = wheel_speeds(commands.reshape(-1, 2), params.wheel_radius, params.track_width)
    return wheels.min() >= params.wheel_speed_min - tol and wheels.max() <= (
        params.wheel_speed_max + tol
    )


@pytest.mark.parametrize("heading", [np.pi / 2, np.pi])
def test_forms_switches_and_carries_the_square_ten_metres(heading):
    controller = TransportController(SQUARE, FRONT)
    simulator = KinematicSimulator(perturbed_start(seed=1), dt=DT)
    log = run_kinematic(controller, simulator, [10.0, 0.0, heading], duration=30.0)

    carrying = np.array([stage is Stage.CARRYING for stage in log.stages])
    assert not carrying[0], "starts in S1"
    assert np.abs(log.formation_errors[0]).max() > 0.05, "the start is really perturbed"
    switch = int(np.argmax(carrying))
    assert 0 < switch and carrying[switch:].all(), "switches to S2 once and stays there"
    assert np.linalg.norm(log.formation_errors[switch]) < 0.02
    settled = switch + round(1.0 / DT)
    assert np.abs(log.formation_errors[settled:]).max() < 1e-3
    assert within_wheel_limits(log.commands, controller.params)
    assert not log.fallbacks.any()
    final = log.navigation_errors[-1]
    assert np.hypot(final[0], final[1]) < 1e-3
    assert abs(final[2]) < np.radians(0.1)


def test_a_goal_heading_across_pi_turns_the_short_way():
    # From psi = 0 to psi = -179 deg and to +179 deg: the wrapped error turns the formation
    # through 179 deg either way, never through 181 deg.
    for goal_heading, sign in ((np.radians(-179.0), -1.0), (np.radians(179.0), 1.0)):
        controller = TransportController(SQUARE, FRONT, stage=Stage.CARRYING)
        l = controller.params.offset_length
        poses = np.column_stack((SQUARE[:, 0] - l, SQUARE[:, 1], np.zeros(4)))
        simulator = KinematicSimulator(poses, dt=0.02)
        log = run_kinematic(controller, simulator, [0.0, 0.0, goal_heading], duration=20.0)
        yaw = np.unwrap(log.navigation_errors[:, 2] + goal_heading)
        assert sign * yaw[-1] == pytest.approx(np.radians(179.0), abs=1e-3)
        assert np.all(sign * yaw >= -1e-6)


def test_team_avoidance_keeps_the_centroid_clear_of_an_obstacle_in_the_way():
    controller = TransportController(SQUARE, FRONT, stage=Stage.CARRYING)
    l = controller.params.offset_length
    poses = np.column_stack((SQUARE[:, 0] - l, SQUARE[:, 1], np.zeros(4)))
    center, radius = np.array([5.0, 0.3]), 0.5
    simulator = KinematicSimulator(poses, [center], [radius], dt=0.02)
    log = run_kinematic(controller, simulator, [10.0, 0.0, 0.0], duration=40.0, sensor_range=4.0)
    centroids = offset_points(log.poses.reshape(-1, 3), l).reshape(-1, 4, 2).mean(axis=1)
    team_clearance = np.linalg.norm(centroids - center, axis=1) - radius
    assert team_clearance.min() >= controller.team_safety_distance - 1e-3
    assert team_clearance.min() < controller.team_safety_distance + 0.05, "the row was active"
    assert log.clearances.min() >= controller.params.individual_safety_distance - 1e-3
    assert np.abs(log.formation_errors[round(1.0 / 0.02) :]).max() < 5e-3
    assert np.linalg.norm(log.navigation_errors[-1][:2]) < 0.05, "got past the obstacle"


def test_individual_avoidance_keeps_each_robot_clear_while_forming():
    # Robot 2 starts 1 m behind its place, and an obstacle stands where its place would be if
    # the others did not move (the paper's Fig. 10): forming must go round it.
    controller = TransportController(SQUARE, FRONT)
    l = controller.params.offset_length
    safety = controller.params.individual_safety_distance
    start = np.column_stack((SQUARE[:, 0] - l, SQUARE[:, 1], np.zeros(4)))
    start[2, 0] -= 1.0
    simulator = KinematicSimulator(start, [[-0.5, -1.0]], [0.5], dt=0.02)
    individual, _ = simulator.sense(l, sensor_range=3.0)
    first = controller.step(start, [0.0, 0.0, 0.0], individual)
    assert first.stage is Stage.FORMING
    assert first.result.levels[0].active.size, "the obstacle row binds from the first step"
    controller.reset()
    log = run_kinematic(controller, simulator, [0.0, 0.0, 0.0], duration=4.0, sensor_range=3.0)
    forming = np.array([stage is Stage.FORMING for stage in log.stages])
    assert not forming[-1], "the formation converges all the same"
    assert log.clearances[forming].min() >= safety - 1e-3


def test_stage_switch_has_hysteresis_and_returns_to_forming_on_a_large_error():
    controller = TransportController(SQUARE, FRONT, stage=Stage.CARRYING)
    l = controller.params.offset_length
    poses = np.column_stack((SQUARE[:, 0] - l, SQUARE[:, 1], np.zeros(4)))
    goal = [5.0, 0.0, 0.0]
    nudged = poses.copy()
    nudged[0, 0] += 0.05  # error above carry_threshold, below reform_threshold
    assert controller.step(nudged, goal).stage is Stage.CARRYING
    nudged[0, 0] += 0.2  # now above reform_threshold
    output = controller.step(nudged, goal)
    assert output.stage is Stage.FORMING
    assert output.formation_error > controller.params.reform_threshold
    assert len(output.result.levels) == 1, "S1 has the formation level only"
    back = poses.copy()
    back[0, 0] += 0.05
    assert controller.step(back, goal).stage is Stage.FORMING, "no chattering back to S2"
    assert controller.step(poses, goal).stage is Stage.CARRYING


def test_solver_failure_falls_back_to_the_safe_zero_command(monkeypatch):
    controller = TransportController(SQUARE, FRONT, stage=Stage.CARRYING)
    l = controller.params.offset_length
    poses = np.column_stack((SQUARE[:, 0] - l, SQUARE[:, 1], np.zeros(4)))

    def fail(*_args):
        raise QPSolveError(piqp.PIQP_NUMERICS)

    monkeypatch.setattr(controller.solver.backend, "solve", fail)
    output = controller.step(poses, [20.0, 0.0, 0.0])  # far goal: wheels saturate, piqp needed
    assert output.fallback
    assert not output.result.success
    np.testing.assert_array_equal(output.commands, np.zeros((4, 2)))


def test_minimally_rigid_edges_carry_a_large_team():
    n = 12
    angles = 2 * np.pi * np.arange(n) / n
    shape = 3.0 * np.column_stack((np.cos(angles), np.sin(angles)))
    weights = np.zeros(n)
    weights[0] = 1.0
    controller = TransportController(shape, weights, edges="minimal", stage=Stage.CARRYING)
    assert controller.formation.edges.shape[0] == 2 * n - 3
    l = controller.params.offset_length
    poses = np.column_stack((shape[:, 0] - l, shape[:, 1], np.zeros(n)))
    simulator = KinematicSimulator(poses, dt=0.01)
    log = run_kinematic(controller, simulator, [3.0, 2.0, 0.3], duration=20.0)
    full = TransportController(shape, weights)  # check every pair, not only the edges used
    final_points = offset_points(log.poses[-1], l)
    assert np.abs(full.formation.evaluate(final_points)[1]).max() < 1e-3
    assert np.abs(log.navigation_errors[-1]).max() < 1e-3
    assert within_wheel_limits(log.commands, controller.params)


def test_an_svd_failure_also_falls_back_to_the_zero_command(monkeypatch):
    import hqp_env.hqp.descent as descent

    def no_convergence(*_state):
        raise np.linalg.LinAlgError("SVD did not converge")  # what numba's LAPACK call raises

    monkeypatch.setattr(descent, "descend", no_convergence)
    controller = TransportController(SQUARE, FRONT, stage=Stage.CARRYING)
    output = controller.step(perturbed_start(seed=0, spread=0.0), [1.0, 0.0, 0.0])
    assert output.fallback and not output.result.success
    np.testing.assert_array_equal(output.commands, np.zeros((4, 2)))


def test_commands_are_the_callers_to_keep():
    controller = TransportController(SQUARE, FRONT, stage=Stage.CARRYING)
    output = controller.step(perturbed_start(seed=0, spread=0.0), [1.0, 0.0, 0.0])
    x = output.result.x.copy()
    output.commands[:] = 0.0
    np.testing.assert_array_equal(output.result.x, x)
    assert not controller.wheel_limits[0].flags.writeable


def carrying_square(obstacle=None):
    """An exact square in S2 heading for (5, 0), with an obstacle's readings if given."""
    controller = TransportController(SQUARE, FRONT, stage=Stage.CARRYING)
    l = controller.params.offset_length
    poses = np.column_stack((SQUARE[:, 0] - l, SQUARE[:, 1], np.zeros(4)))
    individual = team = None
    if obstacle is not None:
        simulator = KinematicSimulator(poses, [obstacle[0]], [obstacle[1]], dt=0.02)
        individual, team = simulator.sense(l, sensor_range=5.0)
    output = controller.step(poses, [5.0, 0.0, 0.0], individual, team)
    return controller, output


def test_track_of_the_hqp_command_is_the_hqp_command_even_without_the_shortcut():
    controller, output = carrying_square(obstacle=([3.0, 0.5], 0.4))
    assert controller.track(output, output.commands) is output
    nudged = output.commands + 1e-12
    tracked = controller.track(output, nudged)
    np.testing.assert_allclose(tracked.commands, output.commands, atol=1e-9)


def test_track_follows_a_reference_that_keeps_the_formation():
    controller, output = carrying_square()
    forward = np.tile([0.3, 0.0], (4, 1))  # a rigid translation of the square
    tracked = controller.track(output, forward)
    np.testing.assert_allclose(tracked.commands, forward, atol=1e-9)


def test_track_keeps_the_formation_wheel_limits_and_team_row_against_any_reference():
    controller, output = carrying_square(obstacle=([3.2, 0.0], 0.5))
    formation = output.levels[0]
    team = output.levels[1]
    assert team.C is not None, "the obstacle is sensed by the team"
    hqp_residual = np.linalg.norm(formation.A @ output.commands.ravel() - formation.b)
    rng = np.random.default_rng(3)
    for _ in range(20):
        reference = output.commands + rng.normal(0.0, 2.0, output.commands.shape)
        tracked = controller.track(output, reference)
        assert not tracked.fallback
        u = tracked.commands.ravel()
        assert np.linalg.norm(formation.A @ u - formation.b) <= hqp_residual + 1e-7
        assert within_wheel_limits(tracked.commands, controller.params)
        hqp_violation = np.maximum(team.C @ output.commands.ravel() - team.d, 0).max()
        assert np.maximum(team.C @ u - team.d, 0).max() <= hqp_violation + 1e-7


def test_track_rejects_a_bad_reference():
    controller, output = carrying_square()
    with pytest.raises(ValueError, match="shape \\(4, 2\\)"):
        controller.track(output, np.zeros(8))
    with pytest.raises(ValueError, match="finite"):
        controller.track(output, np.full((4, 2), np.nan))


def reference_stack(controller, poses, goal, individual, team):
    """The stack of a step built with numpy from the tasks' maths, independently of the kernels."""
    p, n = controller.params, controller.n
    l = p.offset_length
    points = poses[:, :2] + l * np.column_stack((np.cos(poses[:, 2]), np.sin(poses[:, 2])))
    jx = np.zeros((2 * n, 2 * n))
    for i, theta in enumerate(poses[:, 2]):
        c, s = np.cos(theta), np.sin(theta)
        jx[2 * i : 2 * i + 2, 2 * i : 2 * i + 2] = [[c, -l * s], [s, l * c]]
    jf = np.zeros((len(controller.formation.edges), 2 * n))
    error = []
    for row, ((i, j), desired) in enumerate(
        zip(controller.formation.edges, controller.formation.desired_distances, strict=True)
    ):
        gap = points[j] - points[i]
        jf[row, 2 * i : 2 * i + 2], jf[row, 2 * j : 2 * j + 2] = (
            -gap / np.hypot(*gap),
            gap / np.hypot(*gap),
        )
        error.append(np.hypot(*gap) - desired)
    w = controller.navigation.heading_weights - 1.0 / n
    s = w @ points
    jn = np.zeros((3, 2 * n))
    jn[0, 0::2], jn[1, 1::2] = 1.0 / n, 1.0 / n
    jn[2, 0::2], jn[2, 1::2] = -w * s[1] / (s @ s), w * s[0] / (s @ s)
    heading = np.arctan2(s[1], s[0]) - controller.navigation.reference_heading - goal[2]
    navigation_error = [*(points.mean(axis=0) - goal[:2]), wrap_angle(heading)]
    gains = np.array([p.position_gain, p.position_gain, p.heading_gain])
    individual_rows = np.zeros((len(individual), 2 * n))
    for row, (owner, normal) in enumerate(zip(individual.owners, individual.normals, strict=True)):
        individual_rows[row, 2 * owner : 2 * owner + 2] = -normal
    team_rows = np.tile(-team.normals / n, (1, n))
    return {
        "formation": (jf @ jx, -p.formation_gain * np.array(error)),
        "individual": (
            individual_rows @ jx,
            p.individual_avoidance_gain * (individual.distances - p.individual_safety_distance),
        ),
        "navigation": (jn @ jx, -gains * navigation_error),
        "team": (
            team_rows @ jx,
            p.team_avoidance_gain * (team.distances - controller.team_safety_distance),
        ),
    }


@pytest.mark.parametrize("stage", [Stage.FORMING, Stage.CARRYING])
def test_the_step_solves_the_stack_of_the_tasks_with_the_stages_obstacle_rows(stage):
    controller = TransportController(SQUARE, FRONT, stage=stage)
    poses = perturbed_start(seed=4, spread=0.02 if stage is Stage.CARRYING else 0.3)
    l = controller.params.offset_length
    simulator = KinematicSimulator(poses, [[0.3, 2.0], [2.5, 0.0]], [0.5, 0.4], dt=0.02)
    individual, team = simulator.sense(l, sensor_range=5.0)
    assert len(individual) and len(team)
    goal = np.array([4.0, 1.0, 2.5])
    expected = reference_stack(controller, poses, goal, individual, team)
    output = controller.step(poses, goal, individual, team)
    assert output.stage is stage
    if stage is Stage.FORMING:
        pairs = [expected["formation"] + expected["individual"]]
    else:
        pairs = [expected["formation"], expected["navigation"] + expected["team"]]
    assert len(output.levels) == len(pairs)
    for level, arrays in zip(output.levels, pairs, strict=True):
        present = [array for array in level if array is not None]  # S2's formation has no C
        for got, want in zip(present, arrays, strict=True):
            np.testing.assert_allclose(got, want, rtol=0.0, atol=1e-14)


@pytest.mark.parametrize("stage", [Stage.FORMING, Stage.CARRYING])
@pytest.mark.parametrize("sensed", [True, False])
def test_the_steps_result_is_the_public_solve_of_its_stack(stage, sensed):
    # The step hands the solver its stack already flattened: every stack shape it builds (with
    # and without avoidance rows) must solve as HQPSolver.solve solves the output's levels.
    controller = TransportController(SQUARE, FRONT, stage=stage)
    poses = perturbed_start(seed=4, spread=0.02 if stage is Stage.CARRYING else 0.3)
    individual = team = None
    if sensed:
        simulator = KinematicSimulator(poses, [[0.3, 2.0], [2.5, 0.0]], [0.5, 0.4], dt=0.02)
        individual, team = simulator.sense(controller.params.offset_length, sensor_range=5.0)
    output = controller.step(poses, [4.0, 1.0, 2.5], individual, team)
    assert output.stage is stage
    assert any(level.C is not None for level in output.levels) is sensed
    expected = HQPSolver().solve(output.levels, *controller.wheel_limits)
    np.testing.assert_array_equal(output.result.x, expected.x)
    assert output.result.iterations == expected.iterations
    for got, want in zip(output.result.levels, expected.levels, strict=True):
        assert (got.residual, got.violation, got.iterations) == (
            want.residual, want.violation, want.iterations,
        )  # fmt: skip
        np.testing.assert_array_equal(got.active, want.active)


@pytest.mark.parametrize("stage", [Stage.FORMING, Stage.CARRYING])
def test_the_steps_levels_are_those_of_the_tasks_level_methods(stage):
    controller = TransportController(SQUARE, FRONT, stage=stage)
    tasks = TeamTasks(SQUARE, FRONT)
    poses = perturbed_start(seed=5, spread=0.02 if stage is Stage.CARRYING else 0.3)
    simulator = KinematicSimulator(poses, [[0.0, 2.2]], [0.5], dt=0.02)
    individual, team = simulator.sense(controller.params.offset_length, sensor_range=5.0)
    assert len(individual) and len(team)
    goal = [3.0, -1.0, -2.0]
    output = controller.step(poses, goal, individual, team)
    state = tasks.observe(poses, goal)
    assert controller.stage is output.stage is stage
    assert state.error_norm == output.formation_error
    if stage is Stage.FORMING:
        levels = [tasks.formation_level(state, individual)]
    else:
        levels = [tasks.formation_level(state), tasks.navigation_level(state, team)]
    for got, want in zip(output.levels, levels, strict=True):
        for a, b in zip(got, want, strict=True):
            assert (a is None and b is None) or np.array_equal(a, b)


def test_each_step_has_its_own_stack():
    controller = TransportController(SQUARE, FRONT, stage=Stage.CARRYING)
    first = controller.step(perturbed_start(seed=6), [1.0, 0.0, 0.0])
    kept = [array.copy() for level in first.levels for array in level if array is not None]
    controller.step(perturbed_start(seed=7), [2.0, 1.0, 1.0])
    now = [array for level in first.levels for array in level if array is not None]
    for before, after in zip(kept, now, strict=True):
        np.testing.assert_array_equal(before, after)


def test_readings_of_the_wrong_kind_are_rejected_in_either_stage():
    controller = TransportController(SQUARE, FRONT, stage=Stage.CARRYING)
    poses = perturbed_start(seed=0, spread=0.0)
    simulator = KinematicSimulator(poses, [[0.0, 2.2]], [0.5], dt=0.02)
    individual, team = simulator.sense(controller.params.offset_length, sensor_range=5.0)
    with pytest.raises(ValueError, match="pass them as `individual`"):
        controller.step(poses, [0.0, 0.0, 0.0], individual, individual)
    with pytest.raises(ValueError, match="needs readings with owners"):
        controller.step(poses, [0.0, 0.0, 0.0], team, team)
    stranger = Proximity(individual.points, individual.distances, individual.normals,
                         np.full(len(individual), 4))  # fmt: skip
    with pytest.raises(ValueError, match=r"owners must be robot indices in 0..3"):
        controller.step(poses, [0.0, 0.0, 0.0], stranger, team)
