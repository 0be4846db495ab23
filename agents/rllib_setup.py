"""The transport env in RLlib's registry and the PPO configuration of an RLlib run.

:func:`register_transport_env` registers :data:`ENV_NAME` with ``ray.tune.registry``: each
env runner builds ``ParallelPettingZooEnv(pettingzoo.make("parallel", env_id, **kwargs))``
from the env config ``{"env_id": ..., "env_kwargs": ...}``. :func:`ppo_config` builds the
``PPOConfig`` of an :class:`~agents.rllib_config.RllibConfig` on RLlib's new API stack: one
shared module :data:`~agents.rllib_module.MODULE_ID` that every ``robot_i`` maps to, the
settings of :class:`~agents.rllib_config.PPOSettings`, and the zero-head residual module of
:mod:`agents.rllib_module`. Needs the ``rllib`` extra (``make rllib``).
"""

from __future__ import annotations

import dataclasses
from typing import Any

import pettingzoo
from ray.rllib.algorithms.ppo import PPOConfig
from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig
from ray.rllib.core.rl_module.multi_rl_module import MultiRLModuleSpec
from ray.rllib.core.rl_module.rl_module import RLModuleSpec
from ray.rllib.env.wrappers.pettingzoo_env import ParallelPettingZooEnv
from ray.tune.registry import register_env

import hqp_env  # noqa: F401 (registers the ids with PettingZoo, in every env runner too)
from agents.rllib_config import PPOSettings, RllibConfig
from agents.rllib_module import (
    INITIAL_LOG_STD_KEY,
    MODULE_ID,
    ZERO_HEAD_KEY,
    ResidualPPOTorchRLModule,
)

__all__ = [
    "ENV_NAME",
    "make_rllib_env",
    "model_config",
    "ppo_config",
    "register_transport_env",
    "shared_policy",
]

ENV_NAME = "hqp_transport_parallel"
"""The env's name in RLlib's (ray.tune's) registry."""


def make_rllib_env(env_config: dict[str, Any]) -> ParallelPettingZooEnv:
    """The parallel transport env as an RLlib multi-agent env.

    Args:
        env_config: ``{"env_id": id, "env_kwargs": {...}}`` (RLlib passes an ``EnvContext``).

    Raises:
        ValueError: for a bad keyword or value (the environment's message).
    """
    env = pettingzoo.make("parallel", env_config["env_id"], **dict(env_config["env_kwargs"]))
    return ParallelPettingZooEnv(env)


def register_transport_env() -> None:
    """Register :data:`ENV_NAME` (again: the same creator) with ray.tune's registry.

    Call it before building or restoring an algorithm: a checkpoint names the env by
    :data:`ENV_NAME`, not by its creator.
    """
    register_env(ENV_NAME, make_rllib_env)


def shared_policy(agent_id: Any, *args: Any, **kwargs: Any) -> str:
    """RLlib's policy mapping: every robot acts with the one shared module."""
    return MODULE_ID


def model_config(settings: PPOSettings) -> dict[str, Any]:
    """The module's model config: separate tanh MLPs, a free log-std, the zero head."""
    defaults = DefaultModelConfig(
        fcnet_hiddens=list(settings.hidden),
        fcnet_activation="tanh",
        free_log_std=True,
        vf_share_layers=False,
    )
    return {
        **dataclasses.asdict(defaults),
        ZERO_HEAD_KEY: settings.zero_head,
        INITIAL_LOG_STD_KEY: settings.initial_log_std,
    }


def ppo_config(config: RllibConfig) -> PPOConfig:
    """RLlib's ``PPOConfig`` of a run, on the new API stack, in torch.

    The env runners (``config.num_env_runners``, 0: the driver samples) hold one env each;
    the learner runs in the driver. The train batch counts env (team) steps.
    """
    settings = config.ppo
    module = RLModuleSpec(
        module_class=ResidualPPOTorchRLModule, model_config=model_config(settings)
    )
    return (
        PPOConfig()
        .framework("torch")
        .environment(
            ENV_NAME,
            env_config={"env_id": config.env_id, "env_kwargs": config.environment_kwargs},
        )
        .env_runners(num_env_runners=config.num_env_runners, num_envs_per_env_runner=1)
        .learners(num_learners=0)
        .multi_agent(
            policies={MODULE_ID},
            policy_mapping_fn=shared_policy,
            count_steps_by="env_steps",
        )
        .rl_module(rl_module_spec=MultiRLModuleSpec(rl_module_specs={MODULE_ID: module}))
        .training(
            lr=settings.lr,
            gamma=settings.gamma,
            lambda_=settings.lambda_,
            num_epochs=settings.num_epochs,
            train_batch_size_per_learner=settings.train_batch_size,
            minibatch_size=settings.minibatch_size,
            clip_param=settings.clip_param,
            vf_loss_coeff=settings.vf_loss_coeff,
            entropy_coeff=settings.entropy_coeff,
            grad_clip=settings.grad_clip,
            grad_clip_by="global_norm",
            use_kl_loss=False,
            vf_clip_param=float("inf"),
        )
        .debugging(seed=config.seed)
    )
