"""The scenario of each episode: resolved once, or drawn per reset, then prepared.

Preparing applies the episode options to a scenario with
:meth:`~hqp_env.scenarios.Scenario.with_changes` (each change validated): first the
controller settings (the ``controller`` keyword and the noise rule below), then the
``carrying`` start (robots placed in the exact desired shape, payload mounted) and the plant
options (disturbances and localisation noise) together. With the ``planner`` keyword the
prepared scenario then gets the waypoints of :func:`~hqp_env.planning.plan_waypoints`.

**Noise and the S1/S2 switch.** When the environment's ``position_noise`` /
``heading_noise`` keywords set the noise, the scenario's thresholds are raised to at least
those of :func:`~hqp_env.scenarios.thresholds.noise_thresholds` (its module gives the rule):
the switch to S2 happens within a few steps once formed, and the noise alone does not throw
the team back to S1. A scenario's own thresholds are never lowered, and the ``controller``
keyword's values win over the rule.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any, NamedTuple

import numpy as np

from hqp_env.common.params import ControllerParams
from hqp_env.common.unicycle import offset_points
from hqp_env.control.tasks import NavigationTask
from hqp_env.envs.config import PlantOptions
from hqp_env.envs.plant_draws import draw_plant
from hqp_env.planning import plan_waypoints
from hqp_env.scenarios import Noise, Scenario, random_scenario, resolve_scenario
from hqp_env.scenarios.geometry import placed_shape
from hqp_env.scenarios.thresholds import raised_thresholds
from hqp_env.world import Disturbances

__all__ = [
    "DEFAULT_RANDOM_ROBOTS",
    "EpisodeScenario",
    "ScenarioSource",
    "carrying_start",
]

_NOISE_FIELDS = {"position_noise": "position_std", "heading_noise": "heading_std"}
_SEED_BOUND = 2**31 - 1
DEFAULT_RANDOM_ROBOTS = 4
"""Robot count of ``scenario="random"`` when ``n_robots`` is not given."""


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


def _controller(scenario: Scenario, noise: Noise | None, explicit: Mapping[str, Any]) -> dict:
    """The scenario's controller overrides, raised for ``noise`` (if given), then ``explicit``."""
    if noise is None:
        return {**scenario.controller, **explicit}
    own = scenario.params
    offset_length = explicit.get("offset_length", own.offset_length)
    raised = raised_thresholds(own, scenario.n, noise, offset_length)
    return {**scenario.controller, **raised, **explicit}


def _prepared(scenario: Scenario, start: str, plant: PlantOptions) -> Scenario:
    changes: dict[str, object] = {}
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
    if noise or plant.controller:
        controller = _controller(scenario, changes.get("noise"), plant.controller or {})
        try:
            scenario = scenario.with_changes(controller=controller)
        except ValueError as error:
            raise ValueError(f"controller keyword: {error}") from error
    if start == "carrying" and not scenario.payload_mounted:
        changes.update(robots=carrying_start(scenario), payload_mounted=True)
    return scenario.with_changes(**changes) if changes else scenario


def _planned(scenario: Scenario) -> list[np.ndarray]:
    """The planner's waypoints of a prepared scenario, one (k_i, 2) array per goal [m].

    Raises:
        ValueError: for a leg without a path (the message names the scenario and the goal).
    """
    try:
        return plan_waypoints(scenario)
    except ValueError as error:
        raise ValueError(f"planner keyword: {error}") from error


class EpisodeScenario(NamedTuple):
    """The scenario of an episode and the waypoints its simulation tracks.

    Attributes:
        scenario: the prepared scenario.
        waypoints: per goal, the (k_i, 2) positions [m] to pass before it (for
            :class:`~hqp_env.sim.simulation.TransportSimulation`); ``None`` without the planner.
    """

    scenario: Scenario
    waypoints: list[np.ndarray] | None


class ScenarioSource:
    """Where episodes get their scenario from.

    Args:
        spec: a built-in name, ``"random"`` (a new :func:`~hqp_env.scenarios.random_scenario`
            per reset, seeded from the environment's generator), the path of a scenario file
            or a :class:`~hqp_env.scenarios.Scenario`.
        start: ``"carrying"`` or ``"mission"`` (see :class:`~hqp_env.envs.EpisodeConfig`).
        plant: disturbances, noise and controller settings to apply.
        n_robots: robot count of random scenarios (``None``: ``DEFAULT_RANDOM_ROBOTS``);
            for a fixed scenario ``None`` or its own count.
        planner: give every episode the waypoints of
            :func:`~hqp_env.planning.plan_waypoints` (planned once for a fixed scenario, per
            draw for random ones).

    Attributes:
        n: the robot count of every episode.
        params: the controller parameters of every episode's robots (a random scenario's
            are the defaults with the ``controller`` keyword's overrides).

    Raises:
        ValueError: for a scenario that cannot be resolved or prepared, an ``n_robots``
            that differs from a fixed scenario's robot count, or (with the planner) a fixed
            scenario with a leg that has no path.
    """

    def __init__(
        self,
        spec: str | os.PathLike[str] | Scenario,
        start: str,
        plant: PlantOptions,
        n_robots: int | None,
        planner: bool,
    ) -> None:
        self._start = start
        self._plant = plant
        self._planner = planner
        self._random = isinstance(spec, str) and spec == "random"
        if self._random:
            self._fixed = None
            self.n = n_robots if n_robots is not None else DEFAULT_RANDOM_ROBOTS
            try:
                self.params = ControllerParams(**(plant.controller or {}))
            except (TypeError, ValueError) as error:
                raise ValueError(f"controller keyword: {error}") from error
            return
        fixed = _prepared(resolve_scenario(spec), start, plant)
        self.n = fixed.n
        self.params = fixed.params
        if n_robots is not None and n_robots != self.n:
            raise ValueError(
                f"n_robots={n_robots} but the scenario {fixed.name!r} has {self.n} "
                "robots; n_robots only sets the robot count of scenario='random' (leave it out "
                "or give the scenario's count)"
            )
        self._fixed = self._with_waypoints(fixed)

    def draw(self, rng: np.random.Generator) -> EpisodeScenario:
        """The next episode's scenario (the same one unless ``spec`` is ``"random"``).

        A random scenario is drawn from ``rng`` first, then (with ``plant_ranges``) the
        episode's plant (:func:`~hqp_env.envs.plant_draws.draw_plant`).

        Raises:
            ValueError: with the planner, for a random scenario with a leg that has no path.
        """
        if self._fixed is not None:
            episode = self._fixed
        else:
            seed = int(rng.integers(_SEED_BOUND))
            scenario = _prepared(random_scenario(seed, n_robots=self.n), self._start, self._plant)
            episode = self._with_waypoints(scenario)
        ranges = self._plant.plant_ranges
        if not ranges:
            return episode
        scenario = episode.scenario
        base = scenario.disturbances
        drawn = {
            "actuator_lag": base.actuator_lag,
            "wheel_radius_ratio": base.wheel_radius_ratio,
            "traction_scale": base.traction_scale,
            **draw_plant(ranges, self.n, rng),
        }
        plant = Disturbances(**drawn)
        return EpisodeScenario(scenario.with_changes(disturbances=plant), episode.waypoints)

    def _with_waypoints(self, scenario: Scenario) -> EpisodeScenario:
        return EpisodeScenario(scenario, _planned(scenario) if self._planner else None)
