"""The environments' keyword arguments, checked once at construction.

Every keyword of :class:`~hqp_env.envs.TransportEnv` and
:class:`~hqp_env.envs.TransportParallelEnv` besides ``scenario``, ``action_mode`` and
``render_mode`` belongs to one of three frozen dataclasses: :class:`EpisodeConfig` (how an
episode starts and ends), :class:`PlantOptions` (disturbances the controller does not know
about) and :class:`~hqp_env.envs.reward.RewardWeights`. :func:`split_options` sorts the
keywords into them and names any keyword it does not know.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields
from typing import Any, Literal

from hqp_env.envs.reward import RewardWeights

__all__ = [
    "ACTION_MODES",
    "DISTURBED_PRESET",
    "START_MODES",
    "EpisodeConfig",
    "PlantOptions",
    "split_options",
]

ACTION_MODES = ("residual", "direct", "safe_residual")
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
ten times larger and visible wheel slip (the tests measure them). The localisation noise
is left to the scenario and the ``position_noise`` / ``heading_noise`` keywords: noise above a
few millimetres needs the S1/S2 switch thresholds raised (see the ``experiment`` scenario)."""


def _positive(value: object, name: str, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a number [{unit}], got {value!r}")
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be finite and > 0 [{unit}], got {value!r}")
    return float(value)


@dataclass(frozen=True)
class EpisodeConfig:
    """How an episode starts, what the actions mean and when it ends.

    Attributes:
        start: ``"carrying"`` (default): S2 from the first step, the robots placed in the
            exact desired shape at the scenario's start formation pose (x, y, ψ of its start
            offset points), all heading along the formation, the payload mounted.
            ``"mission"``: the scenario as it is, S1 (forming, no payload) first unless the
            scenario mounts the payload from the start.
        action_scale: (v [m/s], ω [rad/s]) that an action of 1 stands for. ``None``: the
            largest speeds the wheel limits allow, v_max = r max|ω_wheel| and
            ω_max = 2 v_max / b, in ``direct`` mode, and half of them in ``residual`` and
            ``safe_residual`` modes.
        n_robots: robot count of ``scenario="random"`` (fixed, so that the spaces are).
        dt: control period [s].
        time_limit: episode length [s] before truncation; ``None``: the scenario's
            :attr:`~hqp_env.scenarios.Scenario.duration`.
        obstacle_slots: nearest obstacles observed per query point (the centroid in the
            centralised observation, each robot's offset point in the local ones), >= 1.
        formation_limit: the episode terminates with a formation breach when the true
            ||d - d*|| [m] exceeds its value at reset by more than this, > 0.
        terminate_on_collision: end the episode at the first contact (robot or payload with
            an obstacle, robot with robot); otherwise only penalise it.
    """

    start: Literal["carrying", "mission"] = "carrying"
    action_scale: tuple[float, float] | None = None
    n_robots: int = 4
    dt: float = 0.05
    time_limit: float | None = None
    obstacle_slots: int = 3
    formation_limit: float = 0.25
    terminate_on_collision: bool = True

    def __post_init__(self) -> None:
        if self.start not in START_MODES:
            raise ValueError(f"start must be one of {START_MODES}, got {self.start!r}")
        if self.action_scale is not None:
            scale = self.action_scale
            if isinstance(scale, str) or not isinstance(scale, Sequence) or len(scale) != 2:
                raise ValueError(
                    f"action_scale must be a pair (v [m/s], ω [rad/s]) or None, got {scale!r}"
                )
            pair = (
                _positive(scale[0], "action_scale[0]", "m/s"),
                _positive(scale[1], "action_scale[1]", "rad/s"),
            )
            object.__setattr__(self, "action_scale", pair)
        for name, low in (("n_robots", 3), ("obstacle_slots", 1)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < low:
                raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")
            object.__setattr__(self, name, int(value))
        object.__setattr__(self, "dt", _positive(self.dt, "dt", "s"))
        if self.time_limit is not None:
            object.__setattr__(self, "time_limit", _positive(self.time_limit, "time_limit", "s"))
        object.__setattr__(
            self, "formation_limit", _positive(self.formation_limit, "formation_limit", "m")
        )
        if not isinstance(self.terminate_on_collision, bool):
            raise ValueError(
                f"terminate_on_collision must be True or False, got {self.terminate_on_collision!r}"
            )


@dataclass(frozen=True)
class PlantOptions:
    """Disturbances and localisation noise, on top of the scenario's own.

    Each field left at ``None`` keeps the scenario's value (or the preset's). The plant
    fields are those of :class:`~hqp_env.world.Disturbances` (one number, or one per robot);
    the noise fields those of :class:`~hqp_env.scenarios.Noise`.

    Attributes:
        disturbances: ``"scenario"`` (default) or ``"disturbed"`` for
            :data:`DISTURBED_PRESET` (plant only); the keywords below override either.
        actuator_lag: wheel-speed time constant τ [s], >= 0.
        wheel_radius_ratio: actual / assumed wheel radius, > 0; a sequence shorter than the
            team repeats over it.
        traction_scale: fraction of the nominal traction, > 0.
        position_noise: standard deviation of the localisation error in x and y [m], >= 0.
        heading_noise: standard deviation of the heading error [rad], >= 0.
    """

    disturbances: Literal["scenario", "disturbed"] = "scenario"
    actuator_lag: float | Sequence[float] | None = None
    wheel_radius_ratio: float | Sequence[float] | None = None
    traction_scale: float | Sequence[float] | None = None
    position_noise: float | None = None
    heading_noise: float | None = None

    def __post_init__(self) -> None:
        if self.disturbances not in ("scenario", "disturbed"):
            raise ValueError(
                f"disturbances must be 'scenario' or 'disturbed' (the preset), got "
                f"{self.disturbances!r}"
            )

    def overrides(self) -> dict[str, Any]:
        """The fields that change the scenario, the preset's first, then the keywords'."""
        values: dict[str, Any] = dict(DISTURBED_PRESET) if self.disturbances == "disturbed" else {}
        for item in fields(self)[1:]:
            value = getattr(self, item.name)
            if value is not None:
                values[item.name] = value
        return values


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
