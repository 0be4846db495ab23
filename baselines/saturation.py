r"""Wheel limits applied after the fact, by saturation (for the baselines without a QP).

Each robot's command u_i = (v_i, ω_i) is scaled by the largest s_i ∈ (0, 1] that brings both
wheel speeds (ω_l, ω_r) = W u_i (eq. 21) into [ω_min, ω_max]:

.. math:: s_i = \min\Bigl(1, \min_{w ∈ \{ω_l, ω_r\}} \bigl(ω_{max}/w \text{ if } w > ω_{max},
          \; ω_{min}/w \text{ if } w < ω_{min}\bigr)\Bigr).

Scaling keeps each robot's path curvature ω_i / v_i (what a differential-drive driver does),
but every robot is scaled by its own factor: the team's command no longer keeps the formation.
"""

from __future__ import annotations

import numpy as np

from hqp_env.common.params import ControllerParams
from hqp_env.common.unicycle import wheel_speeds

__all__ = ["saturate_wheels"]


def saturate_wheels(commands: np.ndarray, params: ControllerParams) -> np.ndarray:
    """Commands (v, ω) [m/s, rad/s], shape (n, 2), scaled per robot into the wheel limits."""
    wheels = wheel_speeds(commands, params.wheel_radius, params.track_width)
    scale = np.ones_like(wheels)
    high = wheels > params.wheel_speed_max
    low = wheels < params.wheel_speed_min
    scale[high] = params.wheel_speed_max / wheels[high]
    scale[low] = params.wheel_speed_min / wheels[low]
    return commands * scale.min(axis=1)[:, None]
