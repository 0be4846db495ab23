"""Train a PPO policy on top of the HQP controller: ``python -m agents.train_ppo``.

Usage::

    python -m agents.train_ppo --env-id hqp_env/TransportMiscalibrated-v0 --seed 0 \
        --out runs/misc/seed0
    python -m agents.train_ppo --env-id hqp_env/TransportMiscalibrated-v0 --seed 0 \
        --out runs/misc/seed0 --resume runs/misc/seed0/checkpoints/rl_model_100000_steps.zip

The hyperparameters come from ``agents/hyperparams/ppo.yml`` (keyed by env id, then by
action mode where they differ; :mod:`agents.config`); every option given on the command line
wins over the file. SB3's PPO learns on ``--n-envs`` environments (a ``SubprocVecEnv`` when
more than one, one BLAS and one torch thread per process), under ``VecNormalize`` when the
file says so. Callbacks: the critic's warm-up (``warmup_steps``: only the value function
learns at first), an EvalCallback on the validation seeds (``--eval-freq`` env steps,
``--eval-episodes``; also recording the mean pin force) and a CheckpointCallback
(``--checkpoint-freq``, with the normalisation statistics). In the residual modes the action
net starts at exactly zero (``zero_head``), so the untrained policy is the HQP itself, and the
small initial log-std keeps exploration a perturbation of it.

The run leaves under ``--out``:

- ``model.zip``: the final model; ``vecnormalize.pkl`` beside it (SB3's format), which
  :mod:`agents.evaluate_policy` loads with it;
- ``config.json``: every setting (:class:`~agents.config.TrainConfig`), the ``gym.make`` and
  ``PPO`` arguments, ``privileged``, the seeds and the library versions;
- ``evaluations.npz`` and ``best_model.zip`` (with ``best_vecnormalize.pkl``) of the
  EvalCallback; ``checkpoints/``; tensorboard events and ``progress.csv`` (SB3's logger);
  ``monitor/``;
- ``evaluation.json`` / ``.md``: the final model, the HQP alone and the radius oracle on
  ``--final-eval-episodes`` test episodes (:func:`agents.evaluate_policy.evaluate_policy`).

``--resume CHECKPOINT.zip`` continues a run from a checkpoint of its ``checkpoints/`` folder
(its statistics ``rl_model_vecnormalize_<steps>_steps.pkl`` beside it) up to ``--timesteps``
in all. Exit code 2, with a message, for bad input. ``PPO.load`` unpickles: load only files
you trust.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import stable_baselines3
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback, CheckpointCallback
from stable_baselines3.common.logger import configure
from stable_baselines3.common.vec_env import VecEnv, VecNormalize

import hqp_env
from agents.callbacks import CriticWarmup, SaveStatistics, ValidationCallback, zero_action_head
from agents.config import (
    CONFIG_NAME,
    HYPERPARAMS_PATH,
    SHARED_HYPERPARAMS_PATH,
    TEST_SEED,
    VALIDATION_SEED,
    TrainConfig,
    add_env_kwarg_option,
    normalization_path,
    parse_env_kwargs,
    resolve_config,
)
from agents.envs import make_env, make_parallel_env, make_shared_vec_env, make_training_vec_env
from agents.evaluate_policy import Evaluation, evaluate_policy, evaluation_table, write_evaluation

__all__ = ["MODEL_NAME", "NORMALIZE_NAME", "TrainingRun", "build_parser", "main", "train"]

MODEL_NAME = "model.zip"
"""File name of the final policy in the output folder."""
NORMALIZE_NAME = "vecnormalize.pkl"
"""File name of the VecNormalize statistics beside a model."""
BEST_NORMALIZE_NAME = "best_vecnormalize.pkl"
"""File name of the statistics of ``best_model.zip``, saved with it."""
_MAKE_KEYS = {"centralised": "gym_make", "shared": "pettingzoo_parallel_make"}


@dataclass(frozen=True)
class TrainingRun:
    """What a training run produced.

    Attributes:
        model_path: the saved final policy.
        wall_time: training wall time [s] (without the final evaluation).
        evaluation: the policy, the HQP and the oracle on the test episodes (None with
            ``final_eval_episodes=0``).
    """

    model_path: Path
    wall_time: float
    evaluation: Evaluation | None


def check_environment(config: TrainConfig) -> int:
    """Build the run's environment once, so that a bad id or keyword fails before training.

    Returns:
        The VecEnv slots per env and team step: 1 for a centralised policy, the robot count
        n for a shared one (SB3 counts one step per slot, the budget one per team step).

    Raises:
        ValueError: for a bad env id, keyword or value (the environment's message), or a
            minibatch larger than a shared policy's rollout.
        gymnasium.error.Error: for an unknown Gymnasium env id.
    """
    if config.agent == "centralised":
        make_env(config.env_id, **config.environment_kwargs).close()
        return 1
    env = make_parallel_env(config.env_id, **config.environment_kwargs)
    env.close()
    config.check_rollout(slots=len(env.possible_agents))
    return len(env.possible_agents)


def check_resumable(config: TrainConfig, checkpoint: Path) -> None:
    """Check that a checkpoint's policy acts in the run's env (a shared one: each robot's).

    Raises:
        FileNotFoundError: for a missing checkpoint.
        ValueError: for a checkpoint of other spaces (e.g. a centralised policy resumed by
            agents.train_shared, or another history setting).
    """
    if not checkpoint.is_file():
        raise FileNotFoundError(f"no checkpoint {checkpoint}")
    if config.agent == "centralised":
        env = make_env(config.env_id, **config.environment_kwargs)
        spaces = (env.observation_space, env.action_space)
    else:
        env = make_parallel_env(config.env_id, **config.environment_kwargs)
        agent = env.possible_agents[0]
        spaces = (env.observation_space(agent), env.action_space(agent))
    env.close()
    model = PPO.load(checkpoint, device="cpu")
    if (model.observation_space, model.action_space) != spaces:
        raise ValueError(
            f"the checkpoint {checkpoint} acts in {model.observation_space} → "
            f"{model.action_space}, not in this run's {spaces[0]} → {spaces[1]} "
            f"({config.agent} policy); resume it with the trainer, id and keywords it was "
            "trained with"
        )


def _vec_env(config: TrainConfig, copies: int, seed: int, monitor_dir: Path) -> VecEnv:
    """The run's VecEnv: ``copies`` monitored envs, copy c first reset with seed + c."""
    make = make_training_vec_env if config.agent == "centralised" else make_shared_vec_env
    return make(config.env_id, config.environment_kwargs, copies, seed, monitor_dir)


def write_config(config: TrainConfig, out: Path) -> None:
    """Write ``out/config.json``: the settings, derived arguments, seeds and versions."""
    record: dict[str, Any] = {
        "settings": config.to_json(),
        "agent": config.agent,
        "privileged": config.privileged,
        _MAKE_KEYS[config.agent]: {"id": config.env_id, **config.environment_kwargs},
        "ppo": {"policy": config.policy, "device": "cpu", **config.ppo_kwargs},
        "seeds": {
            "training": [config.seed + i for i in range(config.n_envs)],
            "validation": VALIDATION_SEED,
            "test": TEST_SEED,
        },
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


def _wrapped(config: TrainConfig, venv: VecEnv, *, training: bool) -> VecEnv:
    """``venv`` under VecNormalize as the config says (the eval env: frozen, raw reward)."""
    if config.normalize is None:
        return venv
    settings = {"gamma": config.ppo.get("gamma", 0.99), **config.normalize}
    if not training:
        settings["norm_reward"] = False
    wrapped = VecNormalize(venv, **settings)
    wrapped.training = training
    return wrapped


def _callbacks(
    config: TrainConfig, out: Path, slots: int
) -> tuple[list[BaseCallback], VecEnv | None]:
    """The run's callbacks, and the eval env to close after training.

    A callback is called once per VecEnv step, which is one team step of every env copy, so
    the frequencies in team steps divide by ``n_envs`` alone; the warm-up compares to SB3's
    step count (``slots`` per team step) and the evaluation counts each slot's episodes.
    """
    callbacks: list[BaseCallback] = []
    if config.warmup_steps:
        callbacks.append(CriticWarmup(config.warmup_steps * slots))
    if config.checkpoint_freq:
        callbacks.append(
            CheckpointCallback(
                save_freq=max(config.checkpoint_freq // config.n_envs, 1),
                save_path=str(out / "checkpoints"),
                save_vecnormalize=True,
            )
        )
    eval_env = None
    if config.eval_freq:
        raw = _vec_env(config, 1, VALIDATION_SEED, out / "eval_monitor")
        eval_env = _wrapped(config, raw, training=False)
        callbacks.append(
            ValidationCallback(
                eval_env,
                seed=VALIDATION_SEED,
                team_size=slots,
                n_eval_episodes=config.eval_episodes * slots,
                eval_freq=max(config.eval_freq // config.n_envs, 1),
                log_path=str(out),
                best_model_save_path=str(out),
                callback_on_new_best=SaveStatistics(out / BEST_NORMALIZE_NAME),
                deterministic=True,
                verbose=0,
            )
        )
    return callbacks, eval_env


def _model(config: TrainConfig, venv: VecEnv, out: Path, resume: Path | None) -> PPO:
    """A new model (its head zeroed if the config says so), or the checkpoint's."""
    if resume is None:
        model = PPO(config.policy, venv, device="cpu", verbose=0, **config.ppo_kwargs)
        if config.zero_head:
            zero_action_head(model)
        return model
    return PPO.load(resume, env=venv, device="cpu")


def train(config: TrainConfig, resume: str | Path | None = None) -> TrainingRun:
    """Train, save and evaluate a PPO policy with the settings of ``config``.

    Args:
        config: the run's settings.
        resume: a checkpoint of this run to continue from, up to ``config.timesteps``.

    Raises:
        ValueError: for a bad env keyword or value, or a checkpoint that cannot be resumed.
        FileNotFoundError: for a missing checkpoint or statistics file.
        gymnasium.error.Error: for an unknown env id.
    """
    slots = check_environment(config)
    out = Path(config.out)
    resume_path = Path(resume) if resume is not None else None
    statistics = None
    if resume_path is not None:
        if not resume_path.is_file():
            raise FileNotFoundError(f"no checkpoint {resume_path}")
        if config.normalize is not None:
            statistics = normalization_path(resume_path)
            if not statistics.is_file():
                raise FileNotFoundError(
                    f"no normalisation statistics {statistics} beside the checkpoint"
                )
    write_config(config, out)
    raw = _vec_env(config, config.n_envs, config.seed, out / "monitor")
    if statistics is not None:
        venv: VecEnv = VecNormalize.load(str(statistics), raw)
        venv.training = True
    else:
        venv = _wrapped(config, raw, training=True)
    callbacks, eval_env = _callbacks(config, out, slots)
    try:
        model = _model(config, venv, out, resume_path)
        model.set_logger(configure(str(out), ["csv", "tensorboard"]))
        remaining = config.timesteps * slots - (model.num_timesteps if resume_path else 0)
        start = time.perf_counter()
        if remaining > 0:
            model.learn(
                total_timesteps=remaining,
                callback=callbacks,
                reset_num_timesteps=resume_path is None,
                progress_bar=config.progress_bar,
            )
        wall_time = time.perf_counter() - start
        model_path = out / MODEL_NAME
        model.save(model_path)
        if isinstance(venv, VecNormalize):
            venv.save(str(out / NORMALIZE_NAME))
    finally:
        venv.close()
        if eval_env is not None:
            eval_env.close()
    evaluation = None
    if config.final_eval_episodes:
        evaluation = evaluate_policy(
            model,
            config.env_id,
            config.environment_kwargs,
            config.final_eval_episodes,
            TEST_SEED,
            normalization=out / NORMALIZE_NAME if config.normalize is not None else None,
            agent=config.agent,
        )
        write_evaluation(evaluation, out / "evaluation.json")
    return TrainingRun(model_path, wall_time, evaluation)


_OPTIONS = (
    # (flag, setting, type, help); None defaults: the YAML's value, or TrainConfig's
    ("--timesteps", "timesteps", int, "training team steps (control periods), over the envs"),
    (
        "--n-envs",
        "n_envs",
        int,
        "parallel environments (train_ppo: subprocesses when > 1; train_shared: copies of the "
        "parallel env in this process)",
    ),
    ("--seed", "seed", int, "PPO seed; env i's first reset is seed + i"),
    ("--eval-freq", "eval_freq", int, "team steps between EvalCallback evaluations (0: none)"),
    ("--eval-episodes", "eval_episodes", int, "episodes per EvalCallback evaluation"),
    ("--checkpoint-freq", "checkpoint_freq", int, "team steps between checkpoints (0: none)"),
    ("--final-eval-episodes", "final_eval_episodes", int, "test episodes at the end (0: none)"),
    ("--warmup-steps", "warmup_steps", int, "team steps during which only the critic learns"),
    ("--learning-rate", "learning_rate", float, "Adam step size"),
    ("--n-steps", "n_steps", int, "steps per env (train_shared: per robot) per rollout"),
    ("--batch-size", "batch_size", int, "minibatch size"),
    ("--n-epochs", "n_epochs", int, "optimisation epochs per rollout"),
    ("--gamma", "gamma", float, "discount per control period"),
    ("--gae-lambda", "gae_lambda", float, "GAE λ"),
    ("--ent-coef", "ent_coef", float, "entropy bonus"),
)


_CLI = {
    "centralised": (
        "python -m agents.train_ppo",
        "Train a PPO policy (residual on the HQP by default) on a transport env.",
        HYPERPARAMS_PATH,
    ),
    "shared": (
        "python -m agents.train_shared",
        "Train one PPO policy shared by every robot (residual on the HQP by default) on the "
        "PettingZoo parallel transport env, each robot acting on its own observation.",
        SHARED_HYPERPARAMS_PATH,
    ),
}


def build_parser(agent: str = "centralised") -> argparse.ArgumentParser:
    """The command-line interface of the module docstring (of agents.train_shared's)."""
    prog, description, hyperparams = _CLI[agent]
    parser = argparse.ArgumentParser(prog=prog, description=description)
    add = parser.add_argument
    add("--env-id", default=TrainConfig.env_id, help="registered environment id")
    modes = "residual, gain_residual, safe_residual or direct"
    add("--action-mode", default="residual", help=modes)
    add("--out", default=TrainConfig.out, help="output folder")
    add("--scenario", help="built-in name, 'random' or a file (default: the id's)")
    add("--n-robots", type=int, help="robots of scenario 'random' (default: the id's)")
    add_env_kwarg_option(parser)
    for flag, _, kind, text in _OPTIONS:
        add(flag, type=kind, help=f"{text} (default: the hyperparameter file's)")
    add("--log-std-init", type=float, help="initial log-std (default: the file's)")
    add("--hyperparams", type=Path, default=hyperparams, help="the hyperparameter YAML file")
    add("--resume", type=Path, help="continue from a checkpoint .zip of this run")
    add("--progress-bar", action="store_true", help="show SB3's progress bar")
    return parser


def config_from_args(args: argparse.Namespace, agent: str = "centralised") -> TrainConfig:
    """The :class:`TrainConfig` of parsed arguments: the YAML's, then the options given.

    Raises:
        ValueError: for a bad ``--env-kwarg`` or setting.
    """
    overrides = {
        setting: getattr(args, setting)
        for _, setting, _, _ in _OPTIONS
        if getattr(args, setting) is not None
    }
    overrides.update(out=args.out, progress_bar=args.progress_bar, agent=agent)
    if args.log_std_init is not None:
        overrides["log_std_init"] = args.log_std_init
    env_kwargs = parse_env_kwargs(args.env_kwarg)
    for name in ("scenario", "n_robots"):
        if getattr(args, name) is not None:
            if name in env_kwargs:
                raise ValueError(
                    f"{name} is given both as --{name.replace('_', '-')} and as --env-kwarg"
                )
            env_kwargs[name] = getattr(args, name)
    return resolve_config(args.env_id, args.action_mode, overrides, env_kwargs, args.hyperparams)


def main(argv: Sequence[str] | None = None, agent: str = "centralised") -> int:
    """Run the command; return its exit code (2, with a message, for bad input).

    Args:
        argv: the arguments (default: the command line's).
        agent: ``"centralised"`` for this module's command, ``"shared"`` for
            :mod:`agents.train_shared`'s.
    """
    parser = build_parser(agent)
    args = parser.parse_args(argv)
    try:
        config = config_from_args(args, agent)
        check_environment(config)
        if args.resume is not None:
            check_resumable(config, args.resume)
    except (ValueError, FileNotFoundError, gym.error.Error) as error:
        parser.error(str(error))
    run = train(config, resume=args.resume)
    print(f"trained {config.timesteps} steps in {run.wall_time:.1f} s; saved {run.model_path}")
    if run.evaluation is not None:
        print(evaluation_table(run.evaluation), end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
