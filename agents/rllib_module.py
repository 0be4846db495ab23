"""RLlib's default PPO module, started as a residual of zero: the untrained policy is the HQP.

:class:`ResidualPPOTorchRLModule` is RLlib's ``DefaultPPOTorchRLModule`` (an actor and a
critic MLP, a linear policy head) with a free, state-independent log-std, changed at
construction only: the policy head's output layer (weights and bias of the means) is zero,
so that every observation's mean action is exactly 0, and the log-std starts at
``initial_log_std`` (model config key, default -2: a standard deviation of 0.14 in action
units). Every copy of the module, the learner's and each env runner's, is built so, and the
hidden layers' random weights are then synced from the learner by ``Algorithm.setup``. The
first gradient step moves the output layer off zero, and the hidden layers follow from the
second on (the same start as :func:`agents.callbacks.zero_action_head` for SB3).

Needs the ``rllib`` extra (``make rllib``).
"""

from __future__ import annotations

import torch
from ray.rllib.algorithms.ppo.torch.default_ppo_torch_rl_module import DefaultPPOTorchRLModule

__all__ = ["INITIAL_LOG_STD_KEY", "MODULE_ID", "ZERO_HEAD_KEY", "ResidualPPOTorchRLModule"]

MODULE_ID = "shared"
"""The id of the one policy (RLModule) that every ``robot_i`` maps to."""
INITIAL_LOG_STD_KEY = "initial_log_std"
"""Model-config key of the initial log-std (natural log of the action units' std)."""
ZERO_HEAD_KEY = "zero_head"
"""Model-config key: whether the policy head's output layer starts at zero."""


class ResidualPPOTorchRLModule(DefaultPPOTorchRLModule):
    """PPO's default torch module with a zero mean head and a set initial log-std.

    Model config: RLlib's ``DefaultModelConfig`` keys with ``free_log_std=True``, and
    :data:`ZERO_HEAD_KEY` (default true) and :data:`INITIAL_LOG_STD_KEY` (default -2.0).

    Raises:
        ValueError: at construction, when the model config does not ask for a free log-std
            (the head would then compute the log-std from the state).
    """

    def setup(self) -> None:
        """Build RLlib's module, then zero the mean head and set the log-std."""
        super().setup()
        config = self.model_config or {}
        if not config.get("free_log_std", False):
            raise ValueError(
                "ResidualPPOTorchRLModule needs model_config free_log_std=True (a "
                "state-independent log-std); got free_log_std="
                f"{config.get('free_log_std', False)!r}"
            )
        log_std = float(config.get(INITIAL_LOG_STD_KEY, -2.0))
        with torch.no_grad():
            if config.get(ZERO_HEAD_KEY, True):
                output = _last_linear(self.pi.net)
                output.weight.zero_()
                output.bias.zero_()
            self.pi.log_std.fill_(log_std)


def _last_linear(network: torch.nn.Module) -> torch.nn.Linear:
    """The last ``torch.nn.Linear`` layer of ``network`` (the policy head's output layer)."""
    layers = [layer for layer in network.modules() if isinstance(layer, torch.nn.Linear)]
    if not layers or layers[-1].bias is None:
        raise ValueError(f"the policy head has no linear output layer with a bias: {network}")
    return layers[-1]
