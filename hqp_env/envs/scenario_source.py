"""The scenario of each episode: resolved once, or drawn per reset, then prepared.

Preparing applies the episode options to a scenario with one
:meth:`~hqp_env.scenarios.Scenario.with_changes` (one validation): the ``carrying`` start
(robots placed in the exact desired shape, payload mounted) and the plant options
(disturbances and localisation noise).
"""

from __future__ import annotations

import os

import numpy as np

from hqp_env.envs.config import PlantOptions
from hqp_env.kinematics import offset_points
from hqp_env.scenarios import Noise, Scenario, random_scenario, resolve_scenario
from hqp_env.scenarios.geometry import placed_shape
from hqp_env.tasks import NavigationTask
from hqp_env.world import Disturbances

__all__ = ["ScenarioSource", "carrying_start"]

_NOISE_FIELDS = {"position_noise": "position_std", "heading_noise": "heading_std"}
_SEED_BOUND = 2**31 - 1


def carrying_start(scenario: Scenario) -> np.ndarray:
    """Robot poses in the exact desired shape at the scenario's start formation pose.

    The start formation pose (x, y, ψ) is that of the scenario's start offset points; every
    robot heads along the formation, θ_i = θ_0 + ψ (θ_0 the heading of the desired shape),
    with its centre l behind its offset point.

    Returns:
        Robot centre poses (x, y, θ) [m, m, rad], shape (n, 3).
    """
    l = scenario.params.offset_length
    navigation = NavigationTask(scenario.heading_weights, scenario.shape)
    pose = navigation.formation_pose(offset_points(scenario.robots, l))
    points = placed_shape(scenario.shape, pose)
    heading = navigation.reference_heading + pose[2]
    centres = points - l * np.array([np.cos(heading), np.sin(heading)])
    return np.column_stack((centres, np.full(scenario.n, heading)))


def _per_robot(value: float | tuple[float, ...] | list[float], n: int) -> float | tuple:
    """One number, or a sequence repeated (and cut) to n entries."""
    if isinstance(value, (tuple, list)) and len(value) != n:
        return tuple(value[index % len(value)] for index in range(n))
    return value


def _prepared(scenario: Scenario, start: str, plant: PlantOptions) -> Scenario:
    changes: dict[str, object] = {}
    if start == "carrying" and not scenario.payload_mounted:
        changes.update(robots=carrying_start(scenario), payload_mounted=True)
    overrides = plant.overrides()
    plant_fields = {
        name: _per_robot(value, scenario.n)
        for name, value in overrides.items()
        if name not in _NOISE_FIELDS
    }
    if plant_fields:
        base = scenario.disturbances
        merged = {
            "actuator_lag": base.actuator_lag,
            "wheel_radius_ratio": base.wheel_radius_ratio,
            "traction_scale": base.traction_scale,
            **plant_fields,
        }
        try:
            changes["disturbances"] = Disturbances(**merged)
        except ValueError as error:
            raise ValueError(f"disturbance keywords: {error}") from error
    noise = {
        _NOISE_FIELDS[name]: value for name, value in overrides.items() if name in _NOISE_FIELDS
    }
    if noise:
        base = scenario.noise
        merged_noise = {"position_std": base.position_std, "heading_std": base.heading_std}
        changes["noise"] = Noise(**{**merged_noise, **noise})
    return scenario.with_changes(**changes) if changes else scenario


class ScenarioSource:
    """Where episodes get their scenario from.

    Args:
        spec: a built-in name, ``"random"`` (a new :func:`~hqp_env.scenarios.random_scenario`
            per reset, seeded from the environment's generator), the path of a scenario file
            or a :class:`~hqp_env.scenarios.Scenario`.
        start: ``"carrying"`` or ``"mission"`` (see :class:`~hqp_env.envs.EpisodeConfig`).
        plant: disturbances and noise to apply.
        n_robots: robot count of random scenarios.

    Raises:
        ValueError: for a scenario that cannot be resolved or prepared.
    """

    def __init__(
        self,
        spec: str | os.PathLike[str] | Scenario,
        start: str,
        plant: PlantOptions,
        n_robots: int,
    ) -> None:
        self._start = start
        self._plant = plant
        self._random = isinstance(spec, str) and spec == "random"
        if self._random:
            self._fixed = None
            self.n = n_robots
        else:
            self._fixed = _prepared(resolve_scenario(spec), start, plant)
            self.n = self._fixed.n

    def draw(self, rng: np.random.Generator) -> Scenario:
        """The scenario of the next episode (the same one unless ``spec`` is ``"random"``)."""
        if self._fixed is not None:
            return self._fixed
        seed = int(rng.integers(_SEED_BOUND))
        return _prepared(random_scenario(seed, n_robots=self.n), self._start, self._plant)
