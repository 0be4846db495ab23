r"""Hierarchical QP with soft inequalities, solved level by level in the null space above.

Levels k = 1..K, in priority order, each "minimise ||A_k x - b_k||² subject to C_k x <= d_k"
(paper eq. 23), and hard constraints G x <= h at every level (method.md section 6). Level k
works on the set the levels above leave:

.. math::
    x = \bar x + N z, \qquad C_S x \le d_S, \qquad G x \le h,

where \bar x is the optimum so far, the columns of N (orthonormal) span the directions that
keep every objective above (A_j x = A_j \bar x, exact even for rank-deficient A_j) and C_S
are the inequalities above that hold. Within the level, first the least-squares violation

.. math:: w^*_k = \arg\min_{z, w} \|w\|^2 \;\text{s.t.}\; C_k x - w \le d_k

is settled (zero whenever the inequalities can hold). w* is unique and every minimiser has
C_i x = d_i + w*_i on each violated row, so those rows join the equalities (N shrinks to their
null space) and the rows that hold join C_S: this is C_k x <= d_k + w*_k of method.md, without
the degenerate, zero-width inequality sets that stall an interior-point solver. Then
||A_k x - b_k||² is minimised. So an inequality never gives way to the objective of its own
level, and an infeasible one degrades to its least-squares violation. After the last level a
final stage picks the minimum-norm x among all optima (the paper's pseudo-inverse).

Closed form first: the unconstrained least-squares step z = (A_k N)^+ (b_k - A_k \bar x) (the
minimum-norm choice) is the level's exact optimum whenever it satisfies every kept inequality
and the level's own, since the constrained optimum cannot do better. piqp is called only when
it does not; without active inequalities the result is exactly the paper's pseudo-inverse
cascade.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
from scipy.linalg import blas, lapack

from hqp_env.hqp.piqp_backend import PiqpBackend, QPSolveError
from hqp_env.hqp.problem import Level, validated_problem
from hqp_env.hqp.result import HQPResult, HQPStatus, SolveTrace

__all__ = ["HQPSolver", "solve_hqp"]

#: An inequality row with C x - d <= this holds.
FEASIBILITY_TOL = 1e-9
#: Singular values below this fraction of a level's Frobenius norm are zero (rank decisions).
RANK_TOL = 1e-10
#: Least slack [units of d] a level gets on every bound kept from above: a set narrower than
#: piqp's tolerance stalls it.
KEEP_SLACK = 1e-8


class _HardRows(NamedTuple):
    """The hard constraints as every solve starts from them (see :meth:`HQPSolver._hard_rows`).

    Attributes:
        C, d: G and h, or no rows (shapes (0, n_x) and (0,)) without hard constraints.
        upper: d + ``FEASIBILITY_TOL``, the bounds a closed-form step may reach.
        feasible: whether x = 0 satisfies G x <= h (to ``FEASIBILITY_TOL``).
    """

    C: np.ndarray
    d: np.ndarray
    upper: np.ndarray
    feasible: bool

    @classmethod
    def of(cls, n_x: int, G: np.ndarray | None, h: np.ndarray | None) -> _HardRows:
        C = np.zeros((0, n_x)) if G is None else G
        d = np.zeros(0) if h is None else h
        upper = d + FEASIBILITY_TOL
        upper.setflags(write=False)  # shared by the solves of a cached _HardRows
        return cls(C, d, upper, h is None or float(h.min(initial=0.0)) >= -FEASIBILITY_TOL)


class _Descent:
    """What the levels solved so far leave to the next: a point, free directions, inequalities.

    Attributes:
        x: optimum of the levels so far.
        basis: orthonormal N (n_x, r) of the directions that keep their optima; ``None``
            while every direction is free (N = I).
        free_dimension: r, the number of free directions (n_x while N = I).
        C, d: inequalities every later point must satisfy (hard rows, then kept soft rows).
        feasible: whether x satisfies C x <= d (to the solver's tolerance).
        at_origin: whether x is still the starting point 0 (no level has moved it).
        _upper: max(d, C x) once x comes from piqp, else d, plus ``FEASIBILITY_TOL``: a
            closed-form step is taken when it exceeds no bound by more than x already does
            (piqp's round-off). ``None`` until first needed after a piqp point (see
            :meth:`move_to_solution`).
    """

    def __init__(self, hard: _HardRows) -> None:
        self.x = np.zeros(hard.C.shape[1])
        self.at_origin = True
        self.basis: np.ndarray | None = None
        self.free_dimension = hard.C.shape[1]
        self._C, self._d = hard.C, hard.d
        self._upper: np.ndarray | None = hard.upper
        self._pending: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
        self.feasible = hard.feasible

    def _stack_pending(self) -> None:
        """Append the rows given to ``keep`` (stacked only when needed: often they are not)."""
        if self._pending:
            Cs, ds, uppers = zip(*self._pending, strict=True)
            self._upper = np.concatenate((self._bounds(), *uppers))  # before C and d grow
            self._C = np.concatenate((self._C, *Cs))
            self._d = np.concatenate((self._d, *ds))
            self._pending.clear()

    @property
    def C(self) -> np.ndarray:
        self._stack_pending()
        return self._C

    @property
    def d(self) -> np.ndarray:
        self._stack_pending()
        return self._d

    def move_to(self, x: np.ndarray) -> None:
        """Take a closed-form point that :meth:`admits` accepted."""
        self.x, self.feasible, self.at_origin = x, True, False

    def move_to_solution(self, x: np.ndarray) -> None:
        """Take a point solved by piqp, which satisfies the kept rows to its tolerance.

        The kept rows' bounds at x are computed by :meth:`_bounds` when a later step is
        checked, which a last level solved by piqp (the common case) never asks for.
        """
        self.move_to(x)
        self._stack_pending()
        self._upper = None

    def _bounds(self) -> np.ndarray:
        """The bounds ``_upper`` of the rows stacked so far (see :meth:`move_to_solution`)."""
        if self._upper is None:  # x is still the piqp point: any move is checked here first
            self._upper = np.maximum(self._d, self._C @ self.x) + FEASIBILITY_TOL
        return self._upper

    def project(self, matrix: np.ndarray) -> np.ndarray:
        return matrix if self.basis is None else matrix @ self.basis

    def point(self, z: np.ndarray) -> np.ndarray:
        return self.x + (z if self.basis is None else self.basis @ z)

    def admits(self, x: np.ndarray) -> bool:
        """Whether x exceeds no kept bound by more than the current point does (+ tolerance)."""
        C = self.C
        return np.count_nonzero(C @ x <= self._bounds()) == C.shape[0]

    def restricted(
        self, C_own: np.ndarray | None = None, d_own: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """Inequalities in the free coordinates z, (C N, d - C x), for a QP in z.

        The kept rows, preceded by the level's own rows ``C_own x <= d_own`` if given (they
        must hold at x). Once x is feasible, every slack is raised to at least ``KEEP_SLACK``:
        rows active at x would otherwise leave piqp sets narrower than its tolerance, where its
        multipliers blow up and it does not converge. So each level may exceed a bound by at
        most ``KEEP_SLACK`` more than the level above: K levels keep every bound to
        (K + 1) * KEEP_SLACK.
        """
        C_all, d_all = self.C, self.d
        if C_own is not None:
            C_all, d_all = np.concatenate((C_own, C_all)), np.concatenate((d_own, d_all))
        C, slack = self.project(C_all), d_all - C_all @ self.x
        if not self.feasible:
            return C, slack
        return C, np.maximum(slack, KEEP_SLACK)

    def narrow(self, kernel: np.ndarray) -> None:
        """Keep only the free directions N @ kernel."""
        self.free_dimension = kernel.shape[1]
        if self.basis is None:
            self.basis = kernel
        elif kernel.shape[1]:
            self.basis = self.basis @ kernel
        else:  # no direction left (a full-rank level, as often the last): skip the product
            self.basis = np.zeros((self.basis.shape[0], 0))

    def keep(self, C: np.ndarray, d: np.ndarray, upper: np.ndarray) -> None:
        """Add rows C x <= d, upper = d + ``FEASIBILITY_TOL``, that later points must satisfy."""
        self._pending.append((C, d, upper))


class _LeastSquaresStep:
    """min ||A (x̄ + N z) - b|| in closed form: the minimum-norm z and null(A N), by SVD.

    Singular values below ``RANK_TOL`` times the Frobenius norm of A count as zero, so a level
    whose rows all lie in the span of the levels above gets rank 0 rather than an inverted
    round-off.
    """

    def __init__(self, descent: _Descent, A: np.ndarray, b: np.ndarray) -> None:
        self.M = descent.project(A)
        self.c = b if descent.at_origin else b - A @ descent.x  # A 0 = 0 at the start
        U, s, Vt = _svd(self.M)
        # BLAS's dnrm2 scales as it sums: no overflow even for entries of 1e200.
        rank = _rank(s, blas.dnrm2(A.ravel()))
        self.z = ((self.c @ U)[:rank] / s[:rank]) @ Vt[:rank]
        self.kernel = Vt[rank:].T


def _null_space(M: np.ndarray, scale: float) -> np.ndarray:
    """Orthonormal basis of null(M), singular values below ``RANK_TOL * scale`` taken as 0."""
    _, s, Vt = _svd(M)
    return Vt[_rank(s, scale) :].T


def _rank(s: np.ndarray, scale: float) -> int:
    """How many singular values s exceed ``RANK_TOL * scale``.

    Counted on Python floats: for the few values of a level, cheaper than numpy's comparison
    and count.
    """
    tol = RANK_TOL * scale
    return sum(value > tol for value in s.tolist())


class DecompositionError(RuntimeError):
    """LAPACK's SVD did not converge (reported as a FAILED solve, never raised to the caller)."""


def _svd(M: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Full SVD M = U diag(s) Vᵀ by LAPACK, called through scipy's thin wrappers.

    For the small matrices of a control step this costs a third to a half of
    ``numpy.linalg.svd``, whose Python-side checks dominate at these sizes. The
    divide-and-conquer driver (dgesdd, twice as fast as dgesvd from 60 x 64 up) is tried
    first and the QR-iteration driver (dgesvd) if it does not converge.
    """
    m, r = M.shape
    if m == 0 or r == 0:
        return np.eye(m), np.zeros(0), np.eye(r)
    U, s, Vt, info = lapack.dgesdd(M)
    if info != 0:
        U, s, Vt, info = lapack.dgesvd(M)
    if info != 0:
        raise DecompositionError(f"LAPACK's SVD did not converge (info = {info})")
    return U, s, Vt


class HQPSolver:
    """Solves hierarchical QPs; keeps piqp set up across calls whose shapes repeat.

    Args:
        backend: the piqp adapter (a new one by default); its ``solve_seconds`` tells the time
            spent inside piqp.
    """

    def __init__(self, backend: PiqpBackend | None = None) -> None:
        self.backend = backend if backend is not None else PiqpBackend()
        self._hard: _HardRows | None = None

    def solve(
        self,
        levels: Sequence[Level],
        G: np.ndarray | None = None,
        h: np.ndarray | None = None,
        *,
        check: bool = True,
    ) -> HQPResult:
        """Solve the levels in priority order under the hard constraints G x <= h.

        Never raises for a solver failure: the result's status says what happened and x is
        NaN. Raises ValueError for malformed input, unless ``check`` is False: a caller that
        builds float arrays of consistent shapes and finite values itself (the controller)
        may skip the checks and the copies, which cost about a fifth of a small solve; such a
        caller must then not modify the arrays before reading the result's reports, which
        are computed from them on first access.
        """
        if check:
            checked, G, h, n_x = validated_problem(levels, G, h)
        else:
            checked, n_x = list(levels), _variable_count(levels, G)
        descent = _Descent(self._hard_rows(n_x, G, h))
        violations: list[np.ndarray] = []
        iterations: list[int] = []
        try:
            for level in checked:
                w, spent = self._solve_level(descent, level.A, level.b, level.C, level.d)
                violations.append(w)
                iterations.append(spent)
            minimum_norm_iterations = 0
            if descent.free_dimension:
                _, minimum_norm_iterations = self._solve_level(
                    descent, *_minimum_norm_objective(n_x), None, None
                )
        except (QPSolveError, DecompositionError) as failure:
            stage = f"level {len(violations)}" if len(violations) < len(checked) else "min-norm"
            infeasible = isinstance(failure, QPSolveError) and failure.infeasible
            status = HQPStatus.INFEASIBLE if infeasible else HQPStatus.FAILED
            return HQPResult(np.full(n_x, np.nan), status, message=f"{stage}: {failure}")
        trace = SolveTrace(tuple(checked), tuple(violations), tuple(iterations), G, h)
        return HQPResult(descent.x, HQPStatus.SOLVED, minimum_norm_iterations, trace=trace)

    def _hard_rows(self, n_x: int, G: np.ndarray | None, h: np.ndarray | None) -> _HardRows:
        """The solve's starting rows; their bounds kept from the last solve while h is equal.

        A controller passes the same constant wheel limits at every step: the bounds
        h + tolerance and the feasibility of x = 0 depend on h alone, so they are computed
        again only when h's values differ from those of the last solve (compared with a
        private copy, so that no change of the caller's array can leave them stale).
        """
        kept = self._hard
        if kept is None or h is None or kept.d.shape != h.shape or not (kept.d == h).all():
            kept = _HardRows.of(n_x, G, None if h is None else h.copy())
            if h is not None:
                self._hard = kept
        return _HardRows(
            kept.C if G is None else G, kept.d if h is None else h, kept.upper, kept.feasible
        )

    def _solve_level(
        self,
        descent: _Descent,
        A: np.ndarray | None,
        b: np.ndarray | None,
        C: np.ndarray | None,
        d: np.ndarray | None,
    ) -> tuple[np.ndarray, int]:
        """Solve one level, update ``descent``; return the violation w* and piqp iterations."""
        w, upper = (_NO_ROWS, None) if C is None else (np.zeros(C.shape[0]), d + FEASIBILITY_TOL)
        spent = 0
        step = None
        if descent.free_dimension and A is not None:
            step = _LeastSquaresStep(descent, A, b)
            if self._accept_closed_form(descent, step, C, d, upper):
                return w, spent
        if C is not None and not (
            descent.feasible and np.count_nonzero(C @ descent.x <= upper) == C.shape[0]
        ):
            w, spent = self._settle_violation(descent, C, d)
            holding = w == 0.0
            C, d, upper = C[holding], d[holding], upper[holding]
            step = None
            if descent.free_dimension and A is not None:
                step = _LeastSquaresStep(descent, A, b)
                if self._accept_closed_form(descent, step, C, d, upper):
                    return w, spent
        if step is not None:
            C_rows, d_rows = descent.restricted(C, d)
            M = step.M
            solution = self.backend.solve(M.T @ M, -(M.T @ step.c), C_rows, d_rows)
            spent += solution.iterations
            descent.move_to_solution(descent.point(solution.x))
            descent.narrow(step.kernel)
        if C is not None:
            descent.keep(C, d, upper)
        return w, spent

    @staticmethod
    def _accept_closed_form(
        descent: _Descent,
        step: _LeastSquaresStep,
        C: np.ndarray | None,
        d: np.ndarray | None,
        upper: np.ndarray | None,
    ) -> bool:
        """Take the least-squares step if it satisfies every inequality; tell whether it did.

        ``upper`` is d + ``FEASIBILITY_TOL`` (computed once per level by the caller).
        """
        x = descent.point(step.z)
        if not descent.admits(x) or (C is not None and np.count_nonzero(C @ x > upper)):
            return False
        descent.move_to(x)
        descent.narrow(step.kernel)
        if C is not None:
            descent.keep(C, d, upper)
        return True

    def _settle_violation(
        self, descent: _Descent, C: np.ndarray, d: np.ndarray
    ) -> tuple[np.ndarray, int]:
        """Move to a point of least violation of C x <= d; fix the violated rows as equalities.

        Solves min ||w||² over (z, w) s.t. C (x̄ + N z) - w <= d and the kept rows. Returns
        w* and the piqp iterations.
        """
        C_own, d_own = descent.project(C), d - C @ descent.x
        C_kept, d_kept = descent.restricted()
        r, m = C_own.shape[1], C_own.shape[0]
        P = np.zeros((r + m, r + m))
        P[r:, r:] = np.eye(m)
        # G = [[C_own, -I], [C_kept, 0]], assembled in place (np.block costs several times more)
        G = np.zeros((m + C_kept.shape[0], r + m))
        G[:m, :r] = C_own
        G[:m, r:] = -np.eye(m)
        G[m:, :r] = C_kept
        solution = self.backend.solve(P, np.zeros(r + m), G, np.concatenate((d_own, d_kept)))
        descent.move_to_solution(descent.point(solution.x[:r]))
        w = _violation(C @ descent.x - d)
        violated = w > 0.0
        if np.count_nonzero(violated):
            descent.narrow(_null_space(descent.project(C[violated]), float(np.linalg.norm(C))))
        return w, solution.iterations


#: The violation w* of a level without inequalities (shared: it has no entry to change).
_NO_ROWS = np.zeros(0)
_NO_ROWS.setflags(write=False)


@functools.lru_cache(maxsize=8)  # a few sizes recur; an n_x² identity each
def _minimum_norm_objective(n_x: int) -> tuple[np.ndarray, np.ndarray]:
    """(I, 0) of the final stage's min ||x||², built once per size (read only)."""
    identity, zero = np.eye(n_x), np.zeros(n_x)
    identity.setflags(write=False)
    zero.setflags(write=False)
    return identity, zero


def _variable_count(levels: Sequence[Level], G: np.ndarray | None) -> int:
    if G is not None:
        return G.shape[1]
    level = levels[0]
    return (level.A if level.A is not None else level.C).shape[1]


def _violation(excess: np.ndarray) -> np.ndarray:
    """Elementwise max(excess, 0), with excesses within the feasibility tolerance set to 0."""
    return np.where(excess > FEASIBILITY_TOL, excess, 0.0)


def solve_hqp(
    levels: Sequence[Level],
    G: np.ndarray | None = None,
    h: np.ndarray | None = None,
    *,
    solver: HQPSolver | None = None,
) -> HQPResult:
    """Solve a hierarchical QP (see the module docstring for the exact semantics).

    Args:
        levels: ordered sequence of :class:`Level`, highest priority first. Any number.
        G: hard constraint matrix, shape (k, n_x), enforced at every level.
        h: hard constraint bound, shape (k,).
        solver: reuse this solver (and its piqp set-ups) across calls; a new one by default.

    Returns:
        An :class:`HQPResult`; check ``result.success`` before using ``result.x``.

    Example:
        >>> import numpy as np
        >>> from hqp_env.hqp import Level, solve_hqp
        >>> top = Level(A=np.array([[1.0, 1.0]]), b=np.array([2.0]))
        >>> low = Level(A=np.array([[1.0, 0.0]]), b=np.array([3.0]))
        >>> solve_hqp([top, low]).x.round(6).tolist()
        [3.0, -1.0]
    """
    return (solver if solver is not None else HQPSolver()).solve(levels, G, h)
