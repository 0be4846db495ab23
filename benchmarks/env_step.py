"""Environment steps per second in ``residual`` mode, with the HQP controller in the loop.

Run: ``OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/env_step.py``. For 4 robots
(``experiment``, two obstacles) and 6 robots (``sim2``, three obstacles), both starting in
S2 with the payload mounted, it runs ``hqp_env/Transport-v0`` with zero residuals (the HQP's
own trajectory) for a few episodes in one process and prints the steps per second and the
mean time per step split into:

- world: :meth:`hqp_env.world.World.step` (the physics of one control period);
- controller: :meth:`hqp_env.TransportController.step` (the HQP);
- sensing: :meth:`hqp_env.world.World.sense`, every call (column ``senses``: calls per
  step): the controller's readings from the poses it sees, and with localisation noise
  (``experiment``) the observation's from the true poses; without noise (``sim2``) the
  observation reuses the controller's readings, one call a step;
- simulation: the rest of :meth:`~hqp_env.sim.simulation.TransportSimulation.control` and
  :meth:`~hqp_env.sim.simulation.TransportSimulation.advance` (noise, true errors, targets);
- env layer: the rest, what :mod:`hqp_env.envs` adds (action, reward, termination,
  observation without its sensing, Gymnasium's wrappers).

The split wraps these methods with timers, which adds about 1 us per call; the steps per
second are measured without the wrappers. The issue's target is 4000 steps/s
for 4 robots.
"""

from __future__ import annotations

import time

import gymnasium as gym
import numpy as np

import hqp_env  # noqa: F401 (registers the environments)

CASES = ((4, "experiment"), (6, "sim2"))
STEPS = 1500  # timed steps per case (several episodes when they end early)


def run(env: gym.Env, steps: int) -> float:
    """Wall time [s] of ``steps`` env steps with zero actions, resetting as episodes end."""
    action = np.zeros(env.action_space.shape, dtype=np.float32)
    env.reset(seed=0)
    start = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    return time.perf_counter() - start


class Timer:
    """Wraps a bound method and sums its wall time, apart from while ``within`` runs.

    Args:
        owner: the object whose method is wrapped.
        name: the method's name.
        within: another timer; the time of the calls made while it runs is summed apart
            (``nested``), so that a part is not counted twice.
    """

    def __init__(self, owner: object, name: str, within: Timer | None = None) -> None:
        self.total = 0.0
        self.nested = 0.0
        self.calls = 0
        self.running = False
        method = getattr(owner, name)

        def timed(*args, **kwargs):
            inside = within is not None and within.running
            self.running = True
            start = time.perf_counter()
            try:
                return method(*args, **kwargs)
            finally:
                elapsed = time.perf_counter() - start
                self.running = False
                self.calls += 1
                if inside:
                    self.nested += elapsed
                else:
                    self.total += elapsed

        setattr(owner, name, timed)


def split(env: gym.Env, steps: int) -> dict[str, float]:
    """Mean time per step [us] of each part of the module doc, timers installed.

    Also ``sense calls``: World.sense calls per step.
    """
    action = np.zeros(env.action_space.shape, dtype=np.float32)
    core = env.unwrapped.core
    names = ("world", "controller", "sensing", "sensing in control", "advance", "control")
    totals = dict.fromkeys((*names, "total", "sense calls"), 0.0)
    done = 0
    while done < steps:
        env.reset(seed=done)
        simulation = core.simulation
        world = Timer(simulation.world, "step")
        controller = Timer(simulation.controller, "step")
        advance = Timer(simulation, "advance")
        control = Timer(simulation, "control", within=advance)  # advance's call is cached
        sensing = Timer(simulation.world, "sense", within=control)
        start = time.perf_counter()
        while done < steps:
            _, _, terminated, truncated, _ = env.step(action)
            done += 1
            if terminated or truncated:
                break
        totals["total"] += time.perf_counter() - start
        parts = (
            world.total,
            controller.total,
            sensing.total + sensing.nested,
            sensing.nested,
            advance.total,
            control.total,
        )
        for name, value in zip(names, parts, strict=True):
            totals[name] += value
        totals["sense calls"] += sensing.calls
    mean = {name: value / steps * 1e6 for name, value in totals.items()}
    simulated = mean["advance"] + mean["control"]
    observation_sensing = mean["sensing"] - mean["sensing in control"]
    return {
        "world": mean["world"],
        "controller": mean["controller"],
        "sensing": mean["sensing"],
        "simulation": simulated - mean["world"] - mean["controller"] - mean["sensing in control"],
        "env layer": mean["total"] - simulated - observation_sensing,
        "sense calls": totals["sense calls"] / steps,
    }


def main() -> None:
    columns = ("world", "controller", "sensing", "simulation", "env layer")
    print(f"{'robots':>6} {'scenario':>10} {'steps/s':>8} {'step [us]':>10}", end="")
    print("".join(f" {name:>11}" for name in columns), f"{'senses':>7}")
    for n, scenario in CASES:
        env = gym.make("hqp_env/Transport-v0", scenario=scenario, action_mode="residual")
        run(env, 100)  # warm-up: imports, piqp set-ups, caches
        rate = STEPS / run(env, STEPS)
        parts = split(env, STEPS)
        print(f"{n:>6} {scenario:>10} {rate:>8.0f} {1e6 / rate:>10.0f}", end="")
        print("".join(f" {parts[name]:>11.0f}" for name in columns), end="")
        print(f" {parts['sense calls']:>7.1f}")
        env.close()
    print("mean times per env step [us], timed parts with their timers; one process")


if __name__ == "__main__":
    main()
