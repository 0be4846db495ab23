"""Physical and controller parameters, in one documented place.

Every number the controller uses lives in :class:`ControllerParams`. Husky values come from
Clearpath's description package (docs/method.md §5); values the paper does not give are this
project's choices and are marked *ours*.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

__all__ = ["ControllerParams"]


@dataclass(frozen=True)
class ControllerParams:
    """Robot geometry, wheel limits, task gains, safety distances and stage switching.

    Attributes:
        offset_length: l [m], distance of the controlled (pinned) point ahead of the robot
            centre, eq. (4). Must be > 0 since det B(θ) = l. *Ours*: 0.2 m.
        wheel_radius: r [m]. Husky: 0.1651 m.
        track_width: b [m], the full distance between the left and right wheels (not the half
            track), eq. (21). Husky: 0.5708 m.
        wheel_speed_min: lowest wheel angular speed [rad/s], both wheels. Husky: about -6.
        wheel_speed_max: highest wheel angular speed [rad/s], both wheels. Husky: about 6
            (1.0 m/s at the rim).
        formation_gain: λ_f [1/s], eq. (10). *Ours*.
        position_gain: λ_p [1/s], eq. (16). *Ours*.
        heading_gain: λ_θ [1/s], eq. (16). *Ours*.
        individual_avoidance_gain: λ_oi [1/s], eq. (20). *Ours*.
        team_avoidance_gain: λ_ot [1/s], eq. (20). *Ours*.
        individual_safety_distance: d_si [m], the closest an offset point may come to an
            obstacle. *Ours*: 0.8 m, which covers a Husky's footprint (its farthest corner is
            0.75 m from an offset point 0.2 m ahead of the centre).
        team_safety_distance: d_st [m], the closest the centroid may come to an obstacle.
            ``None`` (the default, *ours*) derives it from the desired shape: the largest
            distance of an offset point from the centroid plus ``individual_safety_distance``.
        carry_threshold: S1 to S2 switch when ||d - d*|| < this [m]. Paper: 0.02 m.
        reform_threshold: S2 back to S1 when ||d - d*|| > this [m]. *Ours*: 0.1 m; being
            larger than ``carry_threshold`` gives the hysteresis that prevents chattering.
    """

    offset_length: float = 0.2
    wheel_radius: float = 0.1651
    track_width: float = 0.5708
    wheel_speed_min: float = -6.0
    wheel_speed_max: float = 6.0
    formation_gain: float = 5.0
    position_gain: float = 0.5
    heading_gain: float = 0.5
    individual_avoidance_gain: float = 1.0
    team_avoidance_gain: float = 1.0
    individual_safety_distance: float = 0.8
    team_safety_distance: float | None = None
    carry_threshold: float = 0.02
    reform_threshold: float = 0.1

    def __post_init__(self) -> None:
        for field in fields(self):
            value = getattr(self, field.name)
            if value is not None and not math.isfinite(value):
                raise ValueError(f"{field.name} must be a finite number, got {value!r}")
        positive = (
            ("offset_length", "the controlled point must lie ahead of the centre (det B = l)"),
            ("wheel_radius", "use the wheel radius in metres"),
            ("track_width", "use the full distance between the wheels in metres"),
            ("formation_gain", "gains are rates in 1/s"),
            ("position_gain", "gains are rates in 1/s"),
            ("heading_gain", "gains are rates in 1/s"),
            ("individual_avoidance_gain", "gains are rates in 1/s"),
            ("team_avoidance_gain", "gains are rates in 1/s"),
            ("individual_safety_distance", "use a distance in metres"),
            ("carry_threshold", "use a distance error in metres"),
        )
        for name, hint in positive:
            value = getattr(self, name)
            if value <= 0:
                raise ValueError(f"{name} must be > 0, got {value} ({hint})")
        if self.team_safety_distance is not None and self.team_safety_distance <= 0:
            raise ValueError(
                f"team_safety_distance must be > 0 or None (derived from the shape), "
                f"got {self.team_safety_distance}"
            )
        if self.wheel_speed_min > self.wheel_speed_max:
            raise ValueError(
                f"wheel_speed_min ({self.wheel_speed_min}) is greater than wheel_speed_max "
                f"({self.wheel_speed_max}); swap them"
            )
        if not self.wheel_speed_min <= 0.0 <= self.wheel_speed_max:
            raise ValueError(
                f"wheel speed limits [{self.wheel_speed_min}, {self.wheel_speed_max}] rad/s must "
                "contain 0, so that stopping (the safe fallback command) is always allowed"
            )
        if self.reform_threshold <= self.carry_threshold:
            raise ValueError(
                f"reform_threshold ({self.reform_threshold}) must exceed carry_threshold "
                f"({self.carry_threshold}) to give the S1/S2 switch its hysteresis"
            )
