"""Levels as row blocks of one stacked system: the levels they stand for, solved the same."""

import numpy as np
import pytest

from hqp_env.hqp import BlockLevels, HQPSolver, Level

N_X = 5


def stacked(bounds, seed=0):
    """Random rows and targets for blocks of these bounds."""
    rng = np.random.default_rng(seed)
    return rng.standard_normal((bounds[-1], N_X)), rng.standard_normal(bounds[-1])


def test_levels_are_views_of_their_blocks():
    bounds = (0, 3, 5, 7, 8)
    rows, targets = stacked(bounds)
    levels = BlockLevels(rows, targets, bounds, ((0, ()), (2, (3,)), (None, (1,))))
    assert len(levels) == 3
    first, second, third = levels
    assert first.C is None and first.d is None
    np.testing.assert_array_equal(first.A, rows[0:3])
    np.testing.assert_array_equal(first.b, targets[0:3])
    np.testing.assert_array_equal(second.A, rows[5:7])
    np.testing.assert_array_equal(second.C, rows[7:8])
    np.testing.assert_array_equal(second.d, targets[7:8])
    assert third.A is None and third.b is None
    np.testing.assert_array_equal(third.C, rows[3:5])
    assert np.shares_memory(second.C, rows)
    tail = levels[1:]
    assert isinstance(tail, tuple) and len(tail) == 2
    for got, want in zip(tail, (second, third), strict=True):
        for a, b in zip(got, want, strict=True):
            assert (a is None and b is None) or np.array_equal(a, b)


def test_sets_without_rows_are_left_out_and_several_are_stacked():
    bounds = (0, 2, 2, 4, 6)  # block 1 has no rows
    rows, targets = stacked(bounds)
    (alone,) = BlockLevels(rows, targets, bounds, ((0, (1,)),))
    assert alone.C is None and alone.d is None
    (both,) = BlockLevels(rows, targets, bounds, ((0, (3, 1, 2)),))
    np.testing.assert_array_equal(both.C, np.vstack([rows[4:6], rows[2:4]]))
    np.testing.assert_array_equal(both.d, np.concatenate([targets[4:6], targets[2:4]]))


PLANS = [
    ((0, (1,)),),
    ((0, ()), (2, (3,))),
    ((0, ()), (None, (3,)), (2, ())),
    ((2, (1, 3)), (0, ())),
]


@pytest.mark.parametrize("plan", PLANS)
@pytest.mark.parametrize("bounds", [(0, 3, 5, 7, 9), (0, 3, 3, 5, 5), (0, 2, 6, 8, 8)])
@pytest.mark.parametrize("with_hard", [True, False])
def test_the_solver_solves_block_levels_as_the_levels_they_stand_for(plan, bounds, with_hard):
    rows, targets = stacked(bounds, seed=sum(bounds) + len(plan))
    # Inequalities that bind (some piqp levels) and hard limits |x_i| <= 1.
    targets[bounds[1] : bounds[2]] -= 1.0
    G = np.vstack([np.eye(N_X), -np.eye(N_X)]) if with_hard else None
    h = np.ones(2 * N_X) if with_hard else None
    blocks = BlockLevels(rows, targets, bounds, plan)
    levels = tuple(blocks)
    solver = HQPSolver()
    for _ in range(2):  # the second time from the cached row order and workspace
        got = solver.solve(blocks, G, h, check=False)
        want = HQPSolver().solve(levels, G, h, check=False)
        assert got.status is want.status
        np.testing.assert_array_equal(got.x, want.x)
        for mine, theirs in zip(got.levels, want.levels, strict=True):
            assert mine.residual == theirs.residual
            assert mine.violation == theirs.violation
            np.testing.assert_array_equal(mine.active, theirs.active)
            assert mine.iterations == theirs.iterations
        checked = HQPSolver().solve(blocks, G, h)  # check=True: the levels, validated
        np.testing.assert_array_equal(checked.x, want.x)


def test_block_levels_of_one_plan_and_other_bounds_are_stacked_by_their_own_bounds():
    solver = HQPSolver()
    plan = ((0, ()), (2, (3,)))
    for bounds in [(0, 3, 5, 7, 9), (0, 3, 4, 6, 9), (0, 3, 5, 7, 9), (0, 3, 3, 5, 8)]:
        rows, targets = stacked(bounds, seed=bounds[2])
        blocks = BlockLevels(rows, targets, bounds, plan)
        got = solver.solve(blocks, check=False)
        want = HQPSolver().solve(tuple(blocks), check=False)
        np.testing.assert_array_equal(got.x, want.x)


def test_a_level_stands_for_its_blocks_in_a_result_trace():
    bounds = (0, 2, 4, 5, 6)
    rows, targets = stacked(bounds)
    blocks = BlockLevels(rows, targets, bounds, ((0, (1,)), (2, (3,))))
    result = HQPSolver().solve(blocks, check=False)
    assert result.success
    assert len(result.levels) == 2
    residual = np.linalg.norm(rows[0:2] @ result.x - targets[0:2])
    assert result.levels[0].residual == pytest.approx(residual, rel=1e-12)
    assert isinstance(blocks[0], Level)
    assert "plan" in repr(blocks)


@pytest.mark.parametrize(
    ("bounds", "plan", "message"),
    [
        ((0, 3, 9), ((0, ()),), "must rise from 0 to the 8 rows"),
        ((1, 3, 8), ((0, ()),), "must rise from 0"),
        ((0, 5, 3, 8), ((0, ()),), "must rise"),
        ((0, 3, 8), ((2, ()),), "level 0 names blocks (2,)"),
        ((0, 3, 8), ((0, ()), (None, (0, 5))), "level 1 names blocks (0, 5)"),
    ],
)
@pytest.mark.parametrize("check", [True, False])
def test_bounds_or_a_plan_that_do_not_fit_the_rows_are_clear_errors(bounds, plan, message, check):
    rows, targets = stacked((0, 8))
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        HQPSolver().solve(BlockLevels(rows, targets, bounds, plan), check=check)
