r"""From commanded (v, ω) to the speeds the wheels really turn at (method.md section 5).

For each robot and control period of length T, with r the assumed wheel radius and b the
full track (:class:`~hqp_env.params.ControllerParams`):

1. wheel speeds of the command ω_w = (ω_l, ω_r) = ((v - b ω / 2) / r, (v + b ω / 2) / r);
2. saturation: each wheel is clipped on its own to [ω_min, ω_max], as a motor driver does
   (this can change the curvature of the path, not only the speed);
3. speed limiter (the robot's own velocity controller, run once a period; Husky: 3 m/s² and
   6 rad/s², :class:`~hqp_env.world.robots.RobotSpec`): its target q_cmd is the twist
   (v, ω) of the saturated wheel speeds (the command itself when no wheel was clipped by more
   than :data:`CLIP_TOLERANCE`), and
   its setpoint q moves towards it by at most (a_max T, α_max T), elementwise,
   q ← q + clamp(q_cmd - q, ±(a_max T, α_max T)); a target within reach is taken exactly.
   Targeting what the wheels can do keeps the setpoint from winding up beyond it under a
   command past the wheel limits. The wheels then turn at the setpoint's speeds, clipped as
   in 2 (a setpoint between two reachable twists may leave the wheels' range). The drive
   follows each step with its own lag (0.05 s alone, :mod:`hqp_env.world.robots`), so the
   body's acceleration stays near the limits;
4. first-order actuator lag τ (a disturbance, 0 = none): the wheel speeds follow
   ω(t) = ω_sat + (ω(t_0) - ω_sat) e^{-(t - t_0)/τ} exactly; each physics substep of
   length h uses the wheels' mean speed over that substep;
5. wheel-radius error (a disturbance): the wheels' rims move at s = ρ r ω over the ground
   if they do not slip, with ρ r the actual radius; the controller assumes r.

The rim speeds s = (s_l, s_r) drive the wheel forces (:mod:`hqp_env.world.robots`): a
wheel pushes in proportion to s minus the ground speed of its contact point, so the robot
reaches the unicycle motion of the rim speeds, (v, ω) = ((s_l + s_r) / 2, (s_r - s_l) / b),
only as fast as its traction allows, and not at all when the payload's pins hold it back.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from hqp_env.kinematics import wheel_matrix
from hqp_env.params import ControllerParams

__all__ = ["CLIP_TOLERANCE", "WheelModel", "WheelPlan"]

#: Largest clip [rad/s] of a wheel speed after which the limiter still targets the command
#: itself: an HQP command on a wheel limit exceeds it by its solver's tolerance only.
CLIP_TOLERANCE = 1e-6


class WheelPlan(NamedTuple):
    """What the wheels do during one control period.

    Attributes:
        commanded: wheel speeds (ω_l, ω_r) [rad/s] of the commands, before the limiter and
            the saturation, (n, 2).
        rim_speeds: rim speeds (s_l, s_r) = ρ r ω̄ [m/s] per substep, with ω̄ the wheels' mean
            speed over the substep and ρ r their actual radius, shape (substeps, n, 2); a
            single row (1, n, 2) when no robot has a lag, since they are then constant over
            the period.
    """

    commanded: np.ndarray
    rim_speeds: np.ndarray


class WheelModel:
    """Speed limiter, wheel saturation, actuator lag and wheel-radius error of n robots.

    Args:
        params: the assumed wheel radius, track width and wheel-speed limits.
        actuator_lag: τ [s] per robot, shape (n,), >= 0.
        wheel_radius_ratio: actual / assumed wheel radius per robot, shape (n,).
        substep: physics substep h [s].
        max_acceleration: a_max [m/s²] of the forward-speed setpoint, > 0 or ``math.inf``.
        max_angular_acceleration: α_max [rad/s²] of the yaw-rate setpoint, > 0 or
            ``math.inf``.
    """

    def __init__(
        self,
        params: ControllerParams,
        actuator_lag: np.ndarray,
        wheel_radius_ratio: np.ndarray,
        substep: float,
        max_acceleration: float = math.inf,
        max_angular_acceleration: float = math.inf,
    ) -> None:
        self._params = params
        self._substep = substep
        self._rate_limits = np.array([max_acceleration, max_angular_acceleration])
        self._limited = bool(np.isfinite(self._rate_limits).any())
        # (substeps, (a_max T, α_max T) in every row): full-shaped, as broadcasting costs.
        self._period_steps: tuple[int, np.ndarray] | None = None
        self._radius = params.wheel_radius * wheel_radius_ratio[:, np.newaxis]
        # (v, ω) @ this = (ω_l, ω_r), as kinematics.wheel_speeds.
        self._to_wheels = wheel_matrix(params.wheel_radius, params.track_width).T
        # (ω_l, ω_r) @ this = (v, ω): the twist of wheel speeds, eq. (21) inverted.
        self._to_twist = np.linalg.inv(self._to_wheels)
        lagged = actuator_lag > 0
        self._lagged = bool(np.any(lagged))
        decay = np.zeros_like(actuator_lag)
        decay[lagged] = np.exp(-substep / actuator_lag[lagged])
        mean_gain = np.zeros_like(actuator_lag)
        mean_gain[lagged] = actuator_lag[lagged] / substep * (1.0 - decay[lagged])
        self._decay = decay[:, np.newaxis]
        self._mean_gain = mean_gain[:, np.newaxis]
        self.setpoints = np.zeros((actuator_lag.shape[0], 2))
        """The limiter's setpoints (v, ω) [m/s, rad/s] of the last period, (n, 2); zero
        while neither acceleration limit is set (no limiter)."""
        self.speeds = np.zeros((actuator_lag.shape[0], 2))
        """Achieved wheel speeds (ω_l, ω_r) [rad/s] at the end of the last period, (n, 2)."""
        self.rim_speeds = self._radius * self.speeds
        """Rim speeds [m/s] of :attr:`speeds` (the actual radius times them), (n, 2)."""

    def plan(self, commands: np.ndarray, substeps: int) -> WheelPlan:
        """Advance the wheels by one control period of ``substeps`` substeps.

        Args:
            commands: (v, ω) per robot [m/s, rad/s], shape (n, 2), finite.
            substeps: number of physics substeps in the period.

        Returns:
            The commanded wheel speeds and the rim speeds per substep; :attr:`setpoints` and
            :attr:`speeds` become those of the period (the speeds at its end).
        """
        commanded = commands @ self._to_wheels
        saturated = self._saturated(commanded)
        if self._limited:
            clipped = np.count_nonzero(saturated == commanded) < commanded.size and (
                np.abs(saturated - commanded).max() > CLIP_TOLERANCE
            )
            target = saturated @ self._to_twist if clipped else commands
            if self._limit(target, substeps):
                saturated = self._saturated(self.setpoints @ self._to_wheels)
        if self._lagged:
            powers = self._decay[np.newaxis] ** np.arange(substeps + 1)[:, np.newaxis, np.newaxis]
            gap = self.speeds - saturated
            means = saturated + gap * powers[:-1] * self._mean_gain
            self.speeds = saturated + gap * powers[-1]
            self.rim_speeds = self._radius * self.speeds
            return WheelPlan(commanded, means * self._radius)
        # Constant speeds: the period's one row of rim speeds is also the speeds at its end.
        self.speeds = saturated
        self.rim_speeds = saturated * self._radius
        return WheelPlan(commanded, self.rim_speeds[np.newaxis])

    def _saturated(self, wheels: np.ndarray) -> np.ndarray:
        """Wheel speeds clipped to [ω_min, ω_max], each on its own."""
        p = self._params
        # The same as np.clip, at half its cost on these small arrays.
        return np.minimum(np.maximum(wheels, p.wheel_speed_min), p.wheel_speed_max)

    def _limit(self, target: np.ndarray, substeps: int) -> bool:
        """Move :attr:`setpoints` towards ``target`` (v, ω) by one period's limited step.

        Returns:
            Whether a setpoint fell short of its target (else they are equal, bit for bit).
        """
        if self._period_steps is None or self._period_steps[0] != substeps:
            step = self._rate_limits * (substeps * self._substep)
            self._period_steps = (substeps, np.tile(step, (self.setpoints.shape[0], 1)))
        reach = self._period_steps[1]
        change = target - self.setpoints
        within = np.abs(change) <= reach
        # count_nonzero: the same test as .all(), at half its cost on these small arrays.
        if np.count_nonzero(within) == within.size:
            self.setpoints = target.copy()
            return False
        # Where the target is within reach the setpoint is the target itself, bit for bit.
        self.setpoints = np.where(within, target, self.setpoints + np.copysign(reach, change))
        return True
