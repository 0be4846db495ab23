"""Property tests of the HQP solver on random problems (hypothesis draws the seeds and sizes)."""

from types import SimpleNamespace

import numpy as np
import piqp
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from hqp_env.hqp import HQPSolver, Level, PiqpBackend, piqp_backend

seeds = st.integers(min_value=0, max_value=2**32 - 1)
sizes = st.integers(min_value=2, max_value=8)
depths = st.integers(min_value=1, max_value=4)


def random_problem(rng, n_x, depth, inequalities=True):
    """Levels with random (possibly rank-deficient) objectives and soft inequalities that may
    conflict with the levels above, under hard box and general constraints that admit x = 0."""
    levels = []
    for _ in range(depth):
        m = int(rng.integers(1, n_x + 1))
        rank = int(rng.integers(1, m + 1))
        A = rng.standard_normal((m, rank)) @ rng.standard_normal((rank, n_x))
        b = 3.0 * rng.standard_normal(m)
        k = int(rng.integers(0, 4)) if inequalities else 0
        C = rng.standard_normal((k, n_x)) if k else None
        d = rng.uniform(-1.0, 1.0, k) if k else None
        levels.append(Level(A, b, C, d))
    if not inequalities:
        return levels, None, None
    bound = rng.uniform(0.5, 3.0, n_x)
    general = rng.standard_normal((2, n_x))
    G = np.vstack((np.eye(n_x), -np.eye(n_x), general))
    h = np.concatenate((bound, bound, rng.uniform(0.1, 2.0, 2)))
    return levels, G, h


def level_values(result, levels):
    return [(r.residual, r.violation) for r in result.levels[: len(levels)]]


@settings(max_examples=300, deadline=None)
@given(seed=seeds, n_x=sizes, depth=depths)
@example(seed=500232594, n_x=7, depth=2)  # a level-1 QP that only converges equilibrated
def test_no_lower_level_changes_a_higher_optimum_and_hard_constraints_hold(seed, n_x, depth):
    rng = np.random.default_rng(seed)
    levels, G, h = random_problem(rng, n_x, depth)
    solver = HQPSolver()
    full = solver.solve(levels, G, h)
    assert full.success, full.message
    assert np.all(G @ full.x <= h + 1e-7)
    for k in range(depth):
        truncated = solver.solve(levels[: k + 1], G, h)
        assert truncated.success, truncated.message
        top_residual, top_violation = truncated.levels[k].residual, truncated.levels[k].violation
        assert abs(full.levels[k].violation - top_violation) <= 1e-6 * (1.0 + top_violation)
        assert abs(full.levels[k].residual - top_residual) <= 1e-6 * (1.0 + top_residual)


@settings(max_examples=300, deadline=None)
@given(seed=seeds, n_x=sizes, depth=depths)
def test_without_inequalities_the_result_is_the_pseudo_inverse_cascade(seed, n_x, depth):
    rng = np.random.default_rng(seed)
    levels, _, _ = random_problem(rng, n_x, depth, inequalities=False)
    x = np.zeros(n_x)
    projector = np.eye(n_x)
    for level in levels:
        restricted = level.A @ projector
        inverse = pseudo_inverse(restricted, 1e-10 * np.abs(level.A).max())
        x = x + inverse @ (level.b - level.A @ x)
        projector = projector - inverse @ restricted
    result = HQPSolver().solve(levels)
    assert result.success
    np.testing.assert_allclose(result.x, x, atol=1e-7 * (1.0 + np.abs(x).max()))
    assert result.iterations == 0


def pseudo_inverse(M, cutoff):
    """Moore-Penrose inverse with singular values below the absolute ``cutoff`` taken as zero."""
    U, s, Vt = np.linalg.svd(M, full_matrices=False)
    kept = s > cutoff
    return Vt[kept].T @ (U[:, kept].T / s[kept, None])


def reference_optima(levels, G, h):
    """Each level's optimal (violation, residual) from plain full-space QPs (no null space, no
    closed form): an independent formulation of docs/method.md §6. The optima of the levels above
    are kept as A_j x = A_j x_j and C_j x <= d_j + w_j + 1e-8."""
    n_x = G.shape[1]
    eq_A, eq_b = np.zeros((0, n_x)), np.zeros(0)
    in_C, in_d = G, h
    optima = []
    for level in levels:
        w = np.zeros(0)
        if level.C is not None:
            k = level.C.shape[0]
            P = np.zeros((n_x + k, n_x + k))
            P[n_x:, n_x:] = np.eye(k)
            Gw = np.block([[level.C, -np.eye(k)], [in_C, np.zeros((in_C.shape[0], k))]])
            hw = np.concatenate((level.d, in_d))
            Aw = np.hstack((eq_A, np.zeros((eq_A.shape[0], k))))
            x = qp(P, np.zeros(n_x + k), Aw, eq_b, Gw, hw)[:n_x]
            w = np.maximum(level.C @ x - level.d, 0.0)
            in_C = np.vstack((in_C, level.C))
            in_d = np.concatenate((in_d, level.d + w + 1e-8))
        x = qp(level.A.T @ level.A, -level.A.T @ level.b, eq_A, eq_b, in_C, in_d)
        optima.append((float(np.linalg.norm(w)), float(np.linalg.norm(level.A @ x - level.b))))
        eq_A = np.vstack((eq_A, level.A))
        eq_b = np.concatenate((eq_b, level.A @ x))
    return optima


def qp(P, c, A, b, G, h):
    """min ½xᵀPx + cᵀx s.t. A x = b, G x <= h."""
    solver = piqp.DenseSolver()
    solver.settings.eps_abs = 1e-10
    solver.settings.eps_rel = 1e-11
    solver.settings.preconditioner_iter = 0
    has_eq = A.shape[0] > 0
    solver.setup(P, c, A if has_eq else None, b if has_eq else None, G, None, h)
    assert solver.solve() == piqp.PIQP_SOLVED
    return solver.result.x


# The reference's piqp runs (with rank-deficient equality constraints) fail on about 1 % of
# random problems, so this comparison runs on a fixed sample. The tolerance is wider than the
# solver's: a lower level's optimum moves with the higher optima it keeps, each found to the
# QP tolerance, by factors up to 1e4 on these random problems (measured over 3,000 of them:
# at most 8e-5 relative).
@settings(max_examples=100, deadline=None, derandomize=True)
@given(seed=seeds, n_x=sizes, depth=depths)
def test_level_optima_match_an_independent_full_space_formulation(seed, n_x, depth):
    rng = np.random.default_rng(seed)
    levels, G, h = random_problem(rng, n_x, depth)
    result = HQPSolver().solve(levels, G, h)
    assert result.success, result.message
    for report, (violation, residual) in zip(
        result.levels, reference_optima(levels, G, h), strict=True
    ):
        assert abs(report.violation - violation) <= 2e-4 * (1.0 + violation)
        assert abs(report.residual - residual) <= 2e-4 * (1.0 + residual)


# Degenerate problems (a free direction pinned by rows active on both sides, rows 1e-4 the
# size of the others) on which earlier versions of the solver stalled piqp or had it declare
# a feasible QP infeasible.
@pytest.mark.parametrize(
    ("seed", "n_x", "depth"),
    [
        (46320, 8, 2),
        (2170543, 6, 4),
        (290, 8, 4),
        (432655, 7, 4),
        (388, 3, 3),
        (1089822061, 8, 4),
        (3464, 3, 3),
        (200726, 2, 2),
        (1823493358, 6, 4),
        (509466342, 7, 2),
    ],
)
def test_degenerate_problems_found_by_the_property_tests_solve(seed, n_x, depth):
    levels, G, h = random_problem(np.random.default_rng(seed), n_x, depth)
    solver = HQPSolver()
    for k in range(depth):
        result = solver.solve(levels[: k + 1], G, h)
        assert result.success, result.message
        assert np.all(G @ result.x <= h + 1e-7)


def test_an_iteration_limited_solve_is_accepted_only_when_it_meets_the_kkt_conditions():
    backend = PiqpBackend()
    q = np.array([100.0, -3.0])

    def info(primal, dual, mu):
        return SimpleNamespace(primal_res=primal, dual_res=dual, mu=mu)

    limit = piqp.PIQP_MAX_ITER_REACHED
    assert backend._converged_without_gap(limit, info(1e-8, 1e-6, 1e-12), q)
    assert not backend._converged_without_gap(limit, info(1e-6, 1e-6, 1e-12), q)
    assert not backend._converged_without_gap(limit, info(1e-8, 1e-3, 1e-12), q)
    assert not backend._converged_without_gap(limit, info(1e-8, 1e-6, 1e-6), q)
    assert not backend._converged_without_gap(piqp.PIQP_NUMERICS, info(0.0, 0.0, 0.0), q)


def result_values(result):
    """Everything a solved result tells, copied: x, the reports, w* and the active hard rows."""
    reports = [(r.residual, r.violation, r.active.copy(), r.iterations) for r in result.levels]
    violations = [w.copy() for w in result.trace.violations]
    return result.x.copy(), reports, violations, result.active_hard.copy()


def test_a_solver_reused_across_problems_of_one_shape_gives_each_its_own_result():
    # Problems of one shape share the solver's arrays (a control loop's solves): each result
    # must equal a fresh solver's and stay as it was after the later solves.
    rng = np.random.default_rng(11)
    template, G, h = random_problem(rng, 5, 3)
    solver = HQPSolver()
    solved = []
    for _ in range(20):
        levels = [
            Level(
                rng.standard_normal(level.A.shape), 3.0 * rng.standard_normal(level.b.shape),
                None if level.C is None else rng.standard_normal(level.C.shape),
                None if level.d is None else rng.uniform(-1.0, 1.0, level.d.shape),
            )
            for level in template
        ]  # fmt: skip
        result = solver.solve(levels, G, h)
        assert result.success
        solved.append((levels, result, result_values(result)))
    assert sum(result.iterations > 0 for _, result, _ in solved) > 0, "some need piqp"
    for levels, result, values in solved:
        np.testing.assert_equal(result_values(result), values)
        np.testing.assert_equal(result_values(HQPSolver().solve(levels, G, h)), values)


def test_a_solve_started_within_a_solve_keeps_both_exact():
    """A backend that solves another problem of the same shape on the same solver, mid-solve."""
    rng = np.random.default_rng(2)
    template, G, h = random_problem(rng, 4, 3)

    def draw() -> list[Level]:
        return [
            Level(
                rng.standard_normal(level.A.shape),
                3.0 * rng.standard_normal(level.b.shape),
                None if level.C is None else rng.standard_normal(level.C.shape),
                None if level.d is None else rng.uniform(-1.0, 1.0, level.d.shape),
            )
            for level in template
        ]

    class NestingBackend(PiqpBackend):
        def solve(self, *qp):
            if self.pending is not None:
                inner, self.pending = self.pending, None
                self.inner_results.append((inner, solver.solve(inner, G, h)))
            return super().solve(*qp)

    backend = NestingBackend()
    backend.inner_results = []
    solver = HQPSolver(backend)
    for _ in range(10):
        levels, backend.pending = draw(), draw()
        result = solver.solve(levels, G, h)
        np.testing.assert_array_equal(result.x, HQPSolver().solve(levels, G, h).x)
    assert backend.inner_results  # some solves called piqp, and nested one
    for inner, result in backend.inner_results:
        np.testing.assert_array_equal(result.x, HQPSolver().solve(inner, G, h).x)


def test_a_qp_left_at_its_iteration_limit_is_solved_again_equilibrated(monkeypatch):
    levels, G, h = random_problem(np.random.default_rng(500232594), 7, 2)
    assert HQPSolver().solve(levels, G, h).success
    monkeypatch.setattr(piqp_backend, "RETRY_PRECONDITIONER_ITER", 0)  # the same QP again
    failed = HQPSolver().solve(levels, G, h)
    assert not failed.success
    assert "PIQP_MAX_ITER_REACHED" in failed.message
