"""Save the README's rendering frame: the paper's Simulation II under the HQP controller.

Runs the built-in ``sim2`` scenario (six robots, a pentagon, three obstacles) through
:class:`~hqp_env.sim.simulation.TransportSimulation` with the HQP controller, draws every period
(so the trails build up) and saves the frame at ``--time`` as a PNG.

Usage::

    SDL_VIDEODRIVER=dummy python docs/render_frame.py [--time 10] [--output PATH]
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

import pygame

from hqp_env.rendering.render import TransportRenderer
from hqp_env.scenarios import builtin_scenario
from hqp_env.sim.simulation import TransportSimulation

DEFAULT_OUTPUT = Path(__file__).resolve().parent / "images" / "transport_frame.png"


def main(argv: list[str] | None = None) -> Path:
    """Run sim2 up to the requested time and save the frame; return the file written."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--time", type=float, default=10.0, help="simulated time [s]")
    parser.add_argument("--output", type=Path, default=DEFAULT_OUTPUT, help="PNG file")
    parser.add_argument("--width", type=int, default=640, help="frame width [px]")
    parser.add_argument("--height", type=int, default=400, help="frame height [px]")
    args = parser.parse_args(argv)

    scenario = builtin_scenario("sim2")
    simulation = TransportSimulation(scenario, dt=0.05)
    renderer = TransportRenderer(scenario, width=args.width, height=args.height)
    frame = renderer.draw(simulation)
    while simulation.time < args.time - 1e-9 and not simulation.done:
        simulation.advance()
        frame = renderer.draw(simulation)
    renderer.close()
    args.output.parent.mkdir(parents=True, exist_ok=True)
    image = pygame.image.frombuffer(frame.tobytes(), (args.width, args.height), "RGB")
    pygame.image.save(image, str(args.output))
    print(f"saved {args.output} at t = {simulation.time:.2f} s")
    return args.output


if __name__ == "__main__":
    main()
