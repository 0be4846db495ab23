r"""From commanded (v, ω) to the motion the wheels really give (method.md section 5).

For each robot and control period, with r the assumed wheel radius and b the full track
(:class:`~hqp_env.params.ControllerParams`):

1. commanded wheel speeds ω_cmd = (ω_l, ω_r) = ((v - b ω / 2) / r, (v + b ω / 2) / r);
2. saturation: each wheel is clipped on its own to [ω_min, ω_max], as a motor driver does
   (this can change the curvature of the path, not only the speed);
3. first-order actuator lag τ (a disturbance, 0 = none): the wheel speeds follow
   ω(t) = ω_sat + (ω(t_0) - ω_sat) e^{-(t - t_0)/τ} exactly; over each physics substep of
   length h the robot moves with the wheels' mean speed over that substep;
4. wheel-radius error (a disturbance): the robot moves with (v, ω) of the actual radius
   ρ r, i.e. ρ times the (v, ω) of the assumed radius.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from hqp_env.kinematics import unicycle_from_wheel_speeds, wheel_speeds
from hqp_env.params import ControllerParams

__all__ = ["WheelModel", "WheelPlan"]


class WheelPlan(NamedTuple):
    """What the wheels do during one control period.

    Attributes:
        commanded: wheel speeds (ω_l, ω_r) [rad/s] of the commands, before saturation, (n, 2).
        twists: achieved (v, ω) [m/s, rad/s] of the robots' centres per substep, shape
            (substeps, n, 2); a single row (1, n, 2) when no robot has a lag, since the motion
            is then constant over the period.
    """

    commanded: np.ndarray
    twists: np.ndarray


class WheelModel:
    """Wheel saturation, actuator lag and wheel-radius error of n robots.

    Args:
        params: the assumed wheel radius, track width and wheel-speed limits.
        actuator_lag: τ [s] per robot, shape (n,), >= 0.
        wheel_radius_ratio: actual / assumed wheel radius per robot, shape (n,).
        substep: physics substep h [s].
    """

    def __init__(
        self,
        params: ControllerParams,
        actuator_lag: np.ndarray,
        wheel_radius_ratio: np.ndarray,
        substep: float,
    ) -> None:
        self._params = params
        self._ratio = wheel_radius_ratio[:, np.newaxis]
        lagged = actuator_lag > 0
        self._lagged = bool(np.any(lagged))
        decay = np.zeros_like(actuator_lag)
        decay[lagged] = np.exp(-substep / actuator_lag[lagged])
        mean_gain = np.zeros_like(actuator_lag)
        mean_gain[lagged] = actuator_lag[lagged] / substep * (1.0 - decay[lagged])
        self._decay = decay[:, np.newaxis]
        self._mean_gain = mean_gain[:, np.newaxis]
        self.speeds = np.zeros((actuator_lag.shape[0], 2))
        """Achieved wheel speeds (ω_l, ω_r) [rad/s] at the end of the last period, (n, 2)."""

    def plan(self, commands: np.ndarray, substeps: int) -> WheelPlan:
        """Advance the wheels by one control period of ``substeps`` substeps.

        Args:
            commands: (v, ω) per robot [m/s, rad/s], shape (n, 2), finite.
            substeps: number of physics substeps in the period.

        Returns:
            The commanded wheel speeds and the achieved twists; :attr:`speeds` becomes the
            wheel speeds at the end of the period.
        """
        p = self._params
        commanded = wheel_speeds(commands, p.wheel_radius, p.track_width)
        saturated = np.clip(commanded, p.wheel_speed_min, p.wheel_speed_max)
        if self._lagged:
            powers = self._decay[np.newaxis] ** np.arange(substeps + 1)[:, np.newaxis, np.newaxis]
            gap = self.speeds - saturated
            means = saturated + gap * powers[:-1] * self._mean_gain
            self.speeds = saturated + gap * powers[-1]
        else:
            means = saturated[np.newaxis]
            self.speeds = saturated
        flat = unicycle_from_wheel_speeds(means.reshape(-1, 2), p.wheel_radius, p.track_width)
        return WheelPlan(commanded, flat.reshape(means.shape) * self._ratio)
