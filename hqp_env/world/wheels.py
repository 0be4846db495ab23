r"""From commanded (v, ω) to the speeds the wheels really turn at (method.md section 5).

For each robot and control period, with r the assumed wheel radius and b the full track
(:class:`~hqp_env.params.ControllerParams`):

1. speed limiter (the robot's own velocity controller; Husky: 3 m/s² and 6 rad/s²,
   :class:`~hqp_env.world.robots.RobotSpec`): the setpoint q = (v, ω) moves towards the
   command by at most (a_max h, α_max h) per physics substep of length h, so over the k-th
   substep of a period it is q_0 + clamp(q_cmd - q_0, ±k (a_max h, α_max h)), elementwise;
2. wheel speeds of the setpoint ω_w = (ω_l, ω_r) = ((v - b ω / 2) / r, (v + b ω / 2) / r);
3. saturation: each wheel is clipped on its own to [ω_min, ω_max], as a motor driver does
   (this can change the curvature of the path, not only the speed);
4. first-order actuator lag τ (a disturbance, 0 = none): with u_k the saturated speed of
   substep k, held over it, the wheel speeds follow ω(t) = u_k + (ω(t_k) - u_k) e^{-(t - t_k)/τ}
   exactly; each substep uses the wheels' mean speed over it;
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

__all__ = ["WheelModel", "WheelPlan"]


class WheelPlan(NamedTuple):
    """What the wheels do during one control period.

    Attributes:
        commanded: wheel speeds (ω_l, ω_r) [rad/s] of the commands, before the limiter and
            the saturation, (n, 2).
        rim_speeds: rim speeds (s_l, s_r) = ρ r ω̄ [m/s] per substep, with ω̄ the wheels' mean
            speed over the substep and ρ r their actual radius, shape (substeps, n, 2); a
            single row (1, n, 2) when they are constant over the period: no robot has a lag
            and every setpoint reaches its command within the first substep.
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
        n = actuator_lag.shape[0]
        self._params = params
        self._radius = params.wheel_radius * wheel_radius_ratio[:, np.newaxis]
        # (v, ω) @ this = (ω_l, ω_r), as kinematics.wheel_speeds.
        self._to_wheels = wheel_matrix(params.wheel_radius, params.track_width).T
        self._setpoint_step = np.array([max_acceleration, max_angular_acceleration]) * substep
        self._limited = bool(np.isfinite(self._setpoint_step).any())
        lagged = actuator_lag > 0
        self._lagged = bool(np.any(lagged))
        decay = np.zeros_like(actuator_lag)
        decay[lagged] = np.exp(-substep / actuator_lag[lagged])
        mean_gain = np.zeros_like(actuator_lag)
        mean_gain[lagged] = actuator_lag[lagged] / substep * (1.0 - decay[lagged])
        self._decay = decay
        self._mean_gain = mean_gain[:, np.newaxis]
        self._lag_weights: tuple[np.ndarray, np.ndarray] | None = None
        self.setpoints = np.zeros((n, 2))
        """The limiter's setpoints (v, ω) [m/s, rad/s] at the end of the last period, (n, 2)."""
        self.speeds = np.zeros((n, 2))
        """Achieved wheel speeds (ω_l, ω_r) [rad/s] at the end of the last period, (n, 2)."""

    @property
    def rim_speeds(self) -> np.ndarray:
        """Rim speeds ρ r ω [m/s] of :attr:`speeds`, (n, 2)."""
        return self._radius * self.speeds

    def plan(self, commands: np.ndarray, substeps: int) -> WheelPlan:
        """Advance the wheels by one control period of ``substeps`` substeps.

        Args:
            commands: (v, ω) per robot [m/s, rad/s], shape (n, 2), finite.
            substeps: number of physics substeps in the period.

        Returns:
            The commanded wheel speeds and the rim speeds per substep; :attr:`setpoints` and
            :attr:`speeds` become those at the end of the period.
        """
        p = self._params
        setpoints = self._limit(commands, substeps)
        # The same as np.clip, at half its cost on these small arrays.
        saturated = np.minimum(
            np.maximum(setpoints @ self._to_wheels, p.wheel_speed_min), p.wheel_speed_max
        )
        if self._lagged:
            means = self._lag(np.broadcast_to(saturated, (substeps, *self.speeds.shape)))
        else:
            means = saturated
            self.speeds = saturated[-1]
        return WheelPlan(commands @ self._to_wheels, means * self._radius)

    def _limit(self, commands: np.ndarray, substeps: int) -> np.ndarray:
        """The limiter's setpoints (v, ω) per substep, (substeps, n, 2), or (1, n, 2)."""
        change = commands - self.setpoints
        if not self._limited or np.all(np.abs(change) <= self._setpoint_step):
            self.setpoints = commands
            return commands[np.newaxis]
        reach = self._setpoint_step * np.arange(1.0, substeps + 1.0)[:, np.newaxis, np.newaxis]
        # Where the command is within reach the setpoint is the command itself, bit for bit.
        steps = np.where(
            np.abs(change) <= reach, commands, self.setpoints + np.copysign(reach, change)
        )
        self.setpoints = steps[-1]
        return steps

    def _lag(self, inputs: np.ndarray) -> np.ndarray:
        r"""Mean wheel speeds per substep under the lag, for inputs u_k held over substep k.

        With d = e^{-h/τ} per robot, the speed at the end of substep k is
        ω_k = d^k ω_0 + (1 - d) Σ_{j<k} d^{k-1-j} u_j, and the mean over substep k is
        u_k + (ω_k - u_k) τ (1 - d) / h. Sets :attr:`speeds` to ω at the period's end.

        Args:
            inputs: u_k, saturated wheel speeds [rad/s], (substeps, n, 2).
        """
        substeps = inputs.shape[0]
        if self._lag_weights is None or self._lag_weights[1].shape[1] != substeps:
            self._lag_weights = self._lag_response(substeps)
        powers, weights = self._lag_weights
        ends = powers * self.speeds + np.einsum("kji,jic->kic", weights, inputs)
        self.speeds = ends[-1]
        return inputs + (ends[:-1] - inputs) * self._mean_gain

    def _lag_response(self, substeps: int) -> tuple[np.ndarray, np.ndarray]:
        """d^k, (substeps + 1, n, 1), and (1 - d) d^{k-1-j} for j < k else 0, (k, j, n)."""
        decay = self._decay
        k = np.arange(substeps + 1.0)[:, np.newaxis, np.newaxis]
        exponent = k - 1.0 - np.arange(float(substeps))[np.newaxis, :, np.newaxis]
        weights = np.where(exponent >= 0, (1.0 - decay) * decay ** np.maximum(exponent, 0), 0.0)
        return decay[:, np.newaxis] ** k, weights
