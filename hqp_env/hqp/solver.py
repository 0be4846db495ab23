r"""Hierarchical QP with soft inequalities, solved level by level in the null space above.

Levels k = 1..K, in priority order, each "minimise ||A_k x - b_k||² subject to C_k x <= d_k"
(paper eq. 23), and hard constraints G x <= h at every level (docs/method.md §6). Level k
works on the set the levels above leave:

.. math::
    x = \bar x + N z, \qquad C_S x \le d_S, \qquad G x \le h,

where \bar x is the optimum so far, the columns of N (orthonormal) span the directions that
keep every objective above (A_j x = A_j \bar x, exact even for rank-deficient A_j) and C_S
are the inequalities above that hold. Within the level, first the least-squares violation

.. math:: w^*_k = \arg\min_{z, w} \|w\|^2 \;\text{s.t.}\; C_k x - w \le d_k

is settled (zero whenever the inequalities can hold). w* is unique and every minimiser has
C_i x = d_i + w*_i on each violated row, so those rows join the equalities (N shrinks to their
null space) and the rows that hold join C_S: this is C_k x <= d_k + w*_k of docs/method.md
§6, without the degenerate, zero-width inequality sets that stall an interior-point solver. Then
||A_k x - b_k||² is minimised. So an inequality never gives way to the objective of its own
level, and an infeasible one degrades to its least-squares violation. After the last level a
final stage picks the minimum-norm x among all optima (the paper's pseudo-inverse).

Closed form first: the unconstrained least-squares step z = (A_k N)^+ (b_k - A_k \bar x) (the
minimum-norm choice) is the level's exact optimum whenever it satisfies every kept inequality
and the level's own, since the constrained optimum cannot do better. piqp is called only when
it does not; without active inequalities the result is exactly the paper's pseudo-inverse
cascade. The closed-form steps are compiled (:mod:`hqp_env.hqp.descent`): one call descends
through the levels until one needs piqp, which is solved here, and the next call goes on.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from hqp_env.hqp import descent as kernel
from hqp_env.hqp.blocks import BlockLevels
from hqp_env.hqp.piqp_backend import PiqpBackend, QPSolveError
from hqp_env.hqp.problem import Level, validated_problem
from hqp_env.hqp.result import HQPResult, HQPStatus, SolveTrace

__all__ = ["HQPSolver", "solve_hqp"]

#: The violation w* of a level without inequalities (shared: it has no entry to change).
_NO_ROWS = np.zeros(0)
_NO_ROWS.setflags(write=False)


class _Descent:
    """The arrays the compiled descent works on, for problems of one shape, reused per solve.

    ``data``, ``layout``, ``rows`` and ``state`` are the arrays of
    :mod:`hqp_env.hqp.descent`: the state and the stacked problem (the levels' objectives, the
    hard rows and then every level's inequalities), each level's row ranges (the final
    minimum-norm stage last), the inequality rows' status and the scalar state. A solve loads
    its problem (:meth:`load`) and descends; nothing it returns is a view of these arrays, so
    the next solve of the shape may overwrite them.

    Attributes:
        violations: each level's w* when its rows hold: read-only zeros, shared by the
            results of this shape (a settled level's own w* replaces its entry).
        no_iterations: each level's piqp iterations when none is called: zeros.
    """

    __slots__ = (
        "_problem_start",
        "_start_state",
        "data",
        "layout",
        "no_iterations",
        "rows",
        "shape",
        "state",
        "violations",
    )

    def __init__(self, levels: Sequence[Level], shape: tuple[int | None, ...]) -> None:
        """The arrays for ``levels``, of ``shape`` = (n_x, hard rows, each level's A and C rows)."""
        self.shape = shape
        n_x, hard_rows = shape[0], shape[1]
        layout: list[int] = []
        a_rows, c_rows = 0, hard_rows
        violations: list[np.ndarray] = []
        for level in levels:
            a_start, c_start = a_rows, c_rows
            kind = 0
            if level.A is not None:
                a_rows += level.A.shape[0]
                kind |= kernel.HAS_OBJECTIVE
            if level.C is not None:
                c_rows += level.C.shape[0]
                kind |= kernel.HAS_INEQUALITIES
            layout += (a_start, a_rows, c_start, c_rows, kind)
            violations.append(np.zeros(c_rows - c_start) if level.C is not None else _NO_ROWS)
        layout += (a_rows, a_rows, c_rows, c_rows, kernel.MINIMUM_NORM)
        for w in violations:
            w.setflags(write=False)
        self.violations = tuple(violations)
        self.no_iterations = (0,) * len(levels)
        self.layout = np.array(layout, dtype=np.int64).reshape(-1, 5)
        self.data = np.empty(kernel.data_size(n_x, a_rows, c_rows))
        # Where the problem (A, b, C, d) starts in data: after the state's arrays (kernel.views).
        self._problem_start = self.data.shape[0] - (a_rows + c_rows) * (n_x + 1)
        self.rows = np.empty(c_rows, dtype=np.int8)
        # The starting state: zeros (STARTED = 0: descend sets x, N and the rows up).
        self._start_state = np.zeros(kernel.STATE_SIZE, dtype=np.int64)
        self._start_state[kernel.HARD_ROWS] = hard_rows
        self._start_state[kernel.VARIABLES] = n_x
        self.state = self._start_state.copy()

    def load(self, problem: list[np.ndarray]) -> None:
        """Stack ``problem`` and start again from the first level.

        ``problem``: the flattened A's, the b's, the flattened C's (G first), the d's (h first).
        """
        if problem:
            np.concatenate(problem, out=self.data[self._problem_start :])
        self.state[:] = self._start_state

    def load_rows(
        self, levels: BlockLevels, G: np.ndarray, h: np.ndarray, stacking: _BlockStacking
    ) -> None:
        """Stack ``levels``'s rows in ``stacking``'s order; start again from the first level."""
        kernel.load_rows(
            self.data, self._problem_start, levels.rows, levels.targets, stacking.order,
            stacking.objective_rows, G, h,
        )  # fmt: skip
        self.state[:] = self._start_state

    @property
    def x(self) -> np.ndarray:
        """A copy of the current point."""
        return self.data[: self._start_state[kernel.VARIABLES]].copy()

    def descend(self) -> int:
        """Solve levels in closed form from the current one; see :func:`kernel.descend`."""
        return kernel.descend(self.data, self.layout, self.rows, self.state)

    def objective_qp(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The current level's QP (P, q, G, h); see :func:`kernel.objective_qp`."""
        return kernel.objective_qp(self.data, self.layout, self.rows, self.state)

    def take_objective_point(self, z: np.ndarray) -> None:
        """Move to the solution of :meth:`objective_qp`."""
        kernel.take_objective_point(self.data, self.layout, self.rows, self.state, z)

    def violation_qp(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The current level's least-violation QP (P, q, G, h); see :func:`kernel.violation_qp`."""
        return kernel.violation_qp(self.data, self.layout, self.rows, self.state)

    def take_violation_point(self, zw: np.ndarray) -> np.ndarray:
        """Move to the solution of :meth:`violation_qp`; return the level's violation w*."""
        return kernel.take_violation_point(self.data, self.layout, self.rows, self.state, zw)


class HQPSolver:
    """Solves hierarchical QPs; keeps piqp set up across calls whose shapes repeat.

    One solver is for one thread: its piqp solvers and workspaces are shared by its solves
    (a solve started within another, of the same solver, is safe).

    Args:
        backend: the piqp adapter (a new one by default); its ``solve_seconds`` tells the time
            spent inside piqp.
    """

    def __init__(self, backend: PiqpBackend | None = None) -> None:
        self.backend = backend if backend is not None else PiqpBackend()
        self._descents: dict[tuple[int | None, ...], _Descent] = {}
        self._block_stackings: dict[tuple[object, ...], _BlockStacking] = {}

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
        are computed from them on first access. Such a caller may also give its levels as
        :class:`~hqp_env.hqp.BlockLevels`: their rows are then copied into the workspace in
        one compiled call, without building the levels (the controller's path).
        """
        if check:
            if isinstance(levels, BlockLevels):
                levels.check_blocks()
            checked, G, h, n_x = validated_problem(levels, G, h)
            levels = tuple(checked)
        elif isinstance(levels, BlockLevels):
            return self._solve_block_levels(levels, G, h)
        else:
            levels, n_x = tuple(levels), _variable_count(levels, G)
        # The flattened problem in the order of kernel.views (the A's, the b's, the C's with G
        # first, the d's with h first), and its shape: each level's rows of A and of C.
        matrices: list[np.ndarray] = []
        targets: list[np.ndarray] = []
        constraints, bounds = ([], []) if G is None else ([G.ravel()], [h])
        shape: list[int | None] = [n_x, 0 if G is None else G.shape[0]]
        for A, b, C, d in levels:
            if A is None:
                shape.append(None)
            else:
                shape.append(A.shape[0])
                matrices.append(A.ravel())
                targets.append(b)
            if C is None:
                shape.append(None)
            else:
                shape.append(C.shape[0])
                constraints.append(C.ravel())
                bounds.append(d)
        descent = self._taken_descent(tuple(shape), levels)
        descent.load(matrices + targets + constraints + bounds)
        return self._descend(descent, levels, G, h)

    def _solve_block_levels(
        self, levels: BlockLevels, G: np.ndarray | None, h: np.ndarray | None
    ) -> HQPResult:
        """``solve(levels, G, h, check=False)`` with the rows copied block by block, compiled.

        The rows' order and the workspace's shape are computed once per plan and bounds.
        """
        # Against building each Level and stacking them here, this saves about 2.6 us of a
        # 23 us closed-form control step (n = 4, S2 with two obstacles, one process).
        n_x = levels.rows.shape[1]
        hard = (G, h) if G is not None else (np.zeros((0, n_x)), np.zeros(0))
        key = (n_x, hard[0].shape[0], levels.plan, levels.bounds)
        stacking = self._block_stackings.get(key)
        if stacking is None:
            stacking = _BlockStacking(levels, hard[0].shape[0])
            if len(self._block_stackings) < _MAX_CACHED_STACKINGS:
                self._block_stackings[key] = stacking
        descent = self._taken_descent(stacking.shape, levels)
        descent.load_rows(levels, *hard, stacking)
        return self._descend(descent, levels, G, h)

    def _taken_descent(self, shape: tuple[int | None, ...], levels: Sequence[Level]) -> _Descent:
        """The workspace of ``shape`` = (n_x, hard rows, each level's A and C rows or None).

        It is taken out of the cache while in use, so that a solve started meanwhile (from a
        backend, say) gets its own instead of overwriting it; :meth:`_descend` puts it back.
        """
        descent = self._descents.pop(shape, None)
        return _Descent(levels, shape) if descent is None else descent

    def _descend(
        self,
        descent: _Descent,
        levels: Sequence[Level],
        G: np.ndarray | None,
        h: np.ndarray | None,
    ) -> HQPResult:
        """Descend through the loaded levels, calling piqp where a closed-form step fails.

        Then puts the workspace back in the cache (:meth:`_taken_descent`).
        """
        try:
            state = descent.state
            violations = descent.violations
            iterations: list[int] | None = None  # the minimum-norm stage's last; None: all 0
            try:
                action = descent.descend()
                while action != kernel.DONE:
                    k = int(state[kernel.LEVEL])
                    if iterations is None:
                        iterations = [0] * (len(levels) + 1)
                    if action == kernel.SETTLE:
                        w, spent = self._settle_violation(descent)
                        violations = (*violations[:k], w, *violations[k + 1 :])
                    else:
                        spent = self._solve_objective(descent)
                    iterations[k] += spent
                    action = descent.descend()
            except (QPSolveError, np.linalg.LinAlgError) as failure:
                return _failed(failure, int(state[kernel.LEVEL]), len(levels), descent.shape[0])
            if iterations is None:
                spent, minimum_norm = descent.no_iterations, 0
            else:
                spent, minimum_norm = tuple(iterations[:-1]), iterations[-1]
            trace = SolveTrace(levels, violations, spent, G, h)
            return HQPResult(descent.x, HQPStatus.SOLVED, minimum_norm, "", trace)
        finally:
            if len(self._descents) < _MAX_CACHED_SHAPES:
                self._descents[descent.shape] = descent

    def _solve_objective(self, descent: _Descent) -> int:
        """Minimise the current level's objective by piqp under its open and the kept rows.

        Its closed-form step broke an inequality. Moves to the optimum (the next descent
        narrows N by the step's null space and keeps the level's rows); returns the piqp
        iterations.
        """
        solution = self.backend.solve(*descent.objective_qp())
        descent.take_objective_point(solution.x)
        return solution.iterations

    def _settle_violation(self, descent: _Descent) -> tuple[np.ndarray, int]:
        """Move to a point of least violation of the current level's rows; fix the violated.

        Solves min ||w||² over (z, w) s.t. C_k (x̄ + N z) - w <= d_k and the kept rows; the
        violated rows become equalities (N shrinks to their null space) and are dropped from
        the level's inequalities. Returns w* and the piqp iterations.
        """
        solution = self.backend.solve(*descent.violation_qp())
        return descent.take_violation_point(solution.x), solution.iterations


#: Problem shapes whose layouts a solver keeps.
_MAX_CACHED_SHAPES = 64
#: Plans and bounds of block levels whose row order a solver keeps (two small arrays each).
_MAX_CACHED_STACKINGS = 1024


class _BlockStacking:
    """How a :class:`BlockLevels` of one plan and bounds is stacked (:func:`kernel.load_rows`).

    Attributes:
        shape: the problem's shape, the workspace's key (see :meth:`HQPSolver._taken_descent`).
        order: the rows of every objective, level after level, then of every inequality.
        objective_rows: how many of ``order`` are the objectives'.
    """

    __slots__ = ("objective_rows", "order", "shape")

    def __init__(self, levels: BlockLevels, hard_rows: int) -> None:
        levels.check_blocks()  # the kernel reads the rows by ``order`` without bounds checks
        shape: list[int | None] = [levels.rows.shape[1], hard_rows]
        objective_order: list[int] = []
        inequality_order: list[int] = []
        for objective, spans in levels.row_ranges():
            shape.append(None if objective is None else objective[1] - objective[0])
            shape.append(sum(end - start for start, end in spans) if spans else None)
            if objective is not None:
                objective_order += range(*objective)
            for span in spans:
                inequality_order += range(*span)
        self.shape = tuple(shape)
        self.order = np.array(objective_order + inequality_order, dtype=np.int64)
        self.objective_rows = len(objective_order)


def _failed(
    failure: QPSolveError | np.linalg.LinAlgError, level: int, levels: int, n_x: int
) -> HQPResult:
    """The result of a solve that ``failure`` stopped at ``level`` (of ``levels``)."""
    stage = f"level {level}" if level < levels else "min-norm"
    infeasible = isinstance(failure, QPSolveError) and failure.infeasible
    status = HQPStatus.INFEASIBLE if infeasible else HQPStatus.FAILED
    reason = f"LAPACK's {failure}" if isinstance(failure, np.linalg.LinAlgError) else failure
    return HQPResult(np.full(n_x, np.nan), status, message=f"{stage}: {reason}")


def _variable_count(levels: Sequence[Level], G: np.ndarray | None) -> int:
    if G is not None:
        return G.shape[1]
    level = levels[0]
    return (level.A if level.A is not None else level.C).shape[1]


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
