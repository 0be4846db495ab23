"""The compiled descent's pieces against independent references: scipy, numpy, hand solutions."""

import numpy as np
import pytest
import scipy.linalg

from hqp_env.hqp import HQPSolver, Level, descent

TOL = 1e-6


@pytest.mark.parametrize("shape", [(1, 1), (3, 2), (2, 3), (6, 8), (8, 6), (13, 16)])
def test_svd_is_scipys_lapack_dgesdd(shape):
    M = np.random.default_rng(sum(shape)).standard_normal(shape)
    U, s, Vt = descent.svd(M)
    U_ref, s_ref, Vt_ref = scipy.linalg.svd(M, lapack_driver="gesdd")
    np.testing.assert_allclose(s, s_ref, rtol=1e-14)
    np.testing.assert_allclose(np.abs(U), np.abs(U_ref), atol=1e-12)  # signs may differ
    np.testing.assert_allclose(np.abs(Vt), np.abs(Vt_ref), atol=1e-12)
    assert Vt.flags.c_contiguous


@pytest.mark.parametrize("shape", [(0, 3), (3, 0), (0, 0)])
def test_svd_of_a_matrix_without_entries_is_identities(shape):
    U, s, Vt = descent.svd(np.zeros(shape))
    np.testing.assert_array_equal(U, np.eye(shape[0]))
    assert s.shape == (0,)
    np.testing.assert_array_equal(Vt, np.eye(shape[1]))


def test_rank_counts_singular_values_above_the_relative_tolerance():
    s = np.array([2.0, 1.0, 1e-9, 1e-11, 0.0])
    assert descent.rank(s, 1.0) == 3
    assert descent.rank(s, 1e3) == 2
    assert descent.rank(np.zeros(0), 1.0) == 0


def test_products_match_numpy():
    rng = np.random.default_rng(0)
    P, Q, v = rng.standard_normal((4, 5)), rng.standard_normal((5, 3)), rng.standard_normal(5)
    np.testing.assert_allclose(descent.times(P, v), P @ v, rtol=1e-14)
    np.testing.assert_allclose(descent.combination(v, Q), v @ Q, rtol=1e-14)
    np.testing.assert_allclose(descent.product(P, Q), P @ Q, rtol=1e-14)
    np.testing.assert_allclose(descent.times_transposed(P, P), P @ P.T, rtol=1e-14)
    assert descent.dot(v, v) == pytest.approx(v @ v, rel=1e-15)
    target = np.zeros((6, 6))
    descent.copy_block(target, Q)
    np.testing.assert_array_equal(target[:5, :3], Q)
    assert not target[5:].any() and not target[:, 3:].any()


def test_a_violated_level_without_free_directions_reports_its_least_violation():
    # Level 1 fixes x = (1, 2); level 2's x1 + x2 <= 1 cannot hold: w* = 2, x stays.
    top = Level(A=np.eye(2), b=np.array([1.0, 2.0]))
    low = Level(C=np.array([[1.0, 1.0]]), d=np.array([1.0]))
    result = HQPSolver().solve([top, low])
    assert result.success
    np.testing.assert_allclose(result.x, [1.0, 2.0], atol=TOL)
    assert result.levels[1].violation == pytest.approx(2.0, abs=TOL)
    assert result.levels[0].iterations == 0 and result.levels[1].iterations > 0


def test_the_minimum_norm_stage_under_a_kept_row_is_solved_by_piqp():
    # Only x1 >= 1 is asked: the minimum-norm point x = 0 breaks it, piqp gives (1, 0).
    result = HQPSolver().solve([Level(C=np.array([[-1.0, 0.0]]), d=np.array([-1.0]))])
    assert result.success
    np.testing.assert_allclose(result.x, [1.0, 0.0], atol=TOL)
    assert result.minimum_norm_iterations > 0


def test_a_violated_row_becomes_an_equality_for_the_levels_below():
    # x1 <= -1 conflicts with the hard x1 >= 0: x1 = 0 (w* = 1) is kept below, where
    # min ||x - (3, 3)|| moves x2 only.
    top = Level(C=np.array([[1.0, 0.0]]), d=np.array([-1.0]))
    low = Level(A=np.eye(2), b=np.array([3.0, 3.0]))
    result = HQPSolver().solve([top, low], G=np.array([[-1.0, 0.0]]), h=np.array([0.0]))
    assert result.success
    np.testing.assert_allclose(result.x, [0.0, 3.0], atol=TOL)
    assert result.levels[0].violation == pytest.approx(1.0, abs=TOL)
    assert result.levels[1].iterations == 0  # its closed-form step keeps x1 = 0


def test_a_piqp_step_below_a_fixed_direction_narrows_the_null_space_within_bounds():
    """Level 2's step is rank 1 in two free directions (make test reruns it bounds-checked)."""
    first = Level(A=np.array([[1.0, 0.0, 0.0]]), b=np.array([0.0]))
    capped = Level(
        A=np.array([[0.0, 1.0, 0.0]]),
        b=np.array([2.0]),
        C=np.array([[0.0, 1.0, 0.0]]),
        d=np.array([1.0]),
    )
    result = HQPSolver().solve([first, capped])
    assert result.success
    np.testing.assert_allclose(result.x, [0.0, 1.0, 0.0], atol=1e-7)
    assert result.levels[1].iterations > 0  # piqp took the capped step
