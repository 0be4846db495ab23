"""This checkout's control step, world step and env steps/s beside another checkout's.

For a change's speed bound ("no more than 5 % slower than before"), on a machine whose speed
drifts: each round times the other checkout (``--baseline``, a ``git worktree`` of the commit
before the change, say) and this one, in fresh processes and in turns (each goes first in
every other round), so that both see the same drift. A worker imports ``hqp_env`` from its
checkout and measures, after a warm-up:

- ``control``: benchmarks/control_step.py's run (n = 4 robots, complete edges, S2, a goal
  10 m away past two obstacles, 400 steps on the kinematic simulator), ``--repeats`` times:
  the 10th percentile and the median of the closed-form steps and of the steps that called
  piqp [us]. The last command of the run is printed too: both checkouts must command the
  same run, or their figures are not comparable (it says so);
- ``world``: the median world step and sensing of 4 robots, as benchmarks/world_step.py
  measures them (that checkout's script) [us];
- ``env``: ``hqp_env/Transport-v0`` steps per second (``experiment``, 4 robots, zero
  residuals), as benchmarks/env_step.py runs it (that checkout's script).

It prints, per checkout, the median of each figure over the rounds, and this checkout's
change in percent: the median over the rounds of the ratio of its figure to the baseline's
in the same round (for steps/s, the ratio of the baseline's to its own, so that + is slower
everywhere). Many short rounds (``--rounds 20 --repeats 2``) follow the drift best.

Run: ``python benchmarks/compare_checkouts.py --baseline PATH`` (``--bench``, ``--rounds``,
``--repeats``). BLAS threads are limited to one, as in the other benchmarks.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path
from types import ModuleType

HERE = Path(__file__).resolve().parents[1]
FIGURES = {
    "control": ("closed_p10", "closed_median", "qp_p10", "qp_median"),
    "world": ("world_step", "sense"),
    "env": ("steps_per_second",),
}
#: Figures where more is faster: their change is the baseline's over this checkout's.
RATES = ("steps_per_second",)
CONTROL_STEPS = 400
ENV_STEPS = 1500


def _benchmark_module(tree: Path, name: str) -> ModuleType:
    """benchmarks/<name>.py of the checkout ``tree``."""
    spec = importlib.util.spec_from_file_location(f"baseline_{name}", tree / "benchmarks" / name)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def control_figures(repeats: int) -> dict[str, float | str]:
    """The control step's figures [us] in the imported checkout (module docstring)."""
    import numpy as np

    from hqp_env import Stage, TransportController

    try:
        from hqp_env.sim.kinematic_sim import KinematicSimulator
    except ImportError:  # a checkout from before the package layout of hqp_env/sim
        from hqp_env.kinematic_sim import KinematicSimulator

    def run() -> tuple[list[float], list[float], float]:
        n = 4
        angles = 2.0 * np.pi * np.arange(n) / n
        shape = 1.4 * np.column_stack((np.cos(angles), np.sin(angles)))
        weights = np.zeros(n)
        weights[0] = 1.0
        controller = TransportController(shape, weights, stage=Stage.CARRYING)
        l = controller.params.offset_length
        reach = controller.team_safety_distance
        poses = np.column_stack((shape[:, 0] - l, shape[:, 1], np.zeros(n)))
        obstacles = [[6.0, reach + 0.5], [12.0, -reach - 0.5]]
        simulator = KinematicSimulator(poses, obstacles, [0.5, 0.5], dt=0.05)
        goal = np.array([10.0, 0.0, 0.5])
        backend = controller.solver.backend
        closed, with_piqp = [], []
        for _ in range(CONTROL_STEPS):
            individual, team = simulator.sense(l, sensor_range=2.0 * reach)
            calls = backend.solve_count
            start = time.perf_counter()
            output = controller.step(simulator.poses, goal, individual, team)
            elapsed = time.perf_counter() - start
            (closed if backend.solve_count == calls else with_piqp).append(elapsed)
            simulator.step(output.commands)
        return closed, with_piqp, float(output.commands.sum())

    run()  # compiles or loads the kernels, sets piqp up
    closed, with_piqp = [], []
    for _ in range(repeats):
        more_closed, more_piqp, last = run()
        closed += more_closed
        with_piqp += more_piqp
    micro = 1e6
    return {
        "closed_p10": float(np.percentile(closed, 10)) * micro,
        "closed_median": float(np.median(closed)) * micro,
        "qp_p10": float(np.percentile(with_piqp, 10)) * micro,
        "qp_median": float(np.median(with_piqp)) * micro,
        "last_command_sum": repr(last),
    }


def world_figures(tree: Path) -> dict[str, float]:
    """The world step and sensing of 4 robots [us], by that checkout's world_step.py."""
    step, sense, _ = _benchmark_module(tree, "world_step.py").measure(4)
    return {"world_step": step, "sense": sense}


def env_figures(tree: Path) -> dict[str, float]:
    """Env steps per second of ``experiment``, by that checkout's env_step.py's run."""
    import gymnasium as gym

    bench = _benchmark_module(tree, "env_step.py")
    env = gym.make("hqp_env/Transport-v0", scenario="experiment", action_mode="residual")
    bench.run(env, 100)  # warm-up: imports, piqp set-ups, caches
    rate = ENV_STEPS / bench.run(env, ENV_STEPS)
    env.close()
    return {"steps_per_second": rate}


def worker(tree: Path, bench: str, repeats: int) -> dict[str, float | str]:
    """The figures of ``bench`` with ``hqp_env`` imported from the checkout ``tree``."""
    sys.path.insert(0, str(tree))
    import hqp_env

    if not Path(hqp_env.__file__).resolve().is_relative_to(tree):
        raise SystemExit(f"hqp_env was imported from {hqp_env.__file__}, not from {tree}")
    if bench == "control":
        return control_figures(repeats)
    return world_figures(tree) if bench == "world" else env_figures(tree)


def compare(baseline: Path, bench: str, rounds: int, repeats: int) -> None:
    """Alternate the two checkouts' workers on ``bench``; print the medians over the rounds."""
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
    trees = {"baseline": baseline, "this": HERE}
    runs: dict[str, list[dict]] = {name: [] for name in trees}
    for round_ in range(rounds):
        order = ("baseline", "this") if round_ % 2 == 0 else ("this", "baseline")
        for name in order:
            tree = trees[name]
            command = [sys.executable, __file__, "--worker", str(tree), "--bench", bench]
            command += ["--repeats", str(repeats)]
            done = subprocess.run(command, env=env, capture_output=True, text=True, cwd=tree)
            if done.returncode != 0:
                raise SystemExit(f"the {bench} worker in {tree} failed:\n{done.stderr}")
            runs[name].append(json.loads(done.stdout.splitlines()[-1]))
    figures = FIGURES[bench]
    print(f"{bench}: {rounds} rounds (medians over the rounds)")
    print(f"{'':>9} " + " ".join(f"{figure:>16}" for figure in figures))
    for name in trees:
        row = " ".join(
            f"{statistics.median(r[figure] for r in runs[name]):>16.2f}" for figure in figures
        )
        print(f"{name:>9} {row}")
    changes = []
    for figure in figures:
        pairs = zip(runs["this"], runs["baseline"], strict=True)
        ratios = [
            theirs[figure] / mine[figure] if figure in RATES else mine[figure] / theirs[figure]
            for mine, theirs in pairs
        ]
        changes.append(f"{100 * (statistics.median(ratios) - 1):>+15.1f}%")
    print(f"{'slower by':>9} " + " ".join(changes))
    if bench == "control":
        last = {name: runs[name][0]["last_command_sum"] for name in trees}
        print(f"last command sums: {last['baseline']} (baseline), {last['this']} (this)")
        if last["baseline"] != last["this"]:
            print("the two checkouts command different runs: the figures are not comparable")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", type=Path, help="the other checkout's root directory")
    parser.add_argument("--bench", choices=(*FIGURES, "all"), default="all", help="what to compare")
    parser.add_argument("--rounds", type=int, default=10)
    parser.add_argument("--repeats", type=int, default=2, help="control runs per worker")
    parser.add_argument("--worker", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.rounds < 1 or args.repeats < 1:
        parser.error("--rounds and --repeats must be at least 1")
    if args.worker is not None:
        if args.bench == "all":
            parser.error("a worker measures one --bench")
        print(json.dumps(worker(args.worker.resolve(), args.bench, args.repeats)))
        return
    if args.baseline is None or not (args.baseline / "hqp_env" / "__init__.py").is_file():
        parser.error(
            f"--baseline must be the root of another checkout of this project (with "
            f"hqp_env/__init__.py), got {args.baseline}; make one with "
            f"`git worktree add /tmp/baseline <commit>`"
        )
    for bench in FIGURES if args.bench == "all" else (args.bench,):
        compare(args.baseline.resolve(), bench, args.rounds, args.repeats)


if __name__ == "__main__":
    main()
