"""Median cost of one world step (a control period with its substeps and readout).

Run: ``.venv/bin/python benchmarks/world_step.py``. For 4 and 6 robots carrying the mounted
payload past two obstacles (a circle and a rotated box, sensed but not touched) with
consistent commands, it prints the median wall time of ``World.step`` and of ``World.sense``
and the real-time factor dt / step time of the world alone. The project's target is a
real-time factor of at least 200 with the controller in the loop, so the world step alone
should stay well under 250 µs.

Most of a step is Chipmunk's own work now. A period is three compiled calls (numba): the
wheel plan (speed limiter, saturation, lag; about 3.5 µs with its call), the 10 substeps
(about 25 µs for 4 robots: per substep one C call reads (θ, ẋ, ẏ, θ̇, f, τ) of every body of
the space, 0.23 µs, the wheel forces are computed, one writes back (f, τ), 0.18 µs, the
grooves' angles are set and ``cpSpaceStep`` runs, 1.8 µs) and the readout of the robots'
state, payload pose and pin forces (about 2 µs, and 3 µs more to build its views); the
``Readout`` itself costs about 3 µs and the command check 1.3 µs.

A sense call computes the offset points and their centroid, queries an obstacle part from a
point only when the point lies in the part's bounding box widened by the sensor range
(:mod:`hqp_env.world.sensing`), and builds the readings' arrays.
"""

from __future__ import annotations

import statistics
import time

import numpy as np

from hqp_env.common.params import ControllerParams
from hqp_env.world import Box, Circle, World

SPACING = 2.0  # [m] between neighbouring offset points
SPEED = 0.5  # [m/s], every robot straight ahead: a rigid translation of the formation
SENSOR_RANGE = 3.0  # [m]; both obstacles come within range during an episode
OBSTACLES = (Circle((5.0, -2.5), 0.6), Box((8.0, 4.5), (1.2, 1.2), 0.5))
EPISODES = 10
WARMUP = 10  # steps per episode before timing
STEPS = 200  # timed steps per episode: 5 m of travel past the obstacles


def formation(n: int, offset_length: float) -> np.ndarray:
    """Robot centre poses, heading +x, whose offset points form a grid of two rows."""
    columns = n // 2
    points = [(SPACING * c, SPACING * r) for r in range(2) for c in range(columns)]
    return np.array([(x - offset_length, y, 0.0) for x, y in points])


def measure(n: int) -> tuple[float, float, World]:
    """Median step and sense times [us] for n robots, and the last world measured."""
    params = ControllerParams()
    commands = np.tile((SPEED, 0.0), (n, 1))
    steps, senses = [], []
    for _ in range(EPISODES):
        world = World(formation(n, params.offset_length), obstacles=OBSTACLES, params=params)
        world.mount_payload()
        for _ in range(WARMUP):
            world.step(commands)
        for _ in range(STEPS):
            start = time.perf_counter_ns()
            world.step(commands)
            middle = time.perf_counter_ns()
            world.sense(SENSOR_RANGE)
            steps.append(middle - start)
            senses.append(time.perf_counter_ns() - middle)
        if world.readout.contacts.count:
            raise RuntimeError("the benchmark formation should not touch the obstacles")
    return statistics.median(steps) / 1e3, statistics.median(senses) / 1e3, world


def main() -> None:
    print(f"{'robots':>6} {'step [us]':>10} {'real-time factor':>17} {'sense [us]':>11}")
    for n in (4, 6):
        step, sense, world = measure(n)
        print(f"{n:>6} {step:>10.1f} {world.dt / (step * 1e-6):>17.0f} {sense:>11.1f}")
    print(
        f"dt = {world.dt} s, {world.substeps} substeps, {world.space.iterations} solver "
        "iterations, pymunk single-threaded"
    )


if __name__ == "__main__":
    main()
