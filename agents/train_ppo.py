"""Train a residual PPO policy (stable-baselines3) on top of the HQP controller.

Usage::

    python -m agents.train_ppo --env-id hqp_env/Transport-v0 --scenario random --n-robots 4 \
        --action-mode residual --timesteps 50000 --n-envs 2 --seed 0 --out runs/ppo
    python -m agents.train_ppo --scenario sim1 --env-kwarg disturbances=disturbed \
        --env-kwarg time_limit=20

SB3's PPO with an ``MlpPolicy`` learns on ``--n-envs`` environments (a ``SubprocVecEnv``
when more than one, a ``DummyVecEnv`` otherwise; one BLAS and one torch thread per process).
The run writes to ``--out``:

- ``config.json``: every setting (:class:`~agents.config.TrainConfig`), the exact
  ``gym.make`` and ``PPO`` arguments and the library versions;
- ``progress.csv``: SB3's training log per rollout (losses, ``rollout/ep_rew_mean``, fps);
- ``monitor/i.monitor.csv``: every training episode of env i (return, length, wall time,
  ``is_success``, ``goals_reached``);
- ``model.zip``: the trained policy (``PPO.load``);
- ``evaluation.json`` / ``.md``: the policy against the HQP alone
  (:func:`agents.evaluate_policy.evaluate_policy`), unless ``--eval-episodes 0``.

The untrained policy is (nearly) the HQP itself. SB3's ``ActorCriticPolicy`` initialises
its layers orthogonally (``ortho_init=True``): the hidden layers with gain √2 and the action
net, which gives the Gaussian's mean, with gain 0.01 and zero bias, so the initial mean
action is about 0.01 of the latent's size (below 0.02 in every entry here, that is a
residual of at most 0.01 m/s per robot with the default scale). SB3's default
``log_std_init`` is 0, a standard deviation of 1: a full-scale random residual at every step
that would break the formation. ``--log-std-init`` defaults to -2 (σ = 0.135 of the action
scale) so that exploration stays a small perturbation of the HQP's command. Exit code 2,
with a message, for bad input.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import gymnasium as gym
import stable_baselines3
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.logger import configure

import hqp_env
from agents.config import CONFIG_NAME, TrainConfig, parse_env_kwargs
from agents.envs import make_env, make_training_vec_env
from agents.evaluate_policy import Evaluation, evaluate_policy, evaluation_table, write_evaluation

__all__ = ["TrainingRun", "build_parser", "config_from_args", "main", "train"]

MODEL_NAME = "model.zip"
"""File name of the trained policy in the output folder."""


@dataclass(frozen=True)
class TrainingRun:
    """What a training run produced.

    Attributes:
        model_path: the saved policy.
        wall_time: training wall time [s] (without the final evaluation).
        evaluation: the policy against the HQP alone (None with ``eval_episodes=0``).
    """

    model_path: Path
    wall_time: float
    evaluation: Evaluation | None


def check_environment(config: TrainConfig) -> None:
    """Build the run's environment once, so that a bad id or keyword fails before training.

    Raises:
        ValueError: for a bad env keyword or value (the environment's message).
        gymnasium.error.Error: for an unknown env id.
    """
    make_env(config.env_id, **config.environment_kwargs).close()


def write_config(config: TrainConfig, out: Path) -> None:
    """Write ``out/config.json``: the settings, derived arguments and library versions."""
    record: dict[str, Any] = {
        "settings": config.to_json(),
        "gym_make": {"id": config.env_id, **config.environment_kwargs},
        "ppo": {"policy": "MlpPolicy", "device": "cpu", **config.ppo_kwargs},
        "versions": {
            "hqp_env": hqp_env.__version__,
            "stable_baselines3": stable_baselines3.__version__,
            "torch": torch.__version__,
            "gymnasium": gym.__version__,
            "python": sys.version.split()[0],
        },
    }
    out.mkdir(parents=True, exist_ok=True)
    (out / CONFIG_NAME).write_text(json.dumps(record, indent=2) + "\n")


def train(config: TrainConfig, log_to_stdout: bool = True) -> TrainingRun:
    """Train, save and evaluate a PPO policy with the settings of ``config``.

    Raises:
        ValueError: for a bad env keyword or value.
        gymnasium.error.Error: for an unknown env id.
    """
    check_environment(config)
    out = Path(config.out)
    write_config(config, out)
    vec_env = make_training_vec_env(
        config.env_id, config.environment_kwargs, config.n_envs, config.seed, out / "monitor"
    )
    try:
        model = PPO("MlpPolicy", vec_env, device="cpu", verbose=0, **config.ppo_kwargs)
        formats = ["stdout", "csv"] if log_to_stdout else ["csv"]
        model.set_logger(configure(str(out), formats))
        start = time.perf_counter()
        model.learn(total_timesteps=config.timesteps)
        wall_time = time.perf_counter() - start
    finally:
        vec_env.close()
    model_path = out / MODEL_NAME
    model.save(model_path)
    evaluation = None
    if config.eval_episodes:
        evaluation = evaluate_policy(
            model,
            config.env_id,
            config.environment_kwargs,
            config.eval_episodes,
            config.eval_seed,
        )
        write_evaluation(evaluation, out / "evaluation.json")
    return TrainingRun(model_path, wall_time, evaluation)


def build_parser() -> argparse.ArgumentParser:
    """The command-line interface of the module docstring (defaults: TrainConfig's)."""
    defaults = {item.name: item.default for item in fields(TrainConfig)}
    parser = argparse.ArgumentParser(
        prog="python -m agents.train_ppo",
        description="Train a residual PPO policy on top of the HQP transport controller.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    add = parser.add_argument
    add("--env-id", default=defaults["env_id"], help="registered environment id")
    add("--scenario", default=defaults["scenario"], help="built-in name, 'random' or a file")
    add("--n-robots", type=int, default=defaults["n_robots"], help="robots of 'random'")
    add("--action-mode", default=defaults["action_mode"], help="residual, direct, safe_residual")
    add(
        "--env-kwarg",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="any other env keyword (YAML value, e.g. time_limit=20); repeatable",
    )
    add("--timesteps", type=int, default=defaults["timesteps"], help="training env steps")
    add("--n-envs", type=int, default=defaults["n_envs"], help="parallel environments")
    add("--seed", type=int, default=defaults["seed"], help="PPO and env seed")
    add("--out", default=defaults["out"], help="output folder")
    add("--log-std-init", type=float, default=defaults["log_std_init"], help="initial log std")
    add("--learning-rate", type=float, default=defaults["learning_rate"])
    add("--n-steps", type=int, default=defaults["n_steps"], help="steps per env per rollout")
    add("--batch-size", type=int, default=defaults["batch_size"])
    add("--n-epochs", type=int, default=defaults["n_epochs"])
    add("--gamma", type=float, default=defaults["gamma"], help="discount per control period")
    add("--gae-lambda", type=float, default=defaults["gae_lambda"])
    add("--clip-range", type=float, default=defaults["clip_range"])
    add("--ent-coef", type=float, default=defaults["ent_coef"])
    add(
        "--net-arch",
        type=int,
        nargs="+",
        default=list(defaults["net_arch"]),
        help="hidden layer sizes",
    )
    add("--eval-episodes", type=int, default=defaults["eval_episodes"], help="0: no evaluation")
    add("--eval-seed", type=int, default=defaults["eval_seed"], help="first evaluation seed")
    add("--quiet", action="store_true", help="no training log on stdout (the CSV is kept)")
    return parser


def config_from_args(args: argparse.Namespace) -> TrainConfig:
    """The :class:`TrainConfig` of parsed arguments.

    Raises:
        ValueError: for a bad ``--env-kwarg`` or setting.
    """
    values = {
        item.name: getattr(args, item.name)
        for item in fields(TrainConfig)
        if item.name != "env_kwargs"
    }
    return TrainConfig(env_kwargs=parse_env_kwargs(args.env_kwarg), **values)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command; return its exit code (2, with a message, for bad input)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        config = config_from_args(args)
        check_environment(config)
    except (ValueError, gym.error.Error) as error:
        parser.error(str(error))
    run = train(config, log_to_stdout=not args.quiet)
    print(f"trained {config.timesteps} steps in {run.wall_time:.1f} s; saved {run.model_path}")
    if run.evaluation is not None:
        print(evaluation_table(run.evaluation), end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
