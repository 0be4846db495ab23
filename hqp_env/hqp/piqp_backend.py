"""The one adapter to piqp: dense QPs, with a solver kept per problem shape and reused.

Every quirk of the backend lives here: piqp's objective is ½ zᵀPz + qᵀz, its inequalities are
two-sided (we pass only the upper side), and its dense solver is set up once per shape and then
updated in place, which saves its allocations when the same shape comes back every control
step.
"""

from __future__ import annotations

import time
from typing import NamedTuple

import numpy as np
import piqp

__all__ = ["RETRY_PRECONDITIONER_ITER", "PiqpBackend", "QPSolution", "QPSolveError"]


#: Ruiz equilibration passes of the second solve of a QP that stopped at its iteration limit.
RETRY_PRECONDITIONER_ITER = 10


class QPSolveError(RuntimeError):
    """piqp did not solve a QP; ``infeasible`` tells a primal infeasibility from other failures."""

    def __init__(self, status: piqp.Status) -> None:
        super().__init__(f"piqp returned {status.name}")
        self.status = status
        self.infeasible = status == piqp.PIQP_PRIMAL_INFEASIBLE


class QPSolution(NamedTuple):
    """A solved QP: the minimiser and piqp's iteration count."""

    x: np.ndarray
    iterations: int


class PiqpBackend:
    """Solves min ½ zᵀPz + qᵀz s.t. G z <= h with piqp's dense interior-point solver.

    Args:
        eps_abs: piqp's absolute tolerance on the primal and dual residuals.
        eps_rel: piqp's relative tolerance on the primal and dual residuals.
        eps_gap_abs: piqp's absolute tolerance on the duality gap.
        eps_gap_rel: piqp's relative tolerance on the duality gap. A lower level's optimum
            moves with the higher optima it keeps, so these are tight: a looser gap (1e-7)
            was measured to move lower levels' residuals by up to 6e-4 on random problems.
        max_iter: piqp's iteration limit for one QP.
        preconditioner_iter: piqp's Ruiz equilibration passes. Off by default: the QPs here are
            small and already scaled, and equilibration of a row whose slack is a few
            ``KEEP_SLACK`` (a free direction pinned by the levels above) drives piqp's
            multipliers to 1e10 and stops it converging, where the unscaled problem takes a
            handful of iterations. A QP that stops at ``max_iter`` without meeting the KKT
            conditions below is solved once more, equilibrated
            (``RETRY_PRECONDITIONER_ITER`` passes): a rare QP converges only so.
        eps_infeasible: piqp's tolerance on primal and dual infeasibility certificates.
            piqp's default, 1e-4, declares badly scaled but feasible QPs (a row 1e-4 the size
            of the others) infeasible.
        kkt_primal_tol: an iteration-limited solve is still accepted when its primal
            residual is below this, its dual residual below ``kkt_dual_tol`` times
            (1 + the largest cost-gradient entry) and its μ below ``kkt_complementarity_tol``
            (see ``_converged_without_gap``).
        kkt_dual_tol: see ``kkt_primal_tol``.
        kkt_complementarity_tol: see ``kkt_primal_tol``.
        max_cached_shapes: how many (variables, rows) shapes keep a set-up solver.

    With these defaults no solve failed on 13,000 random hierarchical problems (the generator
    of tests/test_hqp_properties.py); hypothesis later found one whose level-1 QP needs the
    equilibrated second solve (seed 500232594 of that generator, n_x = 7, two levels).

    Attributes:
        solve_seconds: wall time spent inside piqp's update, setup and solve calls [s],
            accumulated over the backend's life (for benchmarks; reset it freely).
        solve_count: number of QPs solved (a second, equilibrated solve is not counted apart).
    """

    def __init__(
        self,
        eps_abs: float = 1e-9,
        eps_rel: float = 1e-10,
        eps_gap_abs: float = 1e-9,
        eps_gap_rel: float = 1e-9,
        max_iter: int = 200,
        preconditioner_iter: int = 0,
        eps_infeasible: float = 1e-8,
        kkt_primal_tol: float = 5e-8,
        kkt_dual_tol: float = 1e-7,
        kkt_complementarity_tol: float = 1e-9,
        max_cached_shapes: int = 64,
    ) -> None:
        self._settings = {
            "eps_abs": eps_abs,
            "eps_rel": eps_rel,
            "eps_duality_gap_abs": eps_gap_abs,
            "eps_duality_gap_rel": eps_gap_rel,
            "max_iter": max_iter,
            "preconditioner_iter": preconditioner_iter,
            "eps_primal_inf": eps_infeasible,
            "eps_dual_inf": eps_infeasible,
        }
        self._max_cached = max_cached_shapes
        self.kkt_primal_tol = kkt_primal_tol
        self.kkt_dual_tol = kkt_dual_tol
        self.kkt_complementarity_tol = kkt_complementarity_tol
        self._solvers: dict[tuple[int, int], piqp.DenseSolver] = {}
        self.solve_seconds = 0.0
        self.solve_count = 0

    def solve(self, P: np.ndarray, q: np.ndarray, G: np.ndarray, h: np.ndarray) -> QPSolution:
        """Solve one QP; G may have zero rows.

        Raises:
            QPSolveError: if piqp does not return a solution.
        """
        key = (P.shape[0], G.shape[0])
        solver = self._solvers.get(key)
        start = time.perf_counter()
        if solver is None:
            solver = self._set_up_solver(P, q, G, h)
            if len(self._solvers) < self._max_cached:
                self._solvers[key] = solver
        elif G.shape[0]:  # positional: pybind11 resolves keywords at a cost
            solver.update(P, q, None, None, G, None, h)
        else:
            solver.update(P, q)
        status = solver.solve()
        solved = self._accepted(status, solver.result.info, q)
        if not solved and status == piqp.PIQP_MAX_ITER_REACHED:
            # On random problems a few QPs, with rows of very different scales, converge only
            # once equilibrated. Only those are solved again: every QP that converged unscaled
            # keeps its solution.
            solver = self._set_up_solver(P, q, G, h, RETRY_PRECONDITIONER_ITER)
            status = solver.solve()
            solved = self._accepted(status, solver.result.info, q)
        self.solve_seconds += time.perf_counter() - start
        self.solve_count += 1
        if not solved:
            raise QPSolveError(status)
        result = solver.result
        return QPSolution(result.x.copy(), int(result.info.iter))

    def _accepted(self, status: piqp.Status, info: piqp.Info, q: np.ndarray) -> bool:
        """Whether piqp solved the QP, or left it at its iteration limit converged all the same."""
        return status == piqp.PIQP_SOLVED or self._converged_without_gap(status, info, q)

    def _converged_without_gap(self, status: piqp.Status, info: piqp.Info, q: np.ndarray) -> bool:
        """Whether an iteration-limited solve meets the KKT conditions all the same.

        On a degenerate QP (more active rows than free directions, a feasible set a few
        ``KEEP_SLACK`` wide) piqp's multipliers grow to 1e8 and its duality gap, which
        multiplies them by the residual round-off, stalls far above its tolerance, although
        the iterate is primal feasible (to ``kkt_primal_tol``), stationary (to
        ``kkt_dual_tol`` relative to the cost gradient) and complementary (μ ≈ 0). Such an
        iterate is accepted: it is the exact optimum of a problem perturbed by its residuals.
        """
        gradient_scale = 1.0 + float(np.abs(q).max(initial=0.0))
        return (
            status == piqp.PIQP_MAX_ITER_REACHED
            and info.primal_res <= self.kkt_primal_tol
            and info.dual_res <= self.kkt_dual_tol * gradient_scale
            and info.mu <= self.kkt_complementarity_tol
        )

    def _set_up_solver(
        self,
        P: np.ndarray,
        q: np.ndarray,
        G: np.ndarray,
        h: np.ndarray,
        preconditioner_iter: int | None = None,
    ) -> piqp.DenseSolver:
        """A new dense solver with this backend's settings, set up for the QP.

        ``preconditioner_iter`` replaces the backend's Ruiz passes (for the second solve).
        """
        solver = piqp.DenseSolver()
        for name, value in self._settings.items():
            setattr(solver.settings, name, value)
        if preconditioner_iter is not None:
            solver.settings.preconditioner_iter = preconditioner_iter
        if G.shape[0]:
            solver.setup(P, q, None, None, G, None, h)
        else:
            solver.setup(P, q)
        return solver
