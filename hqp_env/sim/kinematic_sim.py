r"""A kinematic simulator for tests and quick runs: exact unicycle integration, round obstacles.

No physics engine: each robot follows ẋ = v cos θ, ẏ = v sin θ, θ̇ = ω with (v, ω) held over
the period dt, integrated exactly:

.. math::
    θ^+ = θ + ω\,dt, \quad
    x^+ = x + \frac{v}{ω}(\sin θ^+ - \sin θ), \quad
    y^+ = y - \frac{v}{ω}(\cos θ^+ - \cos θ)

(straight-line limit for |ω| dt below 1e-9). Obstacles are discs, sensed exactly.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from hqp_env.common.unicycle import offset_points
from hqp_env.control.controller import Stage, TransportController
from hqp_env.control.tasks import Proximity

__all__ = ["KinematicLog", "KinematicSimulator", "disc_proximity", "run_kinematic"]


def disc_proximity(
    queries: np.ndarray,
    centers: np.ndarray,
    radii: np.ndarray,
    sensor_range: float,
    with_owners: bool,
) -> Proximity:
    """Closest points of discs to query points, for the discs within ``sensor_range`` [m].

    Args:
        queries: query points [m], shape (q, 2).
        centers: disc centres [m], shape (k, 2).
        radii: disc radii [m], shape (k,).
        sensor_range: signed distances [m] below this are sensed (strictly, as pymunk's
            query in the world).
        with_owners: record the query index of every reading (individual readings).
    """
    offset = queries[:, None, :] - centers[None, :, :]
    gap = np.linalg.norm(offset, axis=2)
    query_index, disc_index = np.nonzero(gap - radii[None, :] < sensor_range)
    normals = (
        offset[query_index, disc_index] / np.maximum(gap[query_index, disc_index], 1e-12)[:, None]
    )
    points = centers[disc_index] + radii[disc_index, None] * normals
    distances = gap[query_index, disc_index] - radii[disc_index]
    return Proximity(points, distances, normals, query_index if with_owners else None)


class KinematicSimulator:
    """Unicycle robots among disc obstacles.

    Args:
        poses: initial centre poses (x, y, θ) [m, m, rad], shape (n, 3).
        obstacle_centers: disc centres [m], shape (k, 2).
        obstacle_radii: disc radii [m], shape (k,).
        dt: control period [s].
    """

    def __init__(
        self,
        poses: np.ndarray | Sequence[Sequence[float]],
        obstacle_centers: np.ndarray | Sequence[Sequence[float]] = (),
        obstacle_radii: np.ndarray | Sequence[float] = (),
        dt: float = 0.05,
    ) -> None:
        self.poses = np.array(poses, dtype=float)
        if self.poses.ndim != 2 or self.poses.shape[1] != 3 or not np.isfinite(self.poses).all():
            raise ValueError(f"poses must be a finite (n, 3) array, got shape {self.poses.shape}")
        self.obstacle_centers = np.asarray(obstacle_centers, dtype=float).reshape(-1, 2)
        self.obstacle_radii = np.asarray(obstacle_radii, dtype=float).reshape(-1)
        if self.obstacle_radii.shape[0] != self.obstacle_centers.shape[0]:
            raise ValueError(
                f"{self.obstacle_centers.shape[0]} obstacle centres but "
                f"{self.obstacle_radii.shape[0]} radii; give one radius per centre"
            )
        if not np.all(self.obstacle_radii > 0):
            raise ValueError(f"obstacle radii must be > 0, got {self.obstacle_radii.tolist()}")
        if not dt > 0:
            raise ValueError(f"dt must be > 0 s, got {dt}")
        self.dt = dt
        self.time = 0.0

    def step(self, commands: np.ndarray) -> np.ndarray:
        """Advance one period with commands (v, ω) of shape (n, 2); return the new poses."""
        v, omega = commands[:, 0], commands[:, 1]
        x, y, theta = self.poses.T
        turn = omega * self.dt
        new_theta = theta + turn
        straight = np.abs(turn) < 1e-9
        safe_omega = np.where(straight, 1.0, omega)
        arc_x = np.where(
            straight,
            v * self.dt * np.cos(theta),
            v / safe_omega * (np.sin(new_theta) - np.sin(theta)),
        )
        arc_y = np.where(
            straight,
            v * self.dt * np.sin(theta),
            -v / safe_omega * (np.cos(new_theta) - np.cos(theta)),
        )
        self.poses = np.column_stack((x + arc_x, y + arc_y, new_theta))
        self.time += self.dt
        return self.poses

    def sense(self, offset_length: float, sensor_range: float) -> tuple[Proximity, Proximity]:
        """Individual readings (from every offset point) and team readings (from the centroid)."""
        points = offset_points(self.poses, offset_length)
        args = (self.obstacle_centers, self.obstacle_radii, sensor_range)
        individual = disc_proximity(points, *args, with_owners=True)
        team = disc_proximity(points.mean(axis=0, keepdims=True), *args, with_owners=False)
        return individual, team

    def clearance(self, offset_length: float) -> float:
        """Smallest signed distance [m] of an offset point to an obstacle (inf without any)."""
        if not self.obstacle_radii.size:
            return float("inf")
        points = offset_points(self.poses, offset_length)
        gaps = np.linalg.norm(points[:, None, :] - self.obstacle_centers[None], axis=2)
        return float((gaps - self.obstacle_radii).min())


@dataclass(frozen=True)
class KinematicLog:
    """Time series of a kinematic run, one row per control step.

    Attributes:
        times: step start times [s], shape (T,).
        poses: robot poses at step start, shape (T, n, 3).
        commands: commands applied, shape (T, n, 2).
        stages: stage of each step, length T.
        formation_errors: d - d* [m] per edge, shape (T, m).
        navigation_errors: (p_c - p_d, wrap(ψ - ψ_d)) [m, m, rad], shape (T, 3).
        clearances: smallest offset-point clearance to an obstacle [m], shape (T,).
        fallbacks: steps where the solver failed and zero was sent, shape (T,).
    """

    times: np.ndarray
    poses: np.ndarray
    commands: np.ndarray
    stages: tuple[Stage, ...]
    formation_errors: np.ndarray
    navigation_errors: np.ndarray
    clearances: np.ndarray
    fallbacks: np.ndarray


def run_kinematic(
    controller: TransportController,
    simulator: KinematicSimulator,
    goal: np.ndarray | Sequence[float],
    duration: float,
    sensor_range: float = 3.0,
) -> KinematicLog:
    """Run the controller on the simulator for ``duration`` seconds towards ``goal``."""
    goal = np.asarray(goal, dtype=float)
    rows: dict[str, list] = {key: [] for key in KinematicLog.__dataclass_fields__}
    offset = controller.params.offset_length
    for _ in range(round(duration / simulator.dt)):
        individual, team = simulator.sense(offset, sensor_range)
        output = controller.step(simulator.poses, goal, individual, team)
        points = offset_points(simulator.poses, offset)
        rows["times"].append(simulator.time)
        rows["poses"].append(simulator.poses.copy())
        rows["commands"].append(output.commands)
        rows["stages"].append(output.stage)
        rows["formation_errors"].append(controller.formation.error(points))
        rows["navigation_errors"].append(controller.navigation.error(points, goal))
        rows["clearances"].append(simulator.clearance(offset))
        rows["fallbacks"].append(output.fallback)
        simulator.step(output.commands)
    return KinematicLog(
        times=np.array(rows["times"]),
        poses=np.array(rows["poses"]),
        commands=np.array(rows["commands"]),
        stages=tuple(rows["stages"]),
        formation_errors=np.array(rows["formation_errors"]),
        navigation_errors=np.array(rows["navigation_errors"]),
        clearances=np.array(rows["clearances"]),
        fallbacks=np.array(rows["fallbacks"]),
    )
