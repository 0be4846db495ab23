r"""What a policy needs to identify the plant online: each robot's recent commands and motion.

With ``history=H`` every robot's observation gains, for the last H control periods
(newest first), eight numbers per period:

======  ==================================================================
column  feature
======  ==================================================================
0, 1    the action (a_v, a_ω) applied in that period (clipped to [-1, 1])
2, 3    the command (v, ω) sent to the robot, in (v_max, ω_max)
4, 5    the motion achieved at the period's end: forward speed
        ẋ cos θ + ẏ sin θ and turn rate θ̇, in (v_max, ω_max)
6, 7    the longitudinal slip of the left and right wheel at the period's end,
        rim speed minus ground speed (:class:`~hqp_env.world.Readout`), in 0.1 m/s
======  ==================================================================

Once the payload is mounted, the pins make every robot move with the team, so commanded
against achieved motion shows what the team does (an actuator lag, the wheels' speed
limiter), not what each robot's wheels would do alone: a robot whose wheels have the radius
ρ r instead of the assumed r still moves at the team's speed, and its wheels slip instead,
by about (ρ - 1) r ω_wheel (1.10 gives about +0.09 m/s at cruise, 0.90 about -0.09 m/s).
The slip is what the robot's fight against its payload looks like at the wheels, and what
identifies its radius online. Periods before the episode's first are zeros.

With ``privileged=True`` every robot's row gains its true plant after the history:
((ρ - 1) / 0.1, τ / 0.1 s, traction scale), ρ the wheel-radius ratio and τ the actuator lag
(:class:`~hqp_env.world.Disturbances`). It is for upper bounds and teachers; the policies
reported as residual PPO do not see it.
"""

from __future__ import annotations

import numpy as np

from hqp_env.world import Disturbances

__all__ = ["HISTORY_FEATURES", "PLANT_FEATURES", "RobotHistory", "forward_speeds", "plant_features"]

HISTORY_FEATURES = 8
"""Numbers per robot per past period."""
PLANT_FEATURES = 3
"""Numbers per robot of the privileged plant."""
RATIO_SCALE = 0.1
"""Unit of the wheel-radius ratio's deviation from 1 in the privileged features."""
LAG_SCALE = 0.1
"""Unit [s] of the actuator lag in the privileged features."""
SLIP_SCALE = 0.1
"""Unit [m/s] of the wheel slip in the history."""


def plant_features(disturbances: Disturbances, n: int) -> np.ndarray:
    """The privileged plant of n robots, ((ρ - 1) / 0.1, τ / 0.1 s, traction), (n, 3)."""
    plant = disturbances.for_robots(n)
    return np.column_stack(
        (
            (plant.wheel_radius_ratio - 1.0) / RATIO_SCALE,
            plant.actuator_lag / LAG_SCALE,
            plant.traction_scale,
        )
    )


def forward_speeds(poses: np.ndarray, velocities: np.ndarray) -> np.ndarray:
    """ẋ cos θ + ẏ sin θ [m/s] of every robot, (n,), from poses (n, 3) and velocities (n, 3)."""
    heading = poses[:, 2]
    return velocities[:, 0] * np.cos(heading) + velocities[:, 1] * np.sin(heading)


class RobotHistory:
    """The last ``periods`` periods of every robot's action, command and motion (module doc).

    Args:
        n: robot count.
        periods: H >= 0, the periods kept (0 keeps none).
        units: (v_max [m/s], ω_max [rad/s]), the units of commands and motion.
    """

    def __init__(self, n: int, periods: int, units: np.ndarray) -> None:
        self.periods = periods
        self._table = np.zeros((n, periods, HISTORY_FEATURES))
        self._inverse_units = 1.0 / np.asarray(units, dtype=float)

    def clear(self) -> None:
        """Forget every period (a new episode)."""
        self._table.fill(0.0)

    def record(
        self,
        action: np.ndarray,
        commands: np.ndarray,
        poses: np.ndarray,
        velocities: np.ndarray,
        wheel_slip: np.ndarray,
    ) -> None:
        """Push one period, newest first.

        Args:
            action: the clipped action, (n, 2).
            commands: the (v, ω) sent [m/s, rad/s], (n, 2).
            poses: the robot poses (x, y, θ) at the period's end, (n, 3).
            velocities: their velocities (ẋ, ẏ, θ̇), (n, 3).
            wheel_slip: the (left, right) wheel slip [m/s] at the period's end, (n, 2).
        """
        if self.periods == 0:
            return
        self._table[:, 1:] = self._table[:, :-1]
        newest = self._table[:, 0]
        newest[:, 0:2] = action
        newest[:, 2:4] = commands * self._inverse_units
        newest[:, 4] = forward_speeds(poses, velocities) * self._inverse_units[0]
        newest[:, 5] = velocities[:, 2] * self._inverse_units[1]
        newest[:, 6:8] = wheel_slip / SLIP_SCALE

    def rows(self) -> np.ndarray:
        """Every robot's periods flattened, newest first, (n, 8 H) (a copy)."""
        return self._table.reshape(self._table.shape[0], -1).copy()
