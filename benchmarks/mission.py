"""Wall time and real-time factor of full missions, the HQP controller in the loop.

Runs each built-in mission once in the physical world (0.05 s control period, 10 physics
substeps) and prints the simulated time, the wall time, the real-time factor (simulated /
wall time) and the time per control period. Target: real-time factor >= 200 for
``experiment``.

Run: ``python benchmarks/mission.py [NAME ...]`` (default: experiment, sim1, sim2).
"""

from __future__ import annotations

import os

for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

import sys  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from hqp_env.mission import run_mission  # noqa: E402
from hqp_env.scenarios import builtin_scenario  # noqa: E402


def main(names: list[str]) -> None:
    print(f"{'mission':<12} {'sim [s]':>8} {'wall [s]':>9} {'RTF':>6} {'per step [us]':>14} goals")
    for name in names:
        scenario = builtin_scenario(name)
        start = time.perf_counter()
        log = run_mission(scenario)
        wall = time.perf_counter() - start
        simulated = log.times.shape[0] * log.dt
        print(
            f"{name:<12} {simulated:>8.1f} {wall:>9.2f} {simulated / wall:>6.0f} "
            f"{wall / log.times.shape[0] * 1e6:>14.0f} "
            f"{int(np.isfinite(log.goal_times).sum())}/{log.goals.shape[0]}"
        )


if __name__ == "__main__":
    main(sys.argv[1:] or ["experiment", "sim1", "sim2"])
