"""Plant disturbances the controller does not know about (default: none).

Each field is one number for every robot or a sequence with one number per robot.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, fields
from typing import NamedTuple

import numpy as np

__all__ = ["Disturbances", "RobotDisturbances"]

PerRobot = float | Sequence[float]
"""One value for all robots, or one per robot."""


class RobotDisturbances(NamedTuple):
    """The disturbances resolved for n robots, each an array of shape (n,)."""

    actuator_lag: np.ndarray
    wheel_radius_ratio: np.ndarray
    traction_scale: np.ndarray


@dataclass(frozen=True)
class Disturbances:
    """First-order actuator lag, wheel-radius calibration error and reduced traction.

    Attributes:
        actuator_lag: time constant τ [s] >= 0 of the wheel-speed response,
            ω̇_wheel = (ω_saturated - ω_wheel) / τ; 0 means the wheels follow at once.
        wheel_radius_ratio: actual / assumed wheel radius, > 0. The controller's wheel speeds
            use the assumed radius r; the robot moves with (ratio · r), so a ratio of 1.1
            makes it travel 10 % further.
        traction_scale: fraction > 0 of the robot's nominal traction force and turning
            torque limits (e.g. 0.5 on a slippery floor).
    """

    actuator_lag: PerRobot = 0.0
    wheel_radius_ratio: PerRobot = 1.0
    traction_scale: PerRobot = 1.0

    def __post_init__(self) -> None:
        for field in fields(self):
            raw = getattr(self, field.name)
            values = np.asarray(raw, dtype=float)
            if values.ndim > 1 or values.size == 0:
                raise ValueError(
                    f"{field.name} must be a number or a flat sequence with one number per "
                    f"robot, got {raw!r}"
                )
            zero_allowed = field.name == "actuator_lag"
            valid = np.isfinite(values) & ((values >= 0) if zero_allowed else (values > 0))
            if not np.all(valid):
                raise ValueError(
                    f"{field.name} values must be finite and {'>=' if zero_allowed else '>'} 0, "
                    f"got {raw!r}"
                )
            frozen = float(values) if values.ndim == 0 else tuple(float(v) for v in values)
            object.__setattr__(self, field.name, frozen)

    def for_robots(self, n: int) -> RobotDisturbances:
        """The disturbances of robots 0..n-1 as arrays of shape (n,).

        Raises:
            ValueError: if a per-robot sequence does not have n entries.
        """
        resolved = []
        for field in fields(self):
            values = np.asarray(getattr(self, field.name), dtype=float)
            if values.ndim == 1 and values.shape[0] != n:
                raise ValueError(
                    f"{field.name} has {values.shape[0]} entries for {n} robots; give one per "
                    "robot or a single number"
                )
            resolved.append(np.broadcast_to(values, (n,)).copy())
        return RobotDisturbances(*resolved)
