"""The training callbacks beyond SB3's own: the critic's warm-up and a seeded EvalCallback.

- :class:`CriticWarmup` freezes the actor (the policy branch of the MLP, the action net and
  the log-std) for the first ``warmup_steps`` env steps, so that the value function learns
  the HQP's returns before the first policy gradient moves the residual away from 0
  (residual policy learning's warm-up, Silver et al. 2018).
- :class:`ValidationCallback` is SB3's ``EvalCallback`` on the same episodes every time
  (the eval env is reseeded from ``seed`` before each evaluation) that also records the
  episodes' mean pin force [N], the metric the residual is judged on, in
  ``evaluations.npz`` as ``pin_forces`` (evaluations × episodes). With a shared policy
  (``team_size`` n), every robot's slot counts the team's episodes, so SB3's arrays hold
  each episode n times and ``pin_forces`` holds it once; ``timesteps`` counts team steps.
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback, EvalCallback

__all__ = [
    "CriticWarmup",
    "SaveStatistics",
    "ValidationCallback",
    "actor_parameters",
    "zero_action_head",
]


def actor_parameters(model: Any) -> list:
    """The parameters of an SB3 ActorCriticPolicy that only the actor uses."""
    policy = model.policy
    return [
        *policy.mlp_extractor.policy_net.parameters(),
        *policy.action_net.parameters(),
        policy.log_std,
    ]


def zero_action_head(model: Any) -> None:
    """Zero the action net's weight and bias: the Gaussian's mean is exactly 0 everywhere."""
    import torch

    with torch.no_grad():
        model.policy.action_net.weight.zero_()
        model.policy.action_net.bias.zero_()


class CriticWarmup(BaseCallback):
    """Only the value function learns during the first ``warmup_steps`` env steps.

    Args:
        warmup_steps: env steps (the model's ``num_timesteps``) before the actor may learn.
    """

    def __init__(self, warmup_steps: int) -> None:
        super().__init__()
        self.warmup_steps = warmup_steps
        self.frozen = False

    def _set_frozen(self, frozen: bool) -> None:
        for parameter in actor_parameters(self.model):
            parameter.requires_grad_(not frozen)
        self.frozen = frozen

    def _on_training_start(self) -> None:
        if self.model.num_timesteps < self.warmup_steps:
            self._set_frozen(True)

    def _on_step(self) -> bool:
        return True

    def _on_rollout_end(self) -> None:
        # called before the rollout's update: the first update at or past the warm-up learns
        if self.frozen and self.model.num_timesteps >= self.warmup_steps:
            self._set_frozen(False)

    def _on_training_end(self) -> None:
        if self.frozen:
            self._set_frozen(False)


class SaveStatistics(BaseCallback):
    """Save the model's VecNormalize statistics to ``path`` (EvalCallback's new-best hook).

    Args:
        path: the ``.pkl`` to write; nothing is written for a model without VecNormalize.
    """

    def __init__(self, path: str | os.PathLike[str]) -> None:
        super().__init__()
        self.path = str(path)

    def _on_step(self) -> bool:
        statistics = self.model.get_vec_normalize_env()
        if statistics is not None:
            statistics.save(self.path)
        return True


class ValidationCallback(EvalCallback):
    """``EvalCallback`` on the same seeded episodes every time, with their mean pin force.

    Takes ``EvalCallback``'s arguments, and:

    Args:
        seed: the eval env is reseeded with it before every evaluation (its env j then
            starts from seed + j, and later episodes follow from that generator).
        team_size: VecEnv slots per team episode: 1, or the robot count n of a
            :class:`~agents.shared_vec_env.SharedPolicyVecEnv` (then ``n_eval_episodes``
            counts slot episodes: n per team episode).
    """

    def __init__(self, *args: Any, seed: int, team_size: int = 1, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.seed = seed
        self.team_size = team_size
        self.evaluations_pin_forces: list[list[float]] = []
        self._episode_forces: list[list[float]] = []
        self._episode_pins: list[float] = []

    def _log_success_callback(self, locals_: dict[str, Any], globals_: dict[str, Any]) -> None:
        super()._log_success_callback(locals_, globals_)
        index, info = locals_["i"], locals_["info"]
        if index % self.team_size:
            return  # another robot of the same team episode
        forces = self._episode_forces[index]
        if info.get("payload_mounted"):
            forces.append(float(info["mean_pin_force"]))
        if locals_["done"]:
            self._episode_pins.append(float(np.mean(forces)) if forces else 0.0)
            forces.clear()

    def _on_step(self) -> bool:
        evaluated = self.eval_freq > 0 and self.n_calls % self.eval_freq == 0
        if evaluated:
            self.eval_env.seed(self.seed)
            self._episode_forces = [[] for _ in range(self.eval_env.num_envs)]
            self._episode_pins = []
        keep_going = super()._on_step()
        if evaluated:
            episodes = self.n_eval_episodes // self.team_size
            self.evaluations_pin_forces.append(self._episode_pins[:episodes])
            self.logger.record("eval/mean_pin_force", float(np.mean(self._episode_pins)))
            if self.log_path is not None:
                self._save_with_pin_forces()
        return keep_going

    def _save_with_pin_forces(self) -> None:
        """Rewrite ``evaluations.npz`` with the pin forces beside SB3's arrays."""
        arrays = {
            "timesteps": np.asarray(self.evaluations_timesteps) // self.team_size,
            "results": self.evaluations_results,
            "ep_lengths": self.evaluations_length,
            "pin_forces": self.evaluations_pin_forces,
        }
        if self.evaluations_successes:
            arrays["successes"] = self.evaluations_successes
        np.savez(self.log_path, **arrays)
