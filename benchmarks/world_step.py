"""Median cost of one world step (a control period with its substeps and readout).

Run: ``.venv/bin/python benchmarks/world_step.py``. For 4 and 6 robots carrying the mounted
payload past two obstacles (a circle and a rotated box, sensed but not touched) with
consistent commands, it prints the median wall time of ``World.step`` and of ``World.sense``
and the real-time factor dt / step time of the world alone. The project's target is a
real-time factor of at least 200 with the controller in the loop, so the world step alone
should stay well under 250 µs.

Most of a step is still Python, not the solver. Before each of the 10 substeps one C call
reads (θ, ẋ, ẏ, θ̇, f, τ) of every body of the space and one writes them back
(:class:`~hqp_env.world.chipmunk.BodyBatch`, about 1.7 µs together), with every robot's
wheel forces computed in between from its velocity and its groove's heading (about 0.65 µs a
robot in plain Python floats; numpy would cost more for up to 8 robots, at about 0.4 µs for
each of the law's twenty-odd array operations); the readout reads every body once more.
Chipmunk's own step is about 2.2 µs of the 6.5 µs of a substep for 4 robots; the readout
(robot states, payload pose and pin forces as read-only arrays) costs about 14 µs and the
wheel plan 7 µs per period, the speed limiter included.

A sense call computes the offset points and their centroid, queries an obstacle part from a
point only when the point lies in the part's bounding box widened by the sensor range
(:mod:`hqp_env.world.sensing`), and builds the readings' arrays.
"""

from __future__ import annotations

import statistics
import time

import numpy as np

from hqp_env.params import ControllerParams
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
