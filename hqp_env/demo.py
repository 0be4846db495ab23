"""The controller on a kinematic simulation of the paper's 2 m square, printing its errors.

``python -m hqp_env.demo`` runs the paper's experiment mission without physics: four robots
start near (2.5, -2.0, 0°), form the square (S1), switch to carrying (S2) and drive to
(12, -4, 90°) past a round obstacle, then back. Printed: per leg, the S1 duration, the largest
inter-distance error during S2 (after the switch transient), the final position and heading
errors, the smallest obstacle clearance, the largest wheel speed and the number of solver
fallbacks; then the mean wall time per simulated step (controller, simulator and logging).
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Sequence

import numpy as np

from hqp_env.controller import Stage, TransportController
from hqp_env.kinematic_sim import KinematicLog, KinematicSimulator, run_kinematic
from hqp_env.kinematics import wheel_speeds

SQUARE = np.array([[1.0, 1.0], [1.0, -1.0], [-1.0, -1.0], [-1.0, 1.0]])
FRONT = np.array([0.5, 0.5, 0.0, 0.0])
START = np.array([2.5, -2.0, 0.0])
GOAL = np.array([12.0, -4.0, np.pi / 2])
OBSTACLES = (np.array([[7.0, -1.5]]), np.array([0.4]))


def _start_poses(seed: int, offset_length: float) -> np.ndarray:
    rng = np.random.default_rng(seed)
    c, s = np.cos(START[2]), np.sin(START[2])
    points = SQUARE @ np.array([[c, s], [-s, c]]) + START[:2]
    poses = np.column_stack((points[:, 0] - offset_length, points[:, 1], np.zeros(4)))
    return poses + rng.normal(0.0, [0.1, 0.1, 0.1], (4, 3))


def _leg_summary(name: str, log: KinematicLog, controller: TransportController, dt: float) -> str:
    carrying = np.array([stage is Stage.CARRYING for stage in log.stages])
    p = controller.params
    switch = int(np.argmax(carrying)) if carrying.any() else len(carrying)
    forming_time = switch * dt if carrying.any() else float("nan")
    settled = carrying.copy()
    settled[: switch + round(1.0 / dt)] = False
    s2_error = np.abs(log.formation_errors[settled]).max() if settled.any() else float("nan")
    wheels = np.abs(wheel_speeds(log.commands.reshape(-1, 2), p.wheel_radius, p.track_width))
    final = log.navigation_errors[-1]
    return (
        f"{name:<8} {forming_time:>7.2f} {s2_error:>12.2e} "
        f"{np.hypot(final[0], final[1]):>10.2e} {np.degrees(abs(final[2])):>10.3f} "
        f"{log.clearances.min():>10.3f} {wheels.max():>10.3f} {int(log.fallbacks.sum()):>9d}"
    )


def main(argv: Sequence[str] | None = None) -> None:
    """Run the demo mission and print its errors."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dt", type=float, default=0.02, help="control period [s]")
    parser.add_argument("--leg-time", type=float, default=40.0, help="time per leg [s]")
    parser.add_argument("--seed", type=int, default=0, help="seed of the start perturbation")
    args = parser.parse_args(argv)

    controller = TransportController(SQUARE, FRONT)
    simulator = KinematicSimulator(
        _start_poses(args.seed, controller.params.offset_length), *OBSTACLES, dt=args.dt
    )
    print(f"hqp-env demo: 4 robots, 2 m square, dt = {args.dt} s, kinematic simulation")
    print(
        f"{'leg':<8} {'S1 [s]':>7} {'S2 |e| [m]':>12} {'pos [m]':>10} {'psi [deg]':>10} "
        f"{'clear [m]':>10} {'wheel':>10} {'fallback':>9}"
    )
    start = time.perf_counter()
    steps = 0
    for name, goal in (("out", GOAL), ("back", START)):
        log = run_kinematic(controller, simulator, goal, args.leg_time, sensor_range=3.0)
        steps += len(log.times)
        print(_leg_summary(name, log, controller, args.dt))
    wall = time.perf_counter() - start
    print(
        f"S1: time to the switch (nan: never); S2 |e|: largest inter-distance error from 1 s "
        f"after the switch; wheel: largest wheel speed [rad/s] (limit "
        f"{controller.params.wheel_speed_max}); fallback: solver failures; "
        f"{steps} steps in {wall:.2f} s ({wall / steps * 1e6:.0f} us per simulated step)"
    )


if __name__ == "__main__":
    main()
