r"""Plants drawn per episode: each robot's disturbances from uniform ranges.

The ``plant_ranges`` keyword maps disturbance fields of :class:`~hqp_env.world.Disturbances`
to closed intervals [low, high]; at every reset each robot i gets its own value
x_i ~ U[low, high] of each field, drawn from the environment's ``np_random`` after the
scenario (for ``scenario="random"``) and before the localisation noise's seed. Fields are
drawn in the fixed order of :data:`RANGE_FIELDS` (those not given are not drawn), so the
same reset seed gives the same plant. A drawn field replaces the scenario's value and any
fixed plant keyword of the same name.

``hqp_env/TransportRandomPlant-v0`` draws wheel-radius ratios from U[0.9, 1.1], actuator lags
from U[0, 0.2] s and traction scales from U[0.6, 1.0].
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping

import numpy as np

__all__ = ["RANGE_FIELDS", "checked_ranges", "draw_plant"]

RANGE_FIELDS = ("wheel_radius_ratio", "actuator_lag", "traction_scale")
"""The disturbance fields ``plant_ranges`` may draw, in the order they are drawn."""

_ZERO_ALLOWED = {"actuator_lag"}


def checked_ranges(ranges: object) -> dict[str, tuple[float, float]]:
    """``plant_ranges`` as ``{field: (low, high)}`` in :data:`RANGE_FIELDS` order.

    Raises:
        ValueError: for something other than a mapping, an unknown field, a range that is
            not two finite numbers with low <= high, or a value a disturbance cannot take
            (a lag < 0, a ratio or a traction scale <= 0).
    """
    if not isinstance(ranges, Mapping):
        raise ValueError(
            "plant_ranges must be a mapping of disturbance fields to [low, high], e.g. "
            f"{{'wheel_radius_ratio': [0.9, 1.1]}}, got {ranges!r}"
        )
    unknown = sorted(set(ranges) - set(RANGE_FIELDS))
    if unknown:
        raise ValueError(
            f"plant_ranges has unknown field(s) {unknown}; it draws {', '.join(RANGE_FIELDS)}"
        )
    checked: dict[str, tuple[float, float]] = {}
    for name in RANGE_FIELDS:
        if name not in ranges:
            continue
        pair = ranges[name]
        if isinstance(pair, np.ndarray):
            pair = pair.tolist()
        valid = (
            isinstance(pair, (list, tuple))
            and len(pair) == 2
            and all(
                isinstance(v, numbers.Real) and not isinstance(v, bool) and math.isfinite(v)
                for v in pair
            )
        )
        if not valid or pair[0] > pair[1]:
            raise ValueError(
                f"plant_ranges[{name!r}] must be [low, high], two finite numbers with "
                f"low <= high, got {pair!r}"
            )
        low = float(pair[0])
        if low < 0 or (low == 0 and name not in _ZERO_ALLOWED):
            bound = ">= 0" if name in _ZERO_ALLOWED else "> 0"
            raise ValueError(f"plant_ranges[{name!r}] values must be {bound}, got {pair!r}")
        checked[name] = (low, float(pair[1]))
    return checked


def draw_plant(
    ranges: Mapping[str, tuple[float, float]], n: int, rng: np.random.Generator
) -> dict[str, tuple[float, ...]]:
    """One value per robot of every field of checked ``ranges``, x_i ~ U[low, high].

    Args:
        ranges: from :func:`checked_ranges`.
        n: the robot count.
        rng: the environment's generator (advanced by n draws per field).

    Returns:
        ``{field: (x_0, ..., x_{n-1})}``, ready for :class:`~hqp_env.world.Disturbances`.
    """
    return {name: tuple(rng.uniform(low, high, n).tolist()) for name, (low, high) in ranges.items()}
