"""Time :meth:`TransportRenderer.draw` per frame: sim2 (six robots, payload mounted), 640 x 480.

Usage::

    SDL_VIDEODRIVER=dummy python docs/render_benchmark.py [--frames 500]

Prints the median and the 95th percentile of the draw time [ms] over the frames (target:
under 2 ms), the simulation advancing one control period between frames (not timed).
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

import numpy as np

from hqp_env.rendering.render import TransportRenderer
from hqp_env.scenarios import builtin_scenario
from hqp_env.sim.simulation import TransportSimulation


def main(argv: list[str] | None = None) -> None:
    """Advance sim2 in S2 and time one draw per control period."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=500, help="frames to time")
    parser.add_argument("--width", type=int, default=640, help="frame width [px]")
    parser.add_argument("--height", type=int, default=480, help="frame height [px]")
    args = parser.parse_args(argv)

    scenario = builtin_scenario("sim2")
    simulation = TransportSimulation(scenario)
    renderer = TransportRenderer(scenario, width=args.width, height=args.height)
    while not simulation.world.payload_mounted:
        simulation.advance()
    times = []
    for _ in range(args.frames):
        if simulation.done:
            break
        simulation.advance()
        start = time.perf_counter()
        renderer.draw(simulation)
        times.append(time.perf_counter() - start)
    renderer.close()
    milliseconds = 1e3 * np.array(times)
    print(
        f"TransportRenderer.draw, sim2 (6 robots, payload mounted), {args.width} x "
        f"{args.height}, {milliseconds.size} frames: median {np.median(milliseconds):.3f} ms, "
        f"95th percentile {np.percentile(milliseconds, 95):.3f} ms (target < 2 ms)"
    )


if __name__ == "__main__":
    main()
