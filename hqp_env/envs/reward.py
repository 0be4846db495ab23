r"""Reward components, their weights, and the safety cost.

Per control period of length dt, with the true state after the period and the period's
target t (a goal, or a waypoint before it):

=============  =========================================================================
component      value
=============  =========================================================================
``progress``   w_p (D_before - D_after), D = ||p_c - p_t|| + L_ψ |wrap(ψ - ψ_t)|
``formation``  -w_f (||d - d*|| / 0.1 m) dt
``pin_force``  -w_F (mean_i F_i / 100 N) dt, F_i the pin force of robot i (0 unmounted)
``collision``  -w_c if anything touched during the period (robot or payload with an
               obstacle, robot with robot), else 0
``success``    w_s in the period that reaches the last goal, else 0
``duration``   -w_t dt, a time penalty: dawdling is not free (0 unless ``time_penalty``)
=============  =========================================================================

The reward is their sum. The safety ``cost`` (for constrained RL) is 1 in a period with a
contact or a formation breach and 0 otherwise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from hqp_env.world.specs import check_spec_fields

__all__ = [
    "ERROR_SCALE",
    "FORCE_SCALE",
    "RewardWeights",
    "mean_pin_force",
    "navigation_distance",
    "reward_terms",
]

ERROR_SCALE = 0.1
"""Formation-error unit [m] of the reward and the observation (*ours*)."""
FORCE_SCALE = 100.0
"""Pin-force unit [N] of the reward and the observation (*ours*)."""


@dataclass(frozen=True)
class RewardWeights:
    """The weights of the reward components (module table), each >= 0.

    Attributes:
        progress_weight: w_p, reward per metre of progress of D [1/m].
        heading_length: L_ψ, metres of D per radian of heading error [m/rad].
        formation_weight: w_f, penalty per second at ||d - d*|| = 0.1 m [1/s].
        pin_force_weight: w_F, penalty per second at a mean pin force of 100 N [1/s].
        collision_penalty: w_c, penalty of a period with a contact.
        success_bonus: w_s, bonus for reaching the last goal.
        time_penalty: w_t, penalty per second of the episode [1/s].
    """

    progress_weight: float = 1.0
    heading_length: float = 1.0
    formation_weight: float = 1.0
    pin_force_weight: float = 0.05
    collision_penalty: float = 10.0
    success_bonus: float = 10.0
    time_penalty: float = 0.0

    def __post_init__(self) -> None:
        names = tuple(item.name for item in fields(self))
        check_spec_fields(self, zero_allowed=names, hint="use 0 to drop the component")
        for name in names:
            object.__setattr__(self, name, float(getattr(self, name)))


def navigation_distance(navigation_error: np.ndarray, heading_length: float) -> float:
    """D = ||p_c - p_t|| + L_ψ |wrap(ψ - ψ_t)| [m] of an error (p_c - p_t, wrap(ψ - ψ_t))."""
    x, y, heading = navigation_error.tolist()
    return math.hypot(x, y) + heading_length * abs(heading)


def mean_pin_force(pins: np.ndarray | None) -> float:
    """mean_i F_i [N] of the pin forces, 0 before mounting (``None``).

    np.add.reduce(pins) / n is the value of pins.mean() without its Python overhead.
    """
    return float(np.add.reduce(pins)) / pins.shape[0] if pins is not None else 0.0


def reward_terms(
    weights: RewardWeights,
    dt: float,
    distance_before: float,
    distance_after: float,
    formation_error: float,
    pin_force: float,
    collided: bool,
    succeeded: bool,
) -> dict[str, float]:
    """The reward components of one period (module table).

    Args:
        weights: the component weights.
        dt: the period's length [s].
        distance_before: D [m] at the start of the period, for the period's target.
        distance_after: D [m] at the end of the period, for the same target
            (:func:`navigation_distance` of the period's navigation error).
        formation_error: true ||d - d*|| [m] at the end of the period.
        pin_force: mean pin force [N] at the end of the period (:func:`mean_pin_force`).
        collided: whether anything touched during the period.
        succeeded: whether the period reached the last goal.
    """
    return {
        "progress": weights.progress_weight * (distance_before - distance_after),
        "formation": -weights.formation_weight * formation_error / ERROR_SCALE * dt,
        "pin_force": -weights.pin_force_weight * pin_force / FORCE_SCALE * dt,
        "collision": -weights.collision_penalty if collided else 0.0,
        "success": weights.success_bonus if succeeded else 0.0,
        "duration": -weights.time_penalty * dt,
    }
