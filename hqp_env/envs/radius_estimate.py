r"""A running estimate of every robot's wheel-radius ratio, from its commands and wheel slip.

With ``radius_estimate=True`` every robot's observation gains one number: its wheel-radius
ratio ρ estimated by least squares over all the periods of the episode so far. Per period t
and wheel w (left, right), with b the track width,

- the command c_w = v ∓ ω b / 2 [m/s]: the rim speed the HQP assumes, from the (v, ω) sent;
- the rim speed s_w = g_w + σ_w [m/s]: the ground speed of the wheel's contact point,
  g_w = v_f ∓ θ̇ b / 2 from the robot's achieved forward speed v_f and turn rate θ̇, plus the
  wheel's longitudinal slip σ_w (:mod:`hqp_env.envs.history`).

At steady speed the wheel turns as commanded, so s_w = ρ c_w, and

.. math:: \hat\rho = \frac{\lambda + \sum_{t, w} s_w c_w}{\lambda + \sum_{t, w} c_w^2},

where the prior weight λ = :data:`PRIOR_WEIGHT` [m²/s²] (two periods at 0.5 m/s) keeps
the estimate at 1 until the robot has moved. The feature is (ρ̂ - 1) / 0.1, clipped to
± :data:`FEATURE_LIMIT`, the unit of the privileged ratio.

Every quantity is in the history's columns (command, achieved motion, slip): the estimate is
a function of the whole episode's history, where ``history=H`` keeps only its last H
periods; it sees the plant only as the history does. An actuator lag makes the rim speed
trail the command while the team accelerates, which biases ρ̂ low by about the same amount
on every robot; the robots' ratios relative to each other, which is what pulls on the pins,
stay close to the true ones.
"""

from __future__ import annotations

import numpy as np

from hqp_env.common.unicycle import wheel_matrix
from hqp_env.envs.history import RATIO_SCALE, forward_speeds

__all__ = ["ESTIMATE_FEATURES", "FEATURE_LIMIT", "PRIOR_WEIGHT", "RadiusEstimate"]

ESTIMATE_FEATURES = 1
"""Numbers per robot of the radius estimate."""
PRIOR_WEIGHT = 1.0
"""λ [m²/s²]: the weight of the prior ratio 1, that of two periods of both wheels at 0.5 m/s."""
FEATURE_LIMIT = 5.0
"""Bound of the feature (estimate - 1) / 0.1: an estimated ratio within [0.5, 1.5]."""


class RadiusEstimate:
    """The least-squares wheel-radius ratio of every robot over the episode (module doc).

    Args:
        n: robot count.
        track_width: b [m], the distance between a robot's wheels.
    """

    def __init__(self, n: int, track_width: float) -> None:
        # wheel_matrix at r = 1 m: the wheels' linear speeds (v ∓ ω b / 2) of a (v, ω)
        self._to_wheels = wheel_matrix(1.0, track_width).T
        self._rim_times_command = np.zeros(n)
        self._command_squared = np.zeros(n)

    def clear(self) -> None:
        """Forget every period (a new episode)."""
        self._rim_times_command.fill(0.0)
        self._command_squared.fill(0.0)

    def record(
        self,
        commands: np.ndarray,
        poses: np.ndarray,
        velocities: np.ndarray,
        wheel_slip: np.ndarray,
    ) -> None:
        """Add one period.

        Args:
            commands: the (v, ω) sent [m/s, rad/s], (n, 2).
            poses: the robot poses (x, y, θ) at the period's end, (n, 3).
            velocities: their velocities (ẋ, ẏ, θ̇), (n, 3).
            wheel_slip: the (left, right) wheel slip [m/s] at the period's end, (n, 2).
        """
        motion = np.column_stack((forward_speeds(poses, velocities), velocities[:, 2]))
        command = commands @ self._to_wheels
        rim = motion @ self._to_wheels + wheel_slip
        self._rim_times_command += (rim * command).sum(axis=1)
        self._command_squared += (command * command).sum(axis=1)

    def ratios(self) -> np.ndarray:
        """ρ̂ of every robot, (n,)."""
        return (PRIOR_WEIGHT + self._rim_times_command) / (PRIOR_WEIGHT + self._command_squared)

    def features(self) -> np.ndarray:
        """(ρ̂ - 1) / 0.1 of every robot, clipped to ± :data:`FEATURE_LIMIT`, (n, 1)."""
        scaled = (self.ratios() - 1.0) / RATIO_SCALE
        return np.clip(scaled, -FEATURE_LIMIT, FEATURE_LIMIT)[:, None]
