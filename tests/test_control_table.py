"""Table I as data: the controller builds each stage's stack from the table it is given."""

import numpy as np
import pytest

from hqp_env import Stage, TransportController
from hqp_env.control.table import TABLE_I, TaskLevel, checked_table
from hqp_env.control.team import TeamTasks
from hqp_env.hqp import solve_hqp
from hqp_env.sim.kinematic_sim import KinematicSimulator

SQUARE = np.array([[0.7, 0.7], [-0.7, 0.7], [-0.7, -0.7], [0.7, -0.7]])
FRONT = np.array([0.5, 0.0, 0.0, 0.5])
GOAL = np.array([4.0, 0.0, 0.3])

# Team avoidance raised above the navigation, into a level of its own: three levels in S2.
THREE_LEVELS = {
    **TABLE_I,
    Stage.CARRYING: (
        TaskLevel("formation"),
        TaskLevel(None, ("team",)),
        TaskLevel("navigation"),
    ),
}


def sensed_state(seed=0):
    """Poses near the square with an obstacle between the team and its goal, and readings."""
    rng = np.random.default_rng(seed)
    poses = np.column_stack((SQUARE[:, 0] - 0.2, SQUARE[:, 1], np.zeros(4)))
    poses += rng.normal(0.0, 0.01, poses.shape)
    simulator = KinematicSimulator(poses, [[2.6, 0.2]], [0.5], dt=0.05)
    individual, team = simulator.sense(0.2, sensor_range=6.0)
    assert len(team) and len(individual)
    return poses, individual, team


def test_table_i_is_the_papers():
    assert TABLE_I[Stage.FORMING] == (TaskLevel("formation", ("individual",)),)
    assert TABLE_I[Stage.CARRYING] == (TaskLevel("formation"), TaskLevel("navigation", ("team",)))


def test_a_third_level_is_one_line_of_the_table():
    poses, individual, team = sensed_state()
    controller = TransportController(SQUARE, FRONT, stage=Stage.CARRYING, table=THREE_LEVELS)
    output = controller.step(poses, GOAL, individual, team)
    assert len(output.levels) == 3
    formation, avoidance, navigation = output.levels
    tasks = TeamTasks(SQUARE, FRONT)
    state = tasks.observe(poses, GOAL)
    want_formation = tasks.formation_level(state)
    want_navigation = tasks.navigation_level(state, team)
    np.testing.assert_array_equal(formation.A, want_formation.A)
    assert avoidance.A is None and avoidance.b is None
    np.testing.assert_array_equal(avoidance.C, want_navigation.C)
    np.testing.assert_array_equal(avoidance.d, want_navigation.d)
    np.testing.assert_array_equal(navigation.A, want_navigation.A)
    assert navigation.C is None
    # The stack is solved as the general solver solves it.
    reference = solve_hqp(output.levels, *controller.wheel_limits)
    np.testing.assert_allclose(output.commands.ravel(), reference.x, atol=1e-9)
    # The team rows hold at their own level, above the navigation.
    assert np.all(avoidance.C @ output.commands.ravel() <= avoidance.d + 1e-7)


def test_team_rows_of_their_own_above_the_navigation_give_the_papers_command():
    # In the solver an inequality never gives way to the objective of its own level, so
    # raising the team rows to a level of their own changes the stack, not the command.
    poses, individual, team = sensed_state()
    paper = TransportController(SQUARE, FRONT, stage=Stage.CARRYING)
    three = TransportController(SQUARE, FRONT, stage=Stage.CARRYING, table=THREE_LEVELS)
    a = paper.step(poses, GOAL, individual, team)
    b = three.step(poses, GOAL, individual, team)
    assert len(a.levels) == 2 and len(b.levels) == 3
    np.testing.assert_allclose(a.commands, b.commands, atol=1e-7)


def test_a_level_of_inequalities_without_readings_is_empty_and_harmless():
    poses, individual, _ = sensed_state()
    three = TransportController(SQUARE, FRONT, stage=Stage.CARRYING, table=THREE_LEVELS)
    paper = TransportController(SQUARE, FRONT, stage=Stage.CARRYING)
    got = three.step(poses, GOAL, individual, None)
    np.testing.assert_allclose(got.commands, paper.step(poses, GOAL, individual, None).commands)
    assert got.levels[1].C is None and not got.fallback


def test_a_moved_task_is_read_from_the_table_and_track_keeps_the_levels_above():
    poses, individual, team = sensed_state()
    # S1 with the individual avoidance above the formation, in a level of its own.
    table = {**TABLE_I, Stage.FORMING: (TaskLevel(None, ("individual",)), TaskLevel("formation"))}
    controller = TransportController(SQUARE, FRONT, table=table)
    output = controller.step(poses, GOAL, individual, team)
    assert output.stage is Stage.FORMING and len(output.levels) == 2
    assert output.levels[0].A is None and output.levels[1].C is None
    tracked = controller.track(output, output.commands + 0.05)
    assert len(tracked.levels) == 3  # S1 has no navigation: the reference comes last
    np.testing.assert_array_equal(tracked.levels[0].C, output.levels[0].C)


def test_two_sets_on_one_level_are_stacked():
    poses, individual, team = sensed_state()
    table = {**TABLE_I, Stage.CARRYING: (TaskLevel("formation", ("individual", "team")),)}
    controller = TransportController(SQUARE, FRONT, stage=Stage.CARRYING, table=table)
    (level,) = controller.step(poses, GOAL, individual, team).levels
    assert level.C.shape[0] == len(individual) + len(team)


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: TaskLevel("speed"), "task must be one of"),
        (lambda: TaskLevel("formation", ("walls",)), "each of \\('individual', 'team'\\)"),
        (lambda: TaskLevel("formation", ("team", "team")), "at most once"),
        (lambda: TaskLevel(None), "needs a task, inequalities or both"),
        (lambda: checked_table({Stage.FORMING: TABLE_I[Stage.FORMING]}), "maps each of"),
        (lambda: checked_table({**TABLE_I, Stage.CARRYING: ()}), "non-empty sequence"),
        (lambda: checked_table({**TABLE_I, Stage.CARRYING: ("formation",)}), "of TaskLevel"),
    ],
)
def test_bad_tables_are_clear_errors(make, message):
    with pytest.raises(ValueError, match=message):
        make()
