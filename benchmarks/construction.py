"""What the two remaining construction shortcuts save, against the checked constructors.

Run: ``.venv/bin/python benchmarks/construction.py``. The world builds two
:class:`~hqp_env.common.proximity.Proximity` (individual and team readings) and one
:class:`~hqp_env.world.readouts.Readout` every control period through
:func:`hqp_env.common.frozen.unchecked`, skipping the checks of their ``__post_init__`` that
their code meets by construction. This prints, per object, the best time of the checked
constructor and of the shortcut over many calls, and the saving as a share of one world step
and of one env step, measured in the same process (``benchmarks/world_step.py`` and
``benchmarks/env_step.py`` measure those steps alone). The project keeps a shortcut only
where it saves at least 2 % of the step it is part of.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import timeit

import gymnasium as gym
import numpy as np

import hqp_env  # noqa: F401 (registers the envs)
from hqp_env.common.frozen import unchecked
from hqp_env.common.proximity import Proximity
from hqp_env.world.readouts import Contacts, Readout


def best_us(function, number: int) -> float:
    """The best mean time of ``function`` [µs] over 9 repeats of ``number`` calls."""
    return min(timeit.repeat(function, number=number, repeat=9)) / number * 1e6


def main() -> None:
    rng = np.random.default_rng(0)
    table = rng.uniform(size=(6, 5))
    owners = np.arange(6) % 4
    readout = {
        "time": 0.0,
        "poses": np.zeros((4, 3)),
        "velocities": np.zeros((4, 3)),
        "payload_pose": np.zeros(3),
        "pin_forces": np.zeros(4),
        "lateral_slip": np.zeros(4),
        "wheel_speeds_commanded": np.zeros((4, 2)),
        "wheel_speeds_achieved": np.zeros((4, 2)),
        "contacts": Contacts(),
        "wheel_slip": np.zeros((4, 2)),
    }
    for value in readout.values():
        if isinstance(value, np.ndarray):
            value.setflags(write=False)
    points, distances, normals = table[:, 1:3], table[:, 0], table[:, 3:5]
    cases = {
        "Proximity (x2 a period)": (
            lambda: Proximity(points, distances, normals, owners),
            lambda: unchecked(
                Proximity, points=points, distances=distances, normals=normals, owners=owners
            ),
            2,
        ),
        "Readout": (lambda: Readout(**readout), lambda: unchecked(Readout, **readout), 1),
    }
    env = gym.make("hqp_env/Transport-v0", scenario="experiment")
    env.reset(seed=0)
    zero = np.zeros(env.action_space.shape)
    world = env.unwrapped.core.simulation.world
    commands = np.zeros((4, 2))

    def env_step() -> None:
        if env.step(zero)[2]:
            env.reset(seed=0)

    env_us = best_us(env_step, 200)
    world_us = best_us(lambda: world.step(commands), 200)
    print(f"world step {world_us:.1f} us, env step {env_us:.1f} us (experiment, 4 robots)")
    print(f"{'object':>24} {'checked':>9} {'shortcut':>9} {'saved':>7} {'world':>7} {'env':>7}")
    for name, (checked, shortcut, per_period) in cases.items():
        full, fast = best_us(checked, 20000), best_us(shortcut, 20000)
        saved = per_period * (full - fast)
        print(
            f"{name:>24} {full:>7.2f}us {fast:>7.2f}us {saved:>5.2f}us "
            f"{saved / world_us:>7.1%} {saved / env_us:>7.1%}"
        )


if __name__ == "__main__":
    main()
