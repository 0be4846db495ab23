"""Median control-step time of the HQP controller in S2, beside the time piqp spends in it.

For n = 4, 6, 8, 16, 32 robots on a regular polygon (complete edge set up to 8 robots, and the
minimally rigid set of 2n - 3 edges for every n), the formation is carried towards a goal
10 m away past two sensed obstacles, on the kinematic simulator, so the wheel limits saturate
and the navigation level needs piqp. Prints, per configuration: the median step time, the
median piqp time of a step (wall time inside piqp's setup, update and solve calls), their
ratio, and the share of steps solved in closed form (no piqp call).

Run: ``python benchmarks/control_step.py`` (or ``make bench``). Targets on the reference
machine: n = 4 step <= 80 us; step <= 1.5x its own piqp time; n = 32 with the minimal edge set
<= 10x the n = 4 time.
"""

from __future__ import annotations

import time

import numpy as np

from hqp_env import Stage, TransportController
from hqp_env.kinematic_sim import KinematicSimulator

STEPS = 400


def polygon(n: int, radius: float) -> np.ndarray:
    angles = 2.0 * np.pi * np.arange(n) / n
    return radius * np.column_stack((np.cos(angles), np.sin(angles)))


def measure(n: int, edges: str) -> tuple[float, float, float]:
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
    goal = np.array([10.0, 0.0, 0.5])
    backend = controller.solver.backend
    step_times, piqp_times, closed_form = [], [], 0
    for _ in range(STEPS):
        individual, team = simulator.sense(l, sensor_range=2.0 * reach)
        piqp_before, count_before = backend.solve_seconds, backend.solve_count
        start = time.perf_counter()
        output = controller.step(simulator.poses, goal, individual, team)
        step_times.append(time.perf_counter() - start)
        piqp_times.append(backend.solve_seconds - piqp_before)
        closed_form += backend.solve_count == count_before
        simulator.step(output.commands)
    return float(np.median(step_times)), float(np.median(piqp_times)), closed_form / STEPS


def main() -> None:
    print(
        f"{'robots':>6} {'edges':>8} {'step [us]':>10} {'piqp [us]':>10} {'ratio':>6} "
        f"{'closed form':>11}"
    )
    reference = None
    for n in (4, 6, 8, 16, 32):
        for edges in ("complete", "minimal"):
            if edges == "complete" and n > 8:
                continue
            step, piqp_time, closed = measure(n, edges)
            ratio = step / piqp_time if piqp_time > 0 else float("inf")
            print(
                f"{n:>6} {edges:>8} {step * 1e6:>10.1f} {piqp_time * 1e6:>10.1f} "
                f"{ratio:>6.2f} {closed:>10.0%}"
            )
            if n == 4 and edges == "complete":
                reference = step
            if n == 32 and reference is not None:
                print(f"n = 32 ({edges}) / n = 4 (complete): {step / reference:.1f}x")


if __name__ == "__main__":
    main()
