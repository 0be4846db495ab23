"""Hand-made hierarchical QPs whose lexicographic solutions are known in closed form."""

import numpy as np
import piqp
import pytest

from hqp_env.common.unicycle import unicycle_from_wheel_speeds, wheel_speeds
from hqp_env.control.tasks import wheel_limit_constraints
from hqp_env.hqp import HQPSolver, HQPStatus, Level, solve_hqp
from hqp_env.hqp.piqp_backend import QPSolveError

TOL = 1e-6


def row(*values):
    return np.array([values], dtype=float)


def vec(*values):
    return np.array(values, dtype=float)


def test_rank_deficient_first_level_keeps_its_optimum_and_lower_level_uses_the_rest():
    # x1 + x2 = 2 written twice (rank 1); then x1 = 3 in the remaining direction.
    top = Level(A=np.array([[1.0, 1.0], [2.0, 2.0]]), b=vec(2.0, 4.0))
    low = Level(A=row(1.0, 0.0), b=vec(3.0))
    result = solve_hqp([top, low])
    assert result.success
    np.testing.assert_allclose(result.x, [3.0, -1.0], atol=TOL)
    assert result.levels[0].residual < TOL
    assert result.levels[1].residual < TOL


def test_rank_deficient_level_alone_gives_the_minimum_norm_solution():
    result = solve_hqp([Level(A=np.array([[1.0, 1.0], [2.0, 2.0]]), b=vec(2.0, 4.0))])
    np.testing.assert_allclose(result.x, [1.0, 1.0], atol=TOL)


def test_conflicting_levels_the_higher_one_wins():
    top = Level(A=row(1.0, 0.0), b=vec(1.0))
    low = Level(A=np.eye(2), b=vec(2.0, 3.0))
    result = solve_hqp([top, low])
    np.testing.assert_allclose(result.x, [1.0, 3.0], atol=TOL)
    assert result.levels[0].residual < TOL
    np.testing.assert_allclose(result.levels[1].residual, 1.0, atol=TOL)


def test_active_hard_inequality_clips_the_objective():
    result = solve_hqp([Level(A=np.eye(2), b=vec(1.0, 1.0))], G=row(1.0, 0.0), h=vec(0.5))
    np.testing.assert_allclose(result.x, [0.5, 1.0], atol=TOL)
    assert result.active_hard.tolist() == [0]
    assert result.levels[0].iterations > 0


def test_soft_inequality_never_gives_way_to_the_objective_of_its_own_level():
    level = Level(A=row(1.0, 0.0), b=vec(5.0), C=row(1.0, 0.0), d=vec(1.0))
    result = solve_hqp([level])
    np.testing.assert_allclose(result.x, [1.0, 0.0], atol=TOL)
    assert result.levels[0].violation < TOL
    assert result.levels[0].active.tolist() == [0]


def test_infeasible_soft_inequality_takes_its_least_squares_violation():
    # Hard x1 >= 0 against the soft x1 <= -1: violation 1 at x1 = 0, whatever the objective
    # x1 = 5 of the same level wants; the next level still gets x2.
    top = Level(A=row(1.0, 0.0), b=vec(5.0), C=row(1.0, 0.0), d=vec(-1.0))
    low = Level(A=row(0.0, 1.0), b=vec(2.0))
    result = solve_hqp([top, low], G=row(-1.0, 0.0), h=vec(0.0))
    assert result.success
    np.testing.assert_allclose(result.x, [0.0, 2.0], atol=TOL)
    np.testing.assert_allclose(result.levels[0].violation, 1.0, atol=TOL)


def test_infeasible_soft_inequalities_share_the_violation_in_least_squares():
    # x1 >= 1 and x1 <= -1 in one level: the least-squares compromise is x1 = 0, w = (1, 1).
    level = Level(C=np.array([[-1.0, 0.0], [1.0, 0.0]]), d=vec(-1.0, -1.0))
    result = solve_hqp([level, Level(A=row(1.0, 1.0), b=vec(4.0))])
    np.testing.assert_allclose(result.x, [0.0, 4.0], atol=TOL)
    np.testing.assert_allclose(result.levels[0].violation, np.sqrt(2.0), atol=TOL)


def test_lower_level_inequality_does_not_disturb_a_higher_objective():
    top = Level(A=row(1.0, 0.0), b=vec(2.0))
    low = Level(C=row(1.0, 0.0), d=vec(1.0))
    result = solve_hqp([top, low])
    np.testing.assert_allclose(result.x, [2.0, 0.0], atol=TOL)
    np.testing.assert_allclose(result.levels[1].violation, 1.0, atol=TOL)


def test_saturated_wheel_limits_give_the_closest_feasible_unicycle_command():
    # One Husky asked for 3 m/s straight ahead and 1 rad/s: the wheels can give at most
    # 6 rad/s * r = 0.99 m/s. Level 1 wants v = 3, level 2 wants omega = 1. Level 1 is solved
    # first: v is pushed to the limit with both wheels at 6 rad/s, so omega must be 0.
    r, b = 0.1651, 0.5708
    G, h = wheel_limit_constraints(1, r, b, -6.0, 6.0)
    result = solve_hqp(
        [Level(A=row(1.0, 0.0), b=vec(3.0)), Level(A=row(0.0, 1.0), b=vec(1.0))], G, h
    )
    np.testing.assert_allclose(result.x, [6.0 * r, 0.0], atol=TOL)
    assert np.all(G @ result.x <= h + 1e-7)
    wheels = wheel_speeds(result.x.reshape(1, 2), r, b)
    np.testing.assert_allclose(wheels, [[6.0, 6.0]], atol=1e-5)
    # With the priorities swapped, omega = 1 is kept and v takes what is left.
    swapped = solve_hqp(
        [Level(A=row(0.0, 1.0), b=vec(1.0)), Level(A=row(1.0, 0.0), b=vec(3.0))], G, h
    )
    expected_v = r * 6.0 - 0.5 * b * 1.0
    np.testing.assert_allclose(swapped.x, [expected_v, 1.0], atol=TOL)
    right = unicycle_from_wheel_speeds(wheel_speeds(swapped.x.reshape(1, 2), r, b), r, b)
    np.testing.assert_allclose(right, swapped.x.reshape(1, 2), atol=1e-12)


def test_three_levels_each_in_the_null_space_of_those_above():
    # x1 + x2 + x3 = 3, then x1 - x2 = 1, then x3 = 5: x3 = 5, x1 + x2 = -2, x1 - x2 = 1.
    levels = [
        Level(A=row(1.0, 1.0, 1.0), b=vec(3.0)),
        Level(A=row(1.0, -1.0, 0.0), b=vec(1.0)),
        Level(A=row(0.0, 0.0, 1.0), b=vec(5.0)),
    ]
    result = solve_hqp(levels)
    np.testing.assert_allclose(result.x, [-0.5, -1.5, 5.0], atol=TOL)
    # A third-level inequality x3 <= 4 that conflicts with no higher level binds x3 there.
    with_bound = [
        *levels[:2],
        Level(A=row(0.0, 0.0, 1.0), b=vec(5.0), C=row(0.0, 0.0, 1.0), d=vec(4.0)),
    ]
    bounded = solve_hqp(with_bound)
    np.testing.assert_allclose(bounded.x, [0.0, -1.0, 4.0], atol=TOL)
    assert [lv.residual < TOL for lv in bounded.levels] == [True, True, False]


def test_minimum_norm_choice_among_optima_with_an_active_inequality():
    # x1 + x2 = 2 under the hard x1 <= 0.2, which cuts off the unconstrained minimum-norm
    # point (1, 1). Optimal set: x1 + x2 = 2 with x1 <= 0.2; its minimum-norm point: (0.2, 1.8).
    result = solve_hqp([Level(A=row(1.0, 1.0), b=vec(2.0))], G=row(1.0, 0.0), h=vec(0.2))
    np.testing.assert_allclose(result.x, [0.2, 1.8], atol=TOL)


def test_infeasible_hard_constraints_are_reported_not_raised():
    G = np.array([[1.0, 0.0], [-1.0, 0.0]])
    result = solve_hqp([Level(A=np.eye(2), b=vec(1.0, 1.0))], G, vec(-1.0, -1.0))
    assert not result.success
    assert result.status is HQPStatus.INFEASIBLE
    assert np.isnan(result.x).all()
    assert "piqp" in result.message


def test_a_piqp_failure_is_reported_as_failed(monkeypatch):
    solver = HQPSolver()

    def fail(*_args):
        raise QPSolveError(piqp.PIQP_MAX_ITER_REACHED)

    monkeypatch.setattr(solver.backend, "solve", fail)
    result = solver.solve([Level(A=np.eye(2), b=vec(1.0, 1.0))], G=row(1.0, 0.0), h=vec(0.0))
    assert result.status is HQPStatus.FAILED
    assert "MAX_ITER" in result.message


def test_solver_reuses_its_piqp_setup_when_the_shape_repeats():
    solver = HQPSolver()
    G, h = row(1.0, 0.0), vec(0.5)
    for target in (1.0, 2.0, 3.0):
        result = solver.solve([Level(A=np.eye(2), b=vec(target, target))], G, h)
        np.testing.assert_allclose(result.x, [0.5, target], atol=TOL)
    assert solver.backend.solve_count == 3
    assert len(solver.backend._solvers) == 1


@pytest.mark.parametrize(
    ("levels", "G", "h", "message"),
    [
        ([Level(A=np.eye(2))], None, None, "A and b"),
        ([Level(A=np.eye(2), b=np.ones(3))], None, None, "shapes"),
        (
            [Level(A=np.eye(2), b=np.ones(2)), Level(A=np.eye(3), b=np.ones(3))],
            None,
            None,
            "columns",
        ),
        ([Level(A=np.eye(2), b=np.array([1.0, np.nan]))], None, None, "NaN"),
        ([Level(A=np.eye(2), b=np.ones(2))], np.eye(3), np.ones(3), "columns"),
        ([], None, None, "number of variables"),
        (["not a level"], None, None, "must be a Level"),
    ],
)
def test_malformed_problems_raise_clear_errors(levels, G, h, message):
    with pytest.raises(ValueError, match=message):
        solve_hqp(levels, G, h)


def test_an_svd_failure_is_reported_as_failed(monkeypatch):
    import hqp_env.hqp.descent as descent

    def no_convergence(*_state):
        raise np.linalg.LinAlgError("SVD did not converge")  # what numba's LAPACK call raises

    monkeypatch.setattr(descent, "descend", no_convergence)
    result = solve_hqp([Level(A=np.eye(2), b=vec(1.0, 1.0))])
    assert result.status is HQPStatus.FAILED
    assert "level 0" in result.message and "SVD did not converge" in result.message
    assert np.isnan(result.x).all()


def test_a_decomposition_error_inside_the_compiled_descent_is_reported_as_failed():
    # Unchecked input with a NaN reaches LAPACK's SVD, which refuses it.
    level = Level(A=np.array([[1.0, np.nan]]), b=vec(1.0))
    result = HQPSolver().solve([level], check=False)
    assert result.status is HQPStatus.FAILED
    assert result.message.startswith("level 0: ")
    assert np.isnan(result.x).all()


def test_reports_describe_the_problem_as_solved_even_if_the_caller_edits_it_later():
    b = vec(1.0, 1.0)
    result = solve_hqp([Level(A=np.eye(2), b=b)])
    b[:] = 100.0
    assert result.levels[0].residual < TOL


def test_objectives_of_any_scale_keep_their_rank():
    for scale in (1e-9, 1.0, 1e200):
        result = solve_hqp([Level(A=scale * np.eye(2), b=scale * vec(1.0, 2.0))])
        assert result.success
        np.testing.assert_allclose(result.x, [1.0, 2.0], rtol=1e-12)


def test_rows_of_a_level_solved_by_piqp_bound_the_closed_form_steps_below():
    # Level 1 needs piqp (its own x1 <= 1 cuts its optimum x1 = 2) and leaves x2 free; level
    # 2's closed-form step x2 = 4 is then checked against the hard rows and level 1's row.
    top = Level(A=row(1.0, 0.0), b=vec(2.0), C=row(1.0, 0.0), d=vec(1.0))
    low = Level(A=row(1.0, 1.0), b=vec(5.0))
    G, h = np.vstack((np.eye(2), -np.eye(2))), np.full(4, 10.0)
    result = solve_hqp([top, low], G, h)
    np.testing.assert_allclose(result.x, [1.0, 4.0], atol=TOL)
    assert result.levels[0].iterations > 0 and result.levels[1].iterations == 0
    tight = solve_hqp([top, low], G, vec(10.0, 3.0, 10.0, 10.0))  # x2 <= 3: piqp again
    np.testing.assert_allclose(tight.x, [1.0, 3.0], atol=TOL)


def test_the_hard_rows_kept_between_solves_follow_the_callers_arrays():
    # Whatever happens to the caller's array between solves (unlocked, tightened and locked
    # again; a read-only view of a base that is tightened; edited in place), every solve
    # honours the values h has then: the unconstrained optimum (2, 2) must not pass a stale,
    # looser bound.
    solver = HQPSolver()
    level = [Level(A=np.eye(2), b=vec(2.0, 2.0))]
    G = np.eye(2)
    G.setflags(write=False)

    def solved(h):
        return solver.solve(level, G, h, check=False).x

    h = vec(3.0, 3.0)
    h.setflags(write=False)
    np.testing.assert_allclose(solved(h), [2.0, 2.0])
    h.setflags(write=True)
    h[:] = (1.0, 0.5)
    h.setflags(write=False)
    np.testing.assert_allclose(solved(h), [1.0, 0.5])
    base = vec(3.0, 3.0)
    view = base[:]
    view.setflags(write=False)
    np.testing.assert_allclose(solved(view), [2.0, 2.0])
    base[:] = (0.75, 0.5)
    np.testing.assert_allclose(solved(view), [0.75, 0.5])
    writable = vec(3.0, 3.0)
    np.testing.assert_allclose(solved(writable), [2.0, 2.0])
    writable[:] = (1.0, 1.0)
    np.testing.assert_allclose(solved(writable), [1.0, 1.0])
