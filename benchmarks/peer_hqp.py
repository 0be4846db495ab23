"""The control step beside a public Python HQP, ddebenedittis/hierarchical_qp, on the same stacks.

The peer solves every priority level as one QP by quadprog, with the slacks of the level's
inequalities as extra variables, in the null space of the levels above (a regularisation of
1e-6 makes its Hessians positive definite). It has no hard constraints, so the wheel limits
J_lim u <= ω_lim are its first level, alone: soft at the top, they hold whenever they can,
as here. Its stack for a step in S2 is then

    level 0: J_lim u <= ω_lim
    level 1: min ||J_f J_x u + λ_f (d - d*)||²
    level 2: min ||J_n J_x u + (λ_p (p_c - p_d), λ_θ wrap(θ_c - θ_d))||²  s.t. team avoidance

which is this project's S2 stack (:data:`hqp_env.control.table.TABLE_I`) with the hard rows
on top.

The run is the one of ``benchmarks/control_step.py`` (n = 4 robots, complete edge set, S2, two
sensed obstacles, the kinematic simulator). For each of its steps this script times:

- the control step (``TransportController.step``: the task rows, the stage and the HQP);
- this project's HQP alone on the step's levels (``HQPSolver.solve``, with its checks and
  copies: the controller skips them);
- the peer on the same levels (``HierarchicalQP()(A, b, C, d)``);

and prints the medians over all steps and over the steps solved in closed form and with piqp,
with the largest difference between the two solutions and the largest violation of the
stack's inequality rows by each. The two differ where a level's inequalities bind: the peer
minimises the level's objective and the slacks of its inequalities in one QP, so it lets the
team avoidance rows give way to the navigation objective, while this solver settles the
inequalities first and keeps them whenever they can hold (docs/method.md §6). Elsewhere they
agree to the peer's regularisation.

The peer is not a dependency. It needs quadprog (``pip install quadprog``) and its source,
``pip install git+https://github.com/ddebenedittis/hierarchical_qp.git``, or a checkout named
by ``--peer PATH`` (the folder that holds ``hierarchical_qp/``).

Run: ``python benchmarks/peer_hqp.py [--peer PATH]``.
"""

from __future__ import annotations

import os

for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from control_step import mission  # noqa: E402 (benchmarks/, the script's folder)

from hqp_env import Stage, TransportController  # noqa: E402
from hqp_env.hqp import HQPSolver, Level  # noqa: E402

STEPS = 400
REPEATS = 5
"""Each step's solves are timed this many times; the best counts (the machine's noise)."""


def peer_class(path: Path | None) -> type:
    """The peer's ``HierarchicalQP``, from ``path`` if given, else from the installed package.

    Raises:
        SystemExit: when the peer or quadprog cannot be imported, saying how to install them.
    """
    if path is not None:
        if not (path / "hierarchical_qp").is_dir():
            raise SystemExit(f"--peer {path}: no hierarchical_qp/ folder there")
        sys.path.insert(0, str(path))
    try:
        from hierarchical_qp import HierarchicalQP
    except ImportError as error:
        raise SystemExit(
            f"the peer cannot be imported ({error}); install quadprog (`pip install quadprog`) "
            "and the peer (`pip install git+https://github.com/ddebenedittis/hierarchical_qp.git`"
            ") or pass --peer PATH to a checkout"
        ) from None
    return HierarchicalQP


def peer_stack(
    levels: tuple[Level, ...], G: np.ndarray, h: np.ndarray
) -> tuple[list[np.ndarray], ...]:
    """The peer's (A, b, C, d) lists: the hard rows as level 0, then ``levels``."""
    n_x = G.shape[1]
    no_rows, no_targets = np.zeros((0, n_x)), np.zeros(0)
    A, b, C, d = [no_rows], [no_targets], [G], [h]
    for level in levels:
        A.append(level.A if level.A is not None else no_rows)
        b.append(level.b if level.b is not None else no_targets)
        C.append(level.C if level.C is not None else no_rows)
        d.append(level.d if level.d is not None else no_targets)
    return A, b, C, d


def repeated_step(controller: TransportController, stage: Stage, state: tuple) -> None:
    """The step of ``state`` again, from the stage it started in."""
    controller.stages.reset(stage)
    controller.step(*state)


def peer_solve(hqp: object, stack: tuple[list[np.ndarray], ...]) -> np.ndarray:
    """The peer's solution of ``stack`` (on copies of its lists, which the peer edits)."""
    return hqp(*[list(part) for part in stack])


def largest_violation(
    levels: tuple[Level, ...], G: np.ndarray, h: np.ndarray, x: np.ndarray
) -> float:
    """max(0, C x - d) over the stack's inequality rows and the hard rows."""
    excess = [G @ x - h] + [level.C @ x - level.d for level in levels if level.C is not None]
    return max(0.0, float(np.max(np.concatenate(excess))))


def best_time(function, *args) -> tuple[float, object]:
    """The best time [s] of :data:`REPEATS` calls, and the last call's result."""
    best = np.inf
    for _ in range(REPEATS):
        start = time.perf_counter()
        result = function(*args)
        best = min(best, time.perf_counter() - start)
    return best, result


def measure(peer: type) -> dict[str, list[float]]:
    """Run the benchmark's mission; per step the three times [s], piqp's use and the gap."""
    controller, simulator, goal = mission(4, "complete")
    offset = controller.params.offset_length
    reach = controller.team_safety_distance
    G, h = controller.wheel_limits
    solver, hqp = HQPSolver(), peer()
    backend = controller.solver.backend
    record: dict[str, list[float]] = {key: [] for key in ("step", "solve", "peer", "qp", "gap")}
    record.update(violation=[], peer_violation=[])
    for _ in range(STEPS):
        individual, team = simulator.sense(offset, sensor_range=2.0 * reach)
        state = (simulator.poses.copy(), goal, individual, team)
        stage = controller.stage
        count = backend.solve_count
        output = controller.step(*state)
        record["qp"].append(float(backend.solve_count > count))
        record["step"].append(best_time(repeated_step, controller, stage, state)[0])
        levels = output.levels
        record["solve"].append(best_time(solver.solve, levels, G, h)[0])
        stack = peer_stack(levels, G, h)
        seconds, x_peer = best_time(peer_solve, hqp, stack)
        record["peer"].append(seconds)
        x = output.commands.ravel()
        record["gap"].append(float(np.max(np.abs(x_peer - x))))
        record["violation"].append(largest_violation(levels, G, h, x))
        record["peer_violation"].append(largest_violation(levels, G, h, x_peer))
        simulator.step(output.commands)
    return record


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--peer", type=Path, help="a checkout of the peer (holds hierarchical_qp/)")
    args = parser.parse_args(argv)
    record = measure(peer_class(args.peer))
    qp = np.array(record["qp"], dtype=bool)
    print(f"n = 4, complete edges, S2 with two obstacles, {STEPS} steps (median times in us)")
    print(
        f"{'steps':>12} {'count':>6} {'control step':>13} {'our HQP':>8} {'peer':>8} {'ratio':>6}"
    )
    kinds = (("all", np.ones_like(qp)), ("closed-form", ~qp), ("piqp", qp))
    for name, mask in kinds:
        if not mask.any():
            continue
        step, ours, theirs = (
            np.median(np.array(record[key])[mask]) for key in ("step", "solve", "peer")
        )
        print(
            f"{name:>12} {mask.sum():>6} {step * 1e6:>13.1f} {ours * 1e6:>8.1f} "
            f"{theirs * 1e6:>8.1f} {step / theirs:>6.2f}"
        )
    gap = np.array(record["gap"])
    gaps = [f"{gap[mask].max():.1e} on {name} steps" for name, mask in kinds[1:] if mask.any()]
    print("ratio: control step / the peer's solve of the same stack")
    print(
        f"largest |u - u_peer|: {', '.join(gaps)}; largest inequality violation: ours "
        f"{max(record['violation']):.1e}, the peer's {max(record['peer_violation']):.1e}"
    )


if __name__ == "__main__":
    main()
