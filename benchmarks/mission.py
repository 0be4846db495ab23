"""Wall time and real-time factor of full missions, the HQP controller in the loop.

Runs each built-in mission in the physical world (0.05 s control period, 10 physics substeps)
and prints the simulated time, the median wall time of ``REPEATS`` runs of ``run_mission``
(after one warm-up run: piqp's set-ups and numpy's first calls), the real-time factor
(simulated / wall time) and the time per control period. Target: real-time factor >= 200 for
``experiment``, i.e. at most 250 µs per period.

Then splits a period into its parts, timed around the calls of a ``TransportSimulation`` run
for as many periods: the world step (``World.step``), sensing (``World.sense``), the
localisation noise (``World.observed_poses``), the controller (``TransportController.step``),
the rest of ``TransportSimulation.advance`` (true errors, targets, the period's record) and
``run_mission``'s logging (its period time minus that of an untimed ``advance`` loop). The
timers add about 0.3 µs per timed call.

Run: ``python benchmarks/mission.py [NAME ...]`` (default: experiment, sim1, sim2).
"""

from __future__ import annotations

import os

for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from collections.abc import Callable  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402

from hqp_env.scenarios import Scenario, builtin_scenario  # noqa: E402
from hqp_env.sim.mission import run_mission  # noqa: E402
from hqp_env.sim.simulation import TransportSimulation  # noqa: E402

REPEATS = 7


def _timed(function: Callable[..., Any], totals: dict[str, int], part: str) -> Callable[..., Any]:
    def timed(*args: Any, **kwargs: Any) -> Any:
        start = time.perf_counter_ns()
        result = function(*args, **kwargs)
        totals[part] += time.perf_counter_ns() - start
        return result

    return timed


def _advance_loop(scenario: Scenario, periods: int, timed: bool) -> dict[str, int]:
    """Run ``periods`` periods of a new simulation; total times [ns], per part if ``timed``."""
    simulation = TransportSimulation(scenario)
    totals = dict.fromkeys(("world step", "sensing", "noise", "controller"), 0)
    if timed:
        world, controller = simulation.world, simulation.controller
        world.step = _timed(world.step, totals, "world step")
        world.sense = _timed(world.sense, totals, "sensing")
        world.observed_poses = _timed(world.observed_poses, totals, "noise")
        controller.step = _timed(controller.step, totals, "controller")
    start = time.perf_counter_ns()
    for _ in range(periods):
        simulation.advance()
    totals["advance"] = time.perf_counter_ns() - start
    return totals


def measure(scenario: Scenario) -> tuple[float, int, int, int, dict[str, float]]:
    """Median run_mission wall time [s], periods, goals reached and set, split [µs/period].

    The three loops (run_mission, a bare advance loop, a timed advance loop) take turns, so
    that a change in the machine's load hits them alike; each figure is a median.
    """
    log = run_mission(scenario)  # warm-up
    periods = log.times.shape[0]
    walls, bare, timed = [], [], []
    for _ in range(REPEATS):
        start = time.perf_counter_ns()
        log = run_mission(scenario)
        walls.append(time.perf_counter_ns() - start)
        bare.append(_advance_loop(scenario, periods, timed=False)["advance"])
        timed.append(_advance_loop(scenario, periods, timed=True))
    per_period = {
        part: statistics.median(t[part] for t in timed) / periods / 1e3 for part in timed[0]
    }
    split = {part: per_period[part] for part in ("world step", "sensing", "noise", "controller")}
    split["rest of advance"] = per_period["advance"] - sum(split.values())
    split["logging"] = (statistics.median(walls) - statistics.median(bare)) / periods / 1e3
    reached = int(np.isfinite(log.goal_times).sum())
    return statistics.median(walls) / 1e9, periods, reached, log.goals.shape[0], split


def main(names: list[str]) -> None:
    print(
        f"{'mission':<12} {'sim [s]':>8} {'wall [s]':>9} {'RTF':>6} {'per period [us]':>16} goals"
    )
    splits = {}
    for name in names:
        wall, periods, reached, goals, splits[name] = measure(builtin_scenario(name))
        simulated = periods * 0.05
        print(
            f"{name:<12} {simulated:>8.1f} {wall:>9.3f} {simulated / wall:>6.0f} "
            f"{wall / periods * 1e6:>16.0f} {reached}/{goals}"
        )
    parts = list(next(iter(splits.values())))
    print(f"\n{'per period [us]':<16}" + "".join(f"{part:>16}" for part in parts))
    for name, split in splits.items():
        print(f"{name:<16}" + "".join(f"{split[part]:>16.1f}" for part in parts))


if __name__ == "__main__":
    main(sys.argv[1:] or ["experiment", "sim1", "sim2"])
