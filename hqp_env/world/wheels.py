r"""From commanded (v, ω) to the speeds the wheels really turn at (docs/method.md §5).

For each robot and control period of length T, with r the assumed wheel radius and b the
full track (:class:`~hqp_env.common.params.ControllerParams`):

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

from hqp_env.common.params import ControllerParams
from hqp_env.common.unicycle import wheel_matrix
from hqp_env.world.wheel_plan import plan_wheels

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
            the period. The model's own array, refilled by its next period.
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
        self._substep = substep
        self._rate_limits = np.array([max_acceleration, max_angular_acceleration])
        self._speed_limits = (params.wheel_speed_min, params.wheel_speed_max, CLIP_TOLERANCE)
        # Per substep count k: the kernel's limits (ω_min, ω_max, clip tolerance, a_max T,
        # α_max T), the powers D_j = d^j, j = 0..k, of every robot's lag decay, (k + 1, n),
        # and the period's rim speeds per substep, (k, n, 2) or (1, n, 2), and at its end,
        # (n, 2), filled in place.
        self._period: tuple[int, np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None
        self._radius = params.wheel_radius * wheel_radius_ratio
        # W: (v, ω) ↦ (ω_l, ω_r), as unicycle.wheel_speeds.
        self._to_wheels = wheel_matrix(params.wheel_radius, params.track_width)
        # (ω_l, ω_r) @ this = (v, ω): the twist of wheel speeds, eq. (21) inverted.
        self._to_twist = np.linalg.inv(self._to_wheels.T)
        lagged = actuator_lag > 0
        self._lagged = bool(np.any(lagged))
        decay = np.zeros_like(actuator_lag)
        decay[lagged] = np.exp(-substep / actuator_lag[lagged])
        mean_gain = np.zeros_like(actuator_lag)
        mean_gain[lagged] = actuator_lag[lagged] / substep * (1.0 - decay[lagged])
        self._decay = decay
        self._mean_gain = mean_gain
        self.setpoints = np.zeros((actuator_lag.shape[0], 2))
        """The limiter's setpoints (v, ω) [m/s, rad/s] of the last period, (n, 2), float64,
        updated in place; zero while neither acceleration limit is set (no limiter)."""
        self.speeds = np.zeros((actuator_lag.shape[0], 2))
        """Achieved wheel speeds (ω_l, ω_r) [rad/s] at the end of the last period, (n, 2)."""
        self.rim_speeds = self._radius[:, np.newaxis] * self.speeds
        """Rim speeds [m/s] of :attr:`speeds` (the actual radius times them), (n, 2), filled
        in place by every period (:attr:`WheelPlan.rim_speeds` too: use them before the
        next)."""

    def plan(self, commands: np.ndarray, substeps: int) -> WheelPlan:
        """Advance the wheels by one control period of ``substeps`` substeps.

        One compiled call (:func:`~hqp_env.world.wheel_plan.plan_wheels`).

        Args:
            commands: (v, ω) per robot [m/s, rad/s], C-contiguous float64, shape (n, 2),
                finite.
            substeps: number of physics substeps in the period.

        Returns:
            The commanded wheel speeds and the rim speeds per substep; :attr:`setpoints` and
            :attr:`speeds` become those of the period (the speeds at its end).
        """
        if self._period is None or self._period[0] != substeps:
            self._period = self._period_constants(substeps)
        _, limits, powers, rims, self.rim_speeds = self._period
        commanded, self.speeds = plan_wheels(
            commands,
            self.setpoints,
            self.speeds,
            self._to_wheels,
            self._to_twist,
            self._radius,
            self._mean_gain,
            powers,
            limits,
            rims,
            self.rim_speeds,
        )
        return WheelPlan(commanded, rims)

    def _period_constants(
        self, substeps: int
    ) -> tuple[int, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The limits, lag powers and rim speed arrays :func:`~.wheel_plan.plan_wheels` takes."""
        steps = self._rate_limits * (substeps * self._substep)
        limits = np.array([*self._speed_limits, *steps.tolist()])
        robots = self._decay.shape[0]
        if not self._lagged:  # constant speeds: the one row of rim speeds is also the end's
            rims = np.zeros((1, robots, 2))
            return substeps, limits, np.zeros((0, robots)), rims, rims[0]
        exponents = np.arange(substeps + 1)[:, np.newaxis]
        powers = self._decay[np.newaxis] ** exponents
        return substeps, limits, powers, np.zeros((substeps, robots, 2)), np.zeros((robots, 2))
