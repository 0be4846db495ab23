r"""From a normalised action a ∈ [-1, 1]^{2n} to the commands (v, ω) sent to the robots.

With s = (s_v, s_ω) the action scale, a_i = (a_{2i}, a_{2i+1}) robot i's action and u_hqp
the HQP controller's command at the current state:

- ``residual``: u = u_hqp + s ⊙ a. The world saturates every wheel on its own at
  [ω_min, ω_max] (:mod:`hqp_env.world.wheels`), as a motor driver does.
- ``gain_residual``: u = u_hqp ⊙ (1 + s ⊙ a), s dimensionless gains in (0, 1]: a residual
  proportional to the HQP's command, robot by robot and component by component, saturated
  in the same way. A wheel of the radius ρ r instead of r moves the robot at ρ u, so the
  radius oracle is the gain 1/ρ - 1; the policy has to learn it. The residual vanishes with
  the command: where the HQP stops (at a goal) the team stops too. A component the HQP
  leaves at 0 cannot be corrected.
- ``direct``: u = s ⊙ a, saturated in the same way. The controller still runs: its stage
  machine decides when the payload is mounted, and its command is observed.
- ``safe_residual``: u = :meth:`~hqp_env.TransportController.track` (u_hqp + s ⊙ a), the
  solution of the hierarchy

  1. the formation level of the step, J_f J_x u = -λ_f (d - d*) in the least-squares sense
     (in S1 under the individual avoidance rows), its optimum kept exactly;
  2. min ||u - (u_hqp + s ⊙ a)||² under the step's team avoidance rows (S2);

  with the wheel limits J_lim u <= ω_lim hard at both levels. The residual thus moves u only
  within the formation level's optimal set: it can neither change the formation's rate
  J_f J_x u, nor ask a wheel for more than its limit, nor break an obstacle row the HQP's
  own command meets. The navigation task is what the residual replaces.

What ``safe_residual`` guarantees is about the *command*: its formation rate J_f J_x u
equals the HQP's (to the solver's precision) and its wheel speeds are within the limits. The
*physical* formation error is not guaranteed: the bodies follow the commands through
traction and inertia, so a command that moves faster along the formation's optimal set may
leave the robots a little further from the shape than the HQP's own (a few centimetres at
most in the tests). If ``track`` fails (its solver reports a failure), it sends zero
commands and the step's ``info["fallback"]`` is True.

At a = 0 the three residual modes send u_hqp itself, bit for bit (``track`` returns the HQP's
output unchanged when the reference is its command).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from hqp_env.common.params import ControllerParams
from hqp_env.control.controller import ControlOutput, TransportController

__all__ = [
    "DEFAULT_GAIN",
    "RESIDUAL_FRACTION",
    "ActionMap",
    "Commands",
    "checked_action",
    "largest_speeds",
]

RESIDUAL_FRACTION = 0.5
"""Default residual scale as a fraction of the largest speeds (*ours*)."""
DEFAULT_GAIN = 0.25
"""Default ``gain_residual`` scale, the same for v and ω (*ours*): a correction of up to ±25 %
of the HQP's command, above the ±11 % that wheel radii within ±10 % need."""


def largest_speeds(params: ControllerParams) -> np.ndarray:
    """(v_max [m/s], ω_max [rad/s]): v_max = r max|ω_wheel|, ω_max = 2 v_max / b."""
    speed = params.wheel_radius * max(abs(params.wheel_speed_min), abs(params.wheel_speed_max))
    return np.array([speed, 2.0 * speed / params.track_width])


def checked_action(action: object, n: int, name: str = "action") -> np.ndarray:
    """A flat action of 2n finite real numbers as (n, 2) floats, clipped to [-1, 1].

    Raises:
        ValueError: for complex numbers, a wrong shape or a NaN or infinite entry, saying
            which.
    """
    if np.iscomplexobj(action):
        raise ValueError(f"{name} must be real numbers, got complex values {action!r}")
    array = np.asarray(action, dtype=float)
    if array.shape != (2 * n,):
        raise ValueError(
            f"{name} must have shape ({2 * n},): (v, ω) in [-1, 1] for each of the {n} robots, "
            f"robot after robot; got shape {array.shape}"
        )
    if not np.logical_and.reduce(np.isfinite(array)):  # .all() without its Python overhead
        bad = np.flatnonzero(~np.isfinite(array)).tolist()
        raise ValueError(f"{name} must be finite; entries {bad} are {array[bad].tolist()}")
    return np.minimum(np.maximum(array, -1.0), 1.0).reshape(n, 2)


class Commands(NamedTuple):
    """The commands of an action, and whether producing them failed.

    Attributes:
        commands: (v, ω) per robot [m/s, rad/s], (n, 2).
        fallback: ``safe_residual``'s :meth:`~hqp_env.TransportController.track` failed
            (and sent its fallback, zero commands); always False in the other modes.
    """

    commands: np.ndarray
    fallback: bool


class ActionMap:
    """The commands of an action in one action mode (module doc).

    Args:
        mode: ``"residual"``, ``"gain_residual"``, ``"direct"`` or ``"safe_residual"``.
        scale: (s_v [m/s], s_ω [rad/s]) of an action of 1; dimensionless gains in
            ``gain_residual`` mode.
    """

    def __init__(self, mode: str, scale: np.ndarray) -> None:
        self.mode = mode
        self.scale = np.asarray(scale, dtype=float)

    def commands(
        self, action: np.ndarray, output: ControlOutput, controller: TransportController
    ) -> Commands:
        """The (v, ω) per robot [m/s, rad/s], (n, 2), for a checked (n, 2) action.

        Args:
            action: the action, from :func:`checked_action`.
            output: the controller's output at the current state.
            controller: the controller that produced ``output`` (for ``safe_residual``).

        Returns:
            The commands, with the tracked output's ``fallback`` in ``safe_residual`` mode.
        """
        step = action * self.scale
        if self.mode == "direct":
            return Commands(step, False)
        if self.mode == "gain_residual":
            return Commands(output.commands * (1.0 + step), False)
        reference = output.commands + step
        if self.mode == "residual":
            return Commands(reference, False)
        tracked = controller.track(output, reference)
        return Commands(tracked.commands, tracked.fallback)
