r"""Wheel-speed limits as linear inequalities on the commands (paper eqs. 21-22).

Per robot, with b the full track and r the wheel radius,

.. math:: G = \frac1r \begin{pmatrix} 1 & -b/2 \\ 1 & b/2 \\ -1 & b/2 \\ -1 & -b/2
          \end{pmatrix}, \qquad G u_i \le H = (ω_{max}, ω_{max}, -ω_{min}, -ω_{min}),

i.e. ω_min <= ω_l, ω_r <= ω_max. J_lim = blockdiag(G, ..., G) of shape (4n, 2n). The limits do
not depend on the state, so they are built once.
"""

from __future__ import annotations

import numpy as np

from hqp_env.common.unicycle import wheel_matrix

__all__ = ["wheel_limit_constraints"]


def wheel_limit_constraints(
    n: int, wheel_radius: float, track_width: float, speed_min: float, speed_max: float
) -> tuple[np.ndarray, np.ndarray]:
    """J_lim (4n, 2n) and ω_lim (4n,) with J_lim u <= ω_lim, speeds in rad/s."""
    wheels = wheel_matrix(wheel_radius, track_width)
    block = np.vstack((wheels, -wheels))  # (ω_l, ω_r) <= max, -(ω_l, ω_r) <= -min
    bound = np.array([speed_max, speed_max, -speed_min, -speed_min])
    return np.kron(np.eye(n), block), np.tile(bound, n)
