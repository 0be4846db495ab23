"""Median control-step time of the HQP controller in S2, beside the time piqp spends in it.

BLAS threads are limited to one before numpy loads: for the small matrices of a control step
a thread pool only adds contention, and a busy second core makes multi-threaded matmuls of
64 x 64 matrices a hundred times slower.

For n = 4, 6, 8, 16, 32 robots on a regular polygon (complete edge set up to 8 robots, and the
minimally rigid set of 2n - 3 edges for every n), the formation is carried towards a goal
10 m away past two sensed obstacles, on the kinematic simulator: while the wheel limits
saturate, the navigation level needs piqp; once they do not, the step is solved in closed
form. Prints, per configuration, median times of all steps, of closed-form steps and of steps
that called piqp, the piqp time inside the latter (wall time of piqp's setup, update and
solve calls) and their ratio, and the time of the HQP solve inside both kinds of steps
(``HQPSolver.solve``, the controller's entry to the solver, timed by a wrapper that adds
about 0.1 us).

Run: ``python benchmarks/control_step.py`` (or ``make bench``). Targets on the reference
machine: n = 4 step <= 80 us; a step <= 1.5x its own piqp time; n = 32 with the minimal edge
set <= 10x the n = 4 time.
"""

from __future__ import annotations

import os

for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

import time  # noqa: E402

import numpy as np  # noqa: E402

from hqp_env import Stage, TransportController  # noqa: E402
from hqp_env.sim.kinematic_sim import KinematicSimulator  # noqa: E402

STEPS = 400


def polygon(n: int, radius: float) -> np.ndarray:
    angles = 2.0 * np.pi * np.arange(n) / n
    return radius * np.column_stack((np.cos(angles), np.sin(angles)))


def mission(n: int, edges: str) -> tuple[TransportController, KinematicSimulator, np.ndarray]:
    """The benchmark's run: n robots carrying towards a goal 10 m away past two obstacles.

    Returns the controller (in S2), the kinematic simulator and the goal (x, y, ψ).
    """
    shape = polygon(n, radius=max(1.4, 0.45 * n / np.pi))
    weights = np.zeros(n)
    weights[0] = 1.0
    controller = TransportController(shape, weights, edges=edges, stage=Stage.CARRYING)
    l = controller.params.offset_length
    poses = np.column_stack((shape[:, 0] - l, shape[:, 1], np.zeros(n)))
    reach = controller.team_safety_distance
    simulator = KinematicSimulator(
        poses, [[6.0, reach + 0.5], [12.0, -reach - 0.5]], [0.5, 0.5], dt=0.05
    )
    return controller, simulator, np.array([10.0, 0.0, 0.5])


def measure(n: int, edges: str) -> dict[str, float]:
    """Run STEPS control steps; return median times [s] and the closed-form share."""
    controller, simulator, goal = mission(n, edges)
    l = controller.params.offset_length
    reach = controller.team_safety_distance
    backend = controller.solver.backend
    closed, with_piqp, piqp_inside = [], [], []
    solve_times: list[float] = []
    solve = controller.solver.solve

    def timed_solve(*args, **kwargs):
        start = time.perf_counter()
        result = solve(*args, **kwargs)
        solve_times.append(time.perf_counter() - start)
        return result

    controller.solver.solve = timed_solve
    solver_closed, solver_qp = [], []
    for _ in range(STEPS):
        individual, team = simulator.sense(l, sensor_range=2.0 * reach)
        piqp_before, count_before = backend.solve_seconds, backend.solve_count
        start = time.perf_counter()
        output = controller.step(simulator.poses, goal, individual, team)
        elapsed = time.perf_counter() - start
        if backend.solve_count == count_before:
            closed.append(elapsed)
            solver_closed.append(solve_times[-1])
        else:
            with_piqp.append(elapsed)
            piqp_inside.append(backend.solve_seconds - piqp_before)
            solver_qp.append(solve_times[-1])
        simulator.step(output.commands)
    return {
        "all": float(np.median(closed + with_piqp)),
        "closed": float(np.median(closed)) if closed else float("nan"),
        "qp": float(np.median(with_piqp)) if with_piqp else float("nan"),
        "piqp": float(np.median(piqp_inside)) if piqp_inside else float("nan"),
        "solver_closed": float(np.median(solver_closed)) if solver_closed else float("nan"),
        "solver_qp": float(np.median(solver_qp)) if solver_qp else float("nan"),
        "closed_share": len(closed) / STEPS,
    }


def main() -> None:
    print(
        f"{'robots':>6} {'edges':>8} {'step':>8} {'closed':>8} {'share':>6} "
        f"{'QP step':>8} {'piqp':>8} {'ratio':>6} {'HQP cf':>7} {'HQP QP':>7}"
        "   (median times in us)"
    )
    reference = None
    for n in (4, 6, 8, 16, 32):
        for edges in ("complete", "minimal"):
            if edges == "complete" and n > 8:
                continue
            m = measure(n, edges)
            print(
                f"{n:>6} {edges:>8} {m['all'] * 1e6:>8.1f} {m['closed'] * 1e6:>8.1f} "
                f"{m['closed_share']:>6.0%} {m['qp'] * 1e6:>8.1f} {m['piqp'] * 1e6:>8.1f} "
                f"{m['qp'] / m['piqp']:>6.2f} {m['solver_closed'] * 1e6:>7.1f} "
                f"{m['solver_qp'] * 1e6:>7.1f}"
            )
            if n == 4 and edges == "complete":
                reference = m["all"]
            if n == 32 and reference is not None:
                print(
                    f"n = 32 ({edges}) / n = 4 (complete), all steps: {m['all'] / reference:.1f}x"
                )
    print(
        "step: all steps; closed: steps solved in closed form (share: their fraction); "
        "QP step: steps that called piqp; piqp: time inside piqp in those; ratio: QP step / piqp; "
        "HQP cf, HQP QP: the HQP solve inside closed-form and piqp steps"
    )


if __name__ == "__main__":
    main()
