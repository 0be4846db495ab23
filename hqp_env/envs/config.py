"""The environments' keyword arguments, checked once at construction.

Every keyword of :class:`~hqp_env.envs.TransportEnv` and
:class:`~hqp_env.envs.TransportParallelEnv` besides ``scenario``, ``action_mode``,
``render_mode``, ``render_width`` and ``render_height`` belongs to one of three frozen
dataclasses: :class:`EpisodeConfig` (how an episode starts and ends), :class:`PlantOptions`
(disturbances the controller does not know about, and the ``controller`` settings) and
:class:`~hqp_env.envs.reward.RewardWeights`. :func:`split_options` sorts the
keywords into them and names any keyword it does not know.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields
from inspect import signature
from typing import Any, Literal

import numpy as np
import pymunk

from hqp_env.common.params import ControllerParams
from hqp_env.envs.actions import largest_speeds
from hqp_env.envs.plant_draws import checked_ranges
from hqp_env.envs.reward import RewardWeights
from hqp_env.world import RobotSpec, World
from hqp_env.world.specs import check_count, check_positive

__all__ = [
    "ACTION_MODES",
    "DISTURBED_PRESET",
    "MAX_SCALE_RATIO",
    "START_MODES",
    "EpisodeConfig",
    "PlantOptions",
    "check_for_params",
    "longest_period",
    "split_options",
]

ACTION_MODES = ("residual", "gain_residual", "direct", "safe_residual")
"""Accepted ``action_mode`` values (see :mod:`hqp_env.envs.actions`)."""
START_MODES = ("carrying", "mission")
"""Accepted ``start`` values: S2 with the payload mounted, or the scenario's full mission."""

DISTURBED_PRESET = {
    "actuator_lag": 0.3,
    "wheel_radius_ratio": (1.05, 0.95),
    "traction_scale": 0.5,
}
"""The ``disturbances="disturbed"`` preset (*ours*): wheels that follow their commands with a
0.3 s lag, wheel radii 5 % too large and too small on alternate robots (the pair repeats over
the team) and half the traction. The HQP alone still reaches its goals, with pin forces about
ten times larger and visible wheel slip (the tests measure them). The preset adds no
localisation noise: that is the scenario's and the ``position_noise`` / ``heading_noise``
keywords' (see :func:`~hqp_env.scenarios.thresholds.noise_thresholds`)."""


MAX_SCALE_RATIO = 10.0
"""Largest ``action_scale`` as a multiple of the largest speeds (*ours*): beyond it an action
is a saturation switch, and the ``safe_residual`` QP's numbers lose their precision."""

_WORLD_SUBSTEPS = signature(World).parameters["substeps"].default


def longest_period(params: ControllerParams, robot: RobotSpec | None = None) -> float:
    r"""The longest control period dt [s] the world's explicit slip-force law allows.

    The world steps N = 10 physics substeps h = dt / N per period, and
    :func:`~hqp_env.world.robots.check_stiffness` needs 2 k h / m <= 1 and
    k b² h / (2 I) <= 1 (k the slip stiffness, m the mass, I the body's moment, b the
    track), so dt <= N min(m / (2 k), 2 I / (k b²)): 0.5 s for the Husky.

    Args:
        params: the controller's parameters (their track width b).
        robot: the robot bodies; ``RobotSpec()`` (what the simulation builds) by default.
    """
    spec = robot if robot is not None else RobotSpec()
    moment = pymunk.moment_for_box(spec.mass, (spec.length, spec.width))
    k = spec.slip_stiffness
    substep = min(spec.mass / (2.0 * k), 2.0 * moment / (k * params.track_width**2))
    return _WORLD_SUBSTEPS * substep


@dataclass(frozen=True)
class EpisodeConfig:
    """How an episode starts, what the actions mean and when it ends.

    Attributes:
        start: ``"carrying"`` (default): S2 from the first step, the robots placed in the
            exact desired shape at the scenario's start formation pose (x, y, ψ of its start
            offset points), all heading along the formation, the payload mounted.
            ``"mission"``: the scenario as it is, S1 (forming, no payload) first unless the
            scenario mounts the payload from the start.
        action_scale: (v [m/s], ω [rad/s]) that an action of 1 stands for, a pair (list,
            tuple or array) of finite numbers > 0, each at most ``MAX_SCALE_RATIO`` (10) times
            the largest speed below (checked against the scenario's wheels). ``None``: the
            largest speeds the wheel limits allow, v_max = r max|ω_wheel| and
            ω_max = 2 v_max / b, in ``direct`` mode, and half of them in ``residual`` and
            ``safe_residual`` modes. In ``gain_residual`` mode the pair is dimensionless
            gains (g_v, g_ω), each in (0, 1] so that no command changes sign; ``None``:
            (0.25, 0.25).
        n_robots: robot count of ``scenario="random"`` (fixed, so that the spaces are);
            ``None`` (default): 4 for ``"random"``, the scenario's own count otherwise. Given
            with a fixed scenario, it must equal the scenario's count.
        dt: control period [s], > 0 and at most the longest period the physics allows
            (0.5 s for the Husky; see :func:`~hqp_env.envs.config.longest_period`).
        time_limit: episode length [s] before truncation; ``None``: the scenario's
            :attr:`~hqp_env.scenarios.Scenario.duration`.
        obstacle_slots: nearest obstacles observed per query point (the centroid in the
            centralised observation, each robot's offset point in the local ones), >= 1.
        formation_limit: the episode terminates with a formation breach when the true
            ||d - d*|| [m] exceeds the lowest value it has reached so far in the episode
            (its value at reset included) by more than this, > 0. Once the team has formed,
            pulling the robots this far out of shape is a breach. In S2 the pins hold the
            shape (pulling against them shows as pin forces, which the reward penalises), so
            a breach is mostly an S1 event.
        terminate_on_collision: end the episode at the first contact (robot or payload with
            an obstacle, robot with robot); otherwise only penalise it.
        planner: track the waypoints of :func:`~hqp_env.planning.plan_waypoints` before each
            goal (the corners of a path around the obstacles, as ``python -m
            baselines.evaluate --planner on`` does); planned once for a fixed scenario, per
            reset for ``"random"``. The observation's goal block and the progress reward then
            refer to the tracked target, the next waypoint while there is one (its heading
            the goal's). Off by default.
        history: H >= 0, the past control periods of every robot's action, command and
            achieved motion added to its observation (:mod:`hqp_env.envs.history`), what a
            policy needs to identify an unknown plant online; 0 (default) adds none.
        radius_estimate: add every robot's running least-squares estimate of its
            wheel-radius ratio over the episode so far, computed from the history's own
            quantities (:mod:`hqp_env.envs.radius_estimate`); off by default.
        privileged: add every robot's true plant (wheel-radius ratio, actuator lag,
            traction) to its observation, for an upper bound or a teacher; off by default.
    """

    start: Literal["carrying", "mission"] = "carrying"
    action_scale: tuple[float, float] | None = None
    n_robots: int | None = None
    dt: float = 0.05
    time_limit: float | None = None
    obstacle_slots: int = 3
    formation_limit: float = 0.25
    terminate_on_collision: bool = True
    planner: bool = False
    history: int = 0
    radius_estimate: bool = False
    privileged: bool = False

    def __post_init__(self) -> None:
        if self.start not in START_MODES:
            raise ValueError(f"start must be one of {START_MODES}, got {self.start!r}")
        if self.action_scale is not None:
            scale = self.action_scale
            if isinstance(scale, np.ndarray):
                scale = scale.tolist()
            if isinstance(scale, str) or not isinstance(scale, Sequence) or len(scale) != 2:
                raise ValueError(
                    f"action_scale must be a pair (v [m/s], ω [rad/s]) or None, got {scale!r}"
                )
            pair = (
                check_positive(scale[0], "action_scale[0]", unit="m/s"),
                check_positive(scale[1], "action_scale[1]", unit="rad/s"),
            )
            object.__setattr__(self, "action_scale", pair)
        for name, low in (("n_robots", 3), ("obstacle_slots", 1), ("history", 0)):
            value = getattr(self, name)
            if name == "n_robots" and value is None:
                continue
            object.__setattr__(self, name, check_count(value, name, low))
        object.__setattr__(self, "dt", check_positive(self.dt, "dt", unit="s"))
        if self.time_limit is not None:
            limit = check_positive(self.time_limit, "time_limit", unit="s")
            object.__setattr__(self, "time_limit", limit)
        formation_limit = check_positive(self.formation_limit, "formation_limit", unit="m")
        object.__setattr__(self, "formation_limit", formation_limit)
        for name in ("terminate_on_collision", "planner", "radius_estimate", "privileged"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"{name} must be True or False, got {getattr(self, name)!r}")


def check_for_params(
    episode: EpisodeConfig, params: ControllerParams, action_mode: str = "residual"
) -> None:
    """Check the episode's ``dt`` and ``action_scale`` against a scenario's robots.

    Args:
        episode: the episode's settings.
        params: the scenario's controller parameters.
        action_mode: the env's action mode; its ``action_scale`` is gains in
            ``gain_residual`` mode.

    Raises:
        ValueError: for a dt above :func:`longest_period`, an action scale above
            ``MAX_SCALE_RATIO`` times :func:`~hqp_env.envs.actions.largest_speeds`, or a
            gain above 1 in ``gain_residual`` mode.
    """
    longest = longest_period(params)
    if episode.dt > longest:
        raise ValueError(
            f"dt must be > 0 and <= {longest:.3g} s, the longest control period the physics "
            f"substeps keep stable, got {episode.dt!r}; use a shorter control period"
        )
    if episode.action_scale is not None and action_mode == "gain_residual":
        for index, value in enumerate(episode.action_scale):
            if value > 1.0:
                raise ValueError(
                    f"action_scale[{index}] is a gain in gain_residual mode and must be at "
                    f"most 1 (a command of u_hqp (1 + g a) that keeps its sign), got {value!r}"
                )
    elif episode.action_scale is not None:
        bound = MAX_SCALE_RATIO * largest_speeds(params)
        for index, (value, top, unit) in enumerate(
            zip(episode.action_scale, bound, ("m/s", "rad/s"), strict=True)
        ):
            if value > top:
                raise ValueError(
                    f"action_scale[{index}] must be at most {MAX_SCALE_RATIO:g} times the "
                    f"largest speed the wheels allow, {top:.3g} {unit}, got {value!r}"
                )


@dataclass(frozen=True)
class PlantOptions:
    """Disturbances, localisation noise and controller settings, on top of the scenario's own.

    Each field left at ``None`` keeps the scenario's value (or the preset's). The plant
    fields are those of :class:`~hqp_env.world.Disturbances` (one number, or one per robot,
    as a list, tuple or array); the noise fields those of :class:`~hqp_env.scenarios.Noise`.
    When a noise keyword is given, the S1/S2 switch thresholds are raised to suit the noise
    (:func:`~hqp_env.scenarios.thresholds.noise_thresholds`; never lowered).

    Attributes:
        disturbances: ``"scenario"`` (default) or ``"disturbed"`` for
            :data:`DISTURBED_PRESET` (plant only); the keywords below override either.
        actuator_lag: wheel-speed time constant τ [s], >= 0.
        wheel_radius_ratio: actual / assumed wheel radius, > 0; a sequence shorter than the
            team repeats over it.
        traction_scale: fraction of the nominal traction, > 0.
        position_noise: standard deviation of the localisation error in x and y [m], >= 0.
        heading_noise: standard deviation of the heading error [rad], >= 0.
        controller: :class:`~hqp_env.common.params.ControllerParams` overrides by field name (e.g.
            ``{"carry_threshold": 0.1}``), merged over the scenario's own and validated by
            the :class:`~hqp_env.scenarios.Scenario`; they win over the noise rule.
        plant_ranges: a new plant at every reset: ``{field: [low, high]}`` for any of
            ``wheel_radius_ratio``, ``actuator_lag`` [s] and ``traction_scale``, each robot's
            value drawn from U[low, high] (:mod:`hqp_env.envs.plant_draws`); a drawn field
            replaces the fixed keyword of the same name. ``None`` (default): no draws.
    """

    disturbances: Literal["scenario", "disturbed"] = "scenario"
    actuator_lag: float | Sequence[float] | None = None
    wheel_radius_ratio: float | Sequence[float] | None = None
    traction_scale: float | Sequence[float] | None = None
    position_noise: float | None = None
    heading_noise: float | None = None
    controller: Mapping[str, Any] | None = None
    plant_ranges: Mapping[str, Sequence[float]] | None = None

    def __post_init__(self) -> None:
        if self.disturbances not in ("scenario", "disturbed"):
            raise ValueError(
                f"disturbances must be 'scenario' or 'disturbed' (the preset), got "
                f"{self.disturbances!r}"
            )
        if self.controller is not None and not isinstance(self.controller, Mapping):
            raise ValueError(
                "controller must be a mapping of ControllerParams fields to values, e.g. "
                f"{{'carry_threshold': 0.1}}, got {self.controller!r}"
            )
        for name in _PLANT_AND_NOISE:
            value = getattr(self, name)
            if isinstance(value, np.ndarray):
                object.__setattr__(self, name, value.tolist())
        if self.plant_ranges is not None:
            object.__setattr__(self, "plant_ranges", checked_ranges(self.plant_ranges))

    def overrides(self) -> dict[str, Any]:
        """The plant and noise fields that change the scenario, the preset's first."""
        values: dict[str, Any] = dict(DISTURBED_PRESET) if self.disturbances == "disturbed" else {}
        for name in _PLANT_AND_NOISE:
            value = getattr(self, name)
            if value is not None:
                values[name] = value
        return values


_PLANT_AND_NOISE = (
    "actuator_lag",
    "wheel_radius_ratio",
    "traction_scale",
    "position_noise",
    "heading_noise",
)
_GROUPS = (EpisodeConfig, PlantOptions, RewardWeights)


def split_options(
    options: Mapping[str, Any],
) -> tuple[EpisodeConfig, PlantOptions, RewardWeights]:
    """Sort the environment keywords into their dataclasses, each validated.

    Raises:
        ValueError: for an unknown keyword (the message lists the known ones) or a bad value.
    """
    groups: list[dict[str, Any]] = [{} for _ in _GROUPS]
    names = [{item.name for item in fields(kind)} for kind in _GROUPS]
    for key, value in options.items():
        for index, known in enumerate(names):
            if key in known:
                groups[index][key] = value
                break
        else:
            every = sorted(set().union(*names))
            raise ValueError(
                f"unknown environment keyword {key!r}; besides scenario, action_mode and "
                f"render_mode the keywords are: {', '.join(every)}"
            )
    episode, plant, weights = (kind(**group) for kind, group in zip(_GROUPS, groups, strict=True))
    return episode, plant, weights
