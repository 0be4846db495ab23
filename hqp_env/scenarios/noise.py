"""A scenario's localisation noise."""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, fields

__all__ = ["Noise"]


@dataclass(frozen=True)
class Noise:
    """Localisation noise on the poses the controller sees (Gaussian, independent per robot).

    Attributes:
        position_std: standard deviation of the x and y errors [m], >= 0. The paper's lidar
            localisation: about 0.034 m.
        heading_std: standard deviation of the heading error [rad], >= 0.
    """

    position_std: float = 0.0
    heading_std: float = 0.0

    def __post_init__(self) -> None:
        for item, unit in zip(fields(self), ("m", "rad"), strict=True):
            value = getattr(self, item.name)
            if isinstance(value, bool) or not isinstance(value, numbers.Real):
                raise ValueError(f"Noise.{item.name} must be a number [{unit}], got {value!r}")
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(
                    f"Noise.{item.name} must be finite and >= 0 [{unit}], got {value!r}; use 0 "
                    "for exact localisation"
                )
            object.__setattr__(self, item.name, float(value))
