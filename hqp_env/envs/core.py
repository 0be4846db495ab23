"""One episode of cooperative transport, shared by the Gymnasium and PettingZoo adapters.

:class:`TransportCore` owns the episode's :class:`~hqp_env.sim.simulation.TransportSimulation`
(the one simulation core) and adds what RL needs on top of it: actions through the action
mode, the reward components, the safety cost, termination and truncation, and the features
the observations are made of. Per step:

1. the action is turned into commands with the controller's output at the current state
   (:mod:`hqp_env.envs.actions`);
2. :meth:`~hqp_env.sim.simulation.TransportSimulation.advance` applies them for one period;
3. the reward, cost and episode end are read from the period's record;
4. the controller's output at the new state is computed (it is part of the observation),
   unless the last goal has been reached.

An episode ends (``terminated``) when the last goal is reached, at a contact (unless
``terminate_on_collision`` is off) or at a formation breach (true ||d - d*|| more than
``formation_limit`` above the lowest value it has reached so far in the episode, its value at
reset included); it is ``truncated`` when the time limit passes first. In S2 the pins hold
the shape, so a breach is mostly an S1 event; pulling against the pins shows as pin forces,
which the reward penalises.

The localisation noise of an episode is drawn from a generator seeded from the
environment's generator (``reset(seed)``), not from ``scenario.seed``: with noise on, the
a = 0 episode equals ``TransportSimulation(scenario, rng=...)`` given that same generator,
not :func:`~hqp_env.sim.mission.run_mission` (which seeds from ``scenario.seed``).
"""

from __future__ import annotations

import math
import os
from typing import Any, NamedTuple

import numpy as np

from hqp_env.control.controller import ControlOutput, Stage
from hqp_env.envs.actions import DEFAULT_GAIN, RESIDUAL_FRACTION, ActionMap, largest_speeds
from hqp_env.envs.config import ACTION_MODES, EpisodeConfig, PlantOptions, check_for_params
from hqp_env.envs.history import HISTORY_FEATURES, PLANT_FEATURES, RobotHistory, plant_features
from hqp_env.envs.observation import FeatureBuilder, Features
from hqp_env.envs.radius_estimate import ESTIMATE_FEATURES, RadiusEstimate
from hqp_env.envs.reward import (
    RewardWeights,
    mean_pin_force,
    navigation_distance,
    reward_terms,
)
from hqp_env.envs.scenario_source import ScenarioSource
from hqp_env.scenarios import Scenario
from hqp_env.sim.simulation import TransportSimulation

__all__ = ["StepOutcome", "TransportCore"]

_NOISE_SEED_BOUND = 2**63 - 1
_STAGE_NAMES = {stage: stage.value for stage in Stage}  # a dict look-up: cheaper than .value


class StepOutcome(NamedTuple):
    """What one step gives back, besides the observation (a named tuple: cheap to build).

    Attributes:
        reward: the sum of the reward components.
        terminated: success, collision (if it terminates) or formation breach.
        truncated: the time limit passed first.
        info: the components and diagnostics (see :meth:`TransportCore.step`).
    """

    reward: float
    terminated: bool
    truncated: bool
    info: dict[str, Any]


class TransportCore:
    """An episode's simulation, actions, reward and end.

    Args:
        scenario: built-in name, ``"random"``, file path or :class:`Scenario`.
        action_mode: ``"residual"``, ``"gain_residual"``, ``"direct"`` or ``"safe_residual"``.
        episode: start, scales, limits and slots.
        plant: disturbances and noise.
        weights: reward weights.

    Raises:
        ValueError: for an unknown action mode, a scenario that cannot be prepared (or, with
            the planner, has a leg without a path), an ``n_robots`` that differs from a fixed
            scenario's count, or a ``dt`` or ``action_scale`` too large for the scenario's
            robots.
    """

    def __init__(
        self,
        scenario: str | os.PathLike[str] | Scenario,
        action_mode: str,
        episode: EpisodeConfig,
        plant: PlantOptions,
        weights: RewardWeights,
    ) -> None:
        if action_mode not in ACTION_MODES:
            raise ValueError(f"action_mode must be one of {ACTION_MODES}, got {action_mode!r}")
        self.action_mode = action_mode
        self.episode = episode
        self.weights = weights
        self.source = ScenarioSource(
            scenario, episode.start, plant, episode.n_robots, episode.planner
        )
        check_for_params(episode, self.source.params, action_mode)
        self.n = self.source.n
        self._current: TransportSimulation | None = None
        self.output: ControlOutput | None = None
        self.finished = True
        self._builder: FeatureBuilder | None = None
        self._actions: ActionMap | None = None
        self._features: Features | None = None
        self._builder_scenario: Scenario | None = None
        self._max_steps = 0
        self._steps = 0
        self._goals_reached = 0
        self._lowest_error = math.inf
        self._distance = 0.0
        self._history = RobotHistory(self.n, episode.history, largest_speeds(self.source.params))
        self._radius_estimate = (
            RadiusEstimate(self.n, self.source.params.track_width)
            if episode.radius_estimate
            else None
        )
        self._plant: np.ndarray | None = None

    @property
    def extra_width(self) -> int:
        """Numbers added to every robot's observation: 8 per period, 1 estimate, 3 privileged."""
        estimate = ESTIMATE_FEATURES if self.episode.radius_estimate else 0
        privileged = PLANT_FEATURES if self.episode.privileged else 0
        return HISTORY_FEATURES * self.episode.history + estimate + privileged

    @property
    def action_scale(self) -> np.ndarray:
        """(s_v [m/s], s_ω [rad/s]) that an action of 1 stands for (gains in ``gain_residual``).

        Raises:
            RuntimeError: before the first :meth:`reset`.
        """
        if self._actions is None:
            raise RuntimeError("the environment has no episode yet; call reset()")
        return self._actions.scale.copy()

    @property
    def simulation(self) -> TransportSimulation:
        """The current episode's simulation.

        Raises:
            RuntimeError: before the first :meth:`reset`.
        """
        if self._current is None:
            raise RuntimeError("the environment has no episode yet; call reset() first")
        return self._current

    def reset(self, rng: np.random.Generator) -> dict[str, Any]:
        """Start an episode; its scenario (if random) and its noise are drawn from ``rng``.

        The noise generator is ``default_rng(rng.integers(2**63 - 1))``, drawn after the
        scenario (module doc). With the planner, the simulation tracks the scenario's
        waypoints (:class:`~hqp_env.envs.scenario_source.EpisodeScenario`).

        Returns:
            The reset info: stage, true formation error [m], time [s] and scenario name.

        Raises:
            ValueError: with the planner, for a random scenario with a leg without a path.
        """
        scenario, waypoints = self.source.draw(rng)
        noise = np.random.default_rng(int(rng.integers(_NOISE_SEED_BOUND)))
        simulation = TransportSimulation(
            scenario, dt=self.episode.dt, rng=noise, waypoints=waypoints
        )
        self._current = simulation
        if scenario is not self._builder_scenario:  # a new (random) scenario, or the first
            self._builder = FeatureBuilder(scenario, self.episode.obstacle_slots)
            self._builder_scenario = scenario
            scale = self.episode.action_scale
            if scale is None and self.action_mode == "gain_residual":
                scale = (DEFAULT_GAIN, DEFAULT_GAIN)
            elif scale is None:
                fraction = 1.0 if self.action_mode == "direct" else RESIDUAL_FRACTION
                scale = fraction * largest_speeds(scenario.params)
            self._actions = ActionMap(self.action_mode, np.asarray(scale))
        limit = self.episode.time_limit or scenario.duration
        self._max_steps = math.ceil(limit / self.episode.dt - 1e-9)
        self._steps = 0
        self._goals_reached = 0
        self.output = simulation.control()
        points = simulation.true_points()
        distances = simulation.formation.error(points)
        start_error = math.sqrt(distances @ distances)
        self._lowest_error = start_error
        self._distance = self._target_distance(points)
        self._features = None
        self._history.clear()
        if self._radius_estimate is not None:
            self._radius_estimate.clear()
        if self.episode.privileged:
            self._plant = plant_features(scenario.disturbances, self.n)
        self.finished = False
        return {
            "stage": _STAGE_NAMES[self.output.stage],
            "formation_error": start_error,
            "time": simulation.time,
            "scenario": scenario.name,
        }

    def step(self, action: np.ndarray) -> StepOutcome:
        """Apply a checked (n, 2) action for one control period.

        The info holds the reward components (``progress``, ``formation``, ``pin_force``,
        ``collision``, ``success``, ``duration``; their sum is the reward), ``cost`` (1.0 at
        a contact or a formation breach, else 0.0), ``is_success``, ``collided``,
        ``formation_breach``, ``formation_error`` (true ||d - d*|| [m]),
        ``payload_mounted``, ``mean_pin_force`` (the team's mean pin force [N] at the
        period's end, 0 unmounted), ``stage`` (``"S1"`` or ``"S2"``, the stage that produced the
        period's command), ``goals_reached``, ``fallback`` (the controller's solver failed, or
        in ``safe_residual`` mode the tracking QP did, and a zero command was sent) and ``time``
        [s]. All are plain Python values.

        Raises:
            RuntimeError: before :meth:`reset` or after the episode has ended.
        """
        simulation = self.simulation
        if self.finished:
            raise RuntimeError("the episode has ended (terminated or truncated); call reset()")
        output = self.output
        assert output is not None and self._actions is not None
        commands, track_failed = self._actions.commands(action, output, simulation.controller)
        record = simulation.advance(commands)
        readout = record.readout
        self._history.record(
            action, commands, readout.poses, readout.velocities, readout.wheel_slip
        )
        if self._radius_estimate is not None:
            self._radius_estimate.record(
                commands, readout.poses, readout.velocities, readout.wheel_slip
            )
        self._steps += 1
        self._goals_reached += record.goal_reached
        collided = readout.contacts.count > 0
        succeeded = simulation.done
        error = record.formation_error
        error_norm = math.sqrt(error @ error)
        breach = error_norm > self._lowest_error + self.episode.formation_limit
        self._lowest_error = min(self._lowest_error, error_norm)
        distance = navigation_distance(record.navigation_error, self.weights.heading_length)
        team_pin_force = mean_pin_force(readout.pin_forces)
        terms = reward_terms(
            self.weights,
            dt=readout.time - record.time,
            distance_before=self._distance,
            distance_after=distance,
            formation_error=error_norm,
            pin_force=team_pin_force,
            collided=collided,
            succeeded=succeeded,
        )
        terminated = succeeded or breach or (collided and self.episode.terminate_on_collision)
        truncated = not terminated and self._steps >= self._max_steps
        self.finished = terminated or truncated
        self.output = None if succeeded else simulation.control()
        if simulation.target is record.target:
            self._distance = distance
        elif not succeeded:
            self._distance = self._target_distance(simulation.true_points())
        self._features = None
        info: dict[str, Any] = {
            **terms,
            "cost": 1.0 if collided or breach else 0.0,
            "is_success": succeeded,
            "collided": collided,
            "formation_breach": breach,
            "formation_error": error_norm,
            "stage": _STAGE_NAMES[output.stage],
            "goals_reached": self._goals_reached,
            "fallback": output.fallback or track_failed,
            "time": readout.time,
            "payload_mounted": readout.pin_forces is not None,
            "mean_pin_force": team_pin_force,
        }
        return StepOutcome(float(sum(terms.values())), terminated, truncated, info)

    def features(self) -> Features:
        """The features of the current state (computed once per step).

        Raises:
            RuntimeError: before the first :meth:`reset`.
        """
        if self._features is None:
            simulation = self.simulation  # the clear error before the first reset
            assert self._builder is not None
            self._features = self._builder.features(simulation, self.output)
        return self._features

    def robot_extras(self) -> np.ndarray | None:
        """Every robot's history, radius estimate and privileged plant, (n, :attr:`extra_width`).

        ``None`` when :attr:`extra_width` is 0 (:mod:`hqp_env.envs.history`,
        :mod:`hqp_env.envs.radius_estimate`).
        """
        if self.extra_width == 0:
            return None
        parts = [self._history.rows()]
        if self._radius_estimate is not None:
            parts.append(self._radius_estimate.features())
        if self._plant is not None:
            parts.append(self._plant)
        return np.hstack(parts)

    def _target_distance(self, points: np.ndarray) -> float:
        """D [m] of the current target at true offset points ``points``."""
        simulation = self.simulation
        target = simulation.target
        assert target is not None
        error = simulation.navigation.error(points, target.pose)
        return navigation_distance(error, self.weights.heading_length)
