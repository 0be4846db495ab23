r"""The radius oracle: the HQP with each robot's command divided by its true wheel-radius ratio.

A robot whose wheels have the radius ρ r instead of the assumed r drives (v, ω) = ρ u when
commanded u (both wheels scale alike), so the command u_hqp / ρ gives the motion the HQP
asks for. The oracle knows the true ratios ρ_i of the episode's plant, and nothing else: not
the actuator lag, not the traction, not the pin forces. It is the headroom a residual policy
can reach by identifying the radii alone, and the row printed beside every RL result.

In an environment of ``residual`` (or ``safe_residual``) action mode it plays the action

    a_i = clip((u_hqp,i / ρ_i - u_hqp,i) / s, -1, 1),

s the env's action scale, so that the command sent is u_hqp / ρ unless the clip bites (a
correction larger than the action scale, which does not happen with ratios in [0.9, 1.1] and
the scales used here). With ρ = 1 it is the HQP itself (a = 0).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from hqp_env.envs.core import TransportCore

__all__ = ["RadiusOracle", "radius_oracle_commands"]

_RESIDUAL_MODES = ("residual", "safe_residual")


def radius_oracle_commands(commands: np.ndarray, wheel_radius_ratio: np.ndarray) -> np.ndarray:
    """u_i / ρ_i [m/s, rad/s]: the HQP's (n, 2) commands corrected for the true radii (n,)."""
    return commands / np.asarray(wheel_radius_ratio, dtype=float)[:, None]


class RadiusOracle:
    """A policy (observation → action) of a :class:`~hqp_env.envs.TransportEnv` (module doc).

    It reads the HQP's command and the episode's true plant from the env's core, not from
    the observation.

    Args:
        env: the environment it acts in (possibly wrapped), in ``residual`` or
            ``safe_residual`` action mode.

    Raises:
        ValueError: for an env of another action mode, or one that is not a transport env.
    """

    def __init__(self, env: gym.Env) -> None:
        core = getattr(env.unwrapped, "core", None)
        if not isinstance(core, TransportCore):
            raise ValueError(f"the radius oracle needs a TransportEnv, got {env!r}")
        if core.action_mode not in _RESIDUAL_MODES:
            raise ValueError(
                f"the radius oracle acts through a residual on the HQP's command; make the env "
                f"with action_mode='residual', got {core.action_mode!r}"
            )
        self._core = core
        self._ratios_of: object = None
        self._ratios = np.ones(core.n)

    def __call__(self, observation: np.ndarray) -> np.ndarray:
        """The action that sends u_hqp / ρ (the observation is not used).

        Raises:
            RuntimeError: before reset() or once the last goal is reached.
        """
        core = self._core
        output = core.output
        if output is None:
            raise RuntimeError("the episode has no HQP command to correct; call reset()")
        scenario = core.simulation.scenario
        if scenario is not self._ratios_of:  # a new episode's plant
            self._ratios = scenario.disturbances.for_robots(core.n).wheel_radius_ratio
            self._ratios_of = scenario
        commands = output.commands
        corrected = radius_oracle_commands(commands, self._ratios)
        action = np.clip((corrected - commands) / core.action_scale, -1.0, 1.0)
        return action.astype(np.float32).ravel()
