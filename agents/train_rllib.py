"""Train one PPO policy shared by every robot with Ray RLlib: ``python -m agents.train_rllib``.

Usage::

    OPENBLAS_NUM_THREADS=1 python -m agents.train_rllib --timesteps 300000 --seed 0 \
        --out runs/rllib/seed0
    python -m agents.train_rllib --address auto --num-env-runners 8 --out runs/rllib/seed0
    python -m agents.train_rllib --resume runs/rllib/seed0/checkpoint --timesteps 600000 \
        --out runs/rllib/seed0

RLlib's PPO, new API stack, over the PettingZoo parallel env of ``--env-id`` (default
``hqp_env/TransportMiscalibrated-v0``, its keywords with the ``--env-kwarg`` ones over them)
through ``ParallelPettingZooEnv``: one module ``shared`` that every ``robot_i`` maps to,
acting on its own robot's local observation, learning from the one team reward. The PPO
settings are SB3's, not RLlib's (:class:`~agents.rllib_config.PPOSettings`), with the
discount, GAE λ, step size, epochs, layers, policy start and env keywords (the residual's
action scale) of ``agents/hyperparams/ppo.yml`` for the id and action mode; in the residual
modes the policy starts exactly at the HQP: a zero mean head and a log-std of -2
(:mod:`agents.rllib_module`).

``--timesteps`` counts team steps (env steps, one per control period) sampled in all;
training stops after the iteration that reaches it, so a run samples up to one train batch
more. Each iteration prints its env steps, their throughput (env steps per second of the
iteration, sampling and learning) and the team's mean episode return (each robot receives
the team reward, so it is also every agent's return).

Ray: by default a local Ray is started for the run (``--num-cpus``, default the machine's
cores) and shut down after it; ``--address auto`` (or ``HOST:6379``) joins a running cluster
instead (``ray start --head`` on one machine, ``ray start --address=HEAD:6379`` on the
others; each needs this package installed). ``--num-env-runners`` (default 0) sets the
remote sampling workers: with 0 the driver process samples and learns, which on one small
machine is the fastest (PPO samples and learns in turn, so a remote worker adds only
transfers); on a cluster, give one per core to use.

The run leaves ``--out``/``checkpoint`` (``Algorithm.save_to_path``, written at the end
however small the budget, every ``--checkpoint-every`` iterations on the way and when the
run is interrupted, each save replacing the older one) with a ``config.json`` inside it and
beside it: the env id, the keywords of ``pettingzoo.make`` (``action_mode`` among them),
``privileged``, the seed, the budget, the PPO settings and the library versions. The policy
is ``checkpoint/learner_group/learner/rl_module/shared`` (:mod:`agents.rllib_policy` loads
it). ``--resume CHECKPOINT_DIR`` restores a run with ``Algorithm.from_checkpoint`` (its env,
PPO settings and env runners; its env runners' first resets repeat its seeds) and continues
to ``--timesteps`` in all. Exit code 2, with a message, for bad input. A checkpoint
unpickles: load only checkpoints you trust.
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pettingzoo
import ray
import torch
from ray.rllib.algorithms.algorithm import Algorithm
from ray.rllib.utils.metrics import (
    ENV_RUNNER_RESULTS,
    EPISODE_AGENT_RETURN_MEAN,
    NUM_ENV_STEPS_SAMPLED_LIFETIME,
)

import hqp_env
from agents.config import add_env_kwarg_option, hyperparameters, parse_env_kwargs
from agents.rllib_config import (
    CHECKPOINT_NAME,
    PPOSettings,
    RllibConfig,
    read_checkpoint_config,
    write_run_config,
)
from agents.rllib_setup import make_rllib_env, ppo_config, register_transport_env

__all__ = [
    "RllibRun",
    "build_parser",
    "check_run",
    "config_from_args",
    "main",
    "sampled_steps",
    "train",
]


@dataclass(frozen=True)
class RllibRun:
    """What a run left.

    Attributes:
        checkpoint: the checkpoint folder (``out/checkpoint``).
        env_steps: team steps sampled in all (from the start of the run, resumed or not).
        iterations: training iterations of this call.
        wall_time: seconds of this call's iterations.
    """

    checkpoint: Path
    env_steps: int
    iterations: int
    wall_time: float


def versions() -> dict[str, str]:
    """The versions of the libraries a checkpoint depends on."""
    return {
        "hqp_env": hqp_env.__version__,
        "ray": ray.__version__,
        "torch": torch.__version__,
        "gymnasium": gym.__version__,
        "pettingzoo": pettingzoo.__version__,
        "numpy": np.__version__,
    }


def sampled_steps(algo: Algorithm) -> int:
    """Team (env) steps that ``algo`` has sampled in all, restored ones included."""
    return int(algo.metrics.peek((ENV_RUNNER_RESULTS, NUM_ENV_STEPS_SAMPLED_LIFETIME), default=0))


def team_return(result: dict[str, Any]) -> float:
    """The mean episode return of a team, NaN before the first episode ends.

    RLlib's ``episode_return_mean`` sums the agents' returns; every agent receives the team
    reward, so the team's return is the mean of the agents' mean returns.
    """
    per_agent = result.get(ENV_RUNNER_RESULTS, {}).get(EPISODE_AGENT_RETURN_MEAN) or {}
    values = [float(value) for value in per_agent.values()]
    return float(np.mean(values)) if values else float("nan")


def save_checkpoint(algo: Algorithm, config: RllibConfig, record: dict[str, Any]) -> Path:
    """Save ``algo`` to ``out/checkpoint`` with ``config.json`` inside it and in ``out``.

    The new checkpoint is written beside the old one first, which is replaced only once the
    new one is complete.

    Raises:
        ValueError: when ``out/checkpoint`` exists and is not an RLlib checkpoint.
    """
    out = Path(config.out)
    target = _checked_target(config)
    partial = out / f"{CHECKPOINT_NAME}.partial"
    shutil.rmtree(partial, ignore_errors=True)
    algo.save_to_path(str(partial.resolve()))
    write_run_config(record, partial, out)
    if target.exists():
        old = out / f"{CHECKPOINT_NAME}.old"
        shutil.rmtree(old, ignore_errors=True)
        target.rename(old)
        partial.rename(target)
        shutil.rmtree(old)
    else:
        partial.rename(target)
    return target


def _checked_target(config: RllibConfig) -> Path:
    """``out/checkpoint``, if it is free or an RLlib checkpoint (which a save replaces)."""
    target = Path(config.out) / CHECKPOINT_NAME
    if target.exists() and not (target / "rllib_checkpoint.json").is_file():
        raise ValueError(
            f"{target} exists and is not an RLlib checkpoint; choose another --out or remove it"
        )
    return target


def check_run(config: RllibConfig, resume: str | Path | None = None) -> None:
    """Fail before Ray starts: the output folder, the resume folder's config.json, the env.

    Raises:
        ValueError: for a bad env keyword or value (the environment's message), or an
            ``out/checkpoint`` that is not an RLlib checkpoint.
        FileNotFoundError: for a resume folder that is not an agents.train_rllib checkpoint.
    """
    _checked_target(config)
    if resume is not None:
        read_checkpoint_config(resume)
    make_rllib_env({"env_id": config.env_id, "env_kwargs": config.environment_kwargs}).close()


def _start_ray(address: str | None, num_cpus: int | None, num_env_runners: int) -> bool:
    """Start a local Ray or join ``address``; whether this call started it."""
    if ray.is_initialized():
        return False
    if address is not None:
        ray.init(address=address)
    else:
        cpus = num_cpus if num_cpus is not None else os.cpu_count() or 1
        ray.init(num_cpus=max(cpus, num_env_runners), include_dashboard=False)
    return True


def train(
    config: RllibConfig,
    *,
    resume: str | Path | None = None,
    address: str | None = None,
    num_cpus: int | None = None,
    checkpoint_every: int = 10,
    log: Callable[[str], None] = print,
) -> RllibRun:
    """Train (or resume) RLlib PPO up to ``config.timesteps`` team steps and save it.

    Args:
        config: the run's settings (for a resumed run, those of its checkpoint's config.json
            with the new budget and output folder).
        resume: a checkpoint folder to restore with ``Algorithm.from_checkpoint``.
        address: a running Ray cluster to join (``"auto"``, ``"HOST:6379"``); ``None``
            starts a local Ray unless one is running in this process.
        num_cpus: CPUs of a local Ray (default: the machine's cores).
        checkpoint_every: save the checkpoint every so many iterations on the way (0:
            only at the end, or when interrupted).
        log: where the per-iteration lines go.

    Raises:
        ValueError: for a bad env keyword or value, or an ``out/checkpoint`` that is not one.
        FileNotFoundError: for a resume folder that is not an agents.train_rllib checkpoint.
        ConnectionError: when no Ray cluster answers at ``address``.
    """
    check_run(config, resume)
    started = _start_ray(address, num_cpus, config.num_env_runners)
    try:
        register_transport_env()
        if resume is not None:
            algo = Algorithm.from_checkpoint(str(Path(resume).resolve()))
        else:
            algo = ppo_config(config).build_algo()
        try:
            return _iterate(algo, config, log, checkpoint_every)
        finally:
            algo.stop()
    finally:
        if started:
            ray.shutdown()


def _iterate(
    algo: Algorithm, config: RllibConfig, log: Callable[[str], None], checkpoint_every: int
) -> RllibRun:
    """Train ``algo`` until it has sampled ``config.timesteps`` team steps, then save it.

    Every ``checkpoint_every`` iterations (0: never) the checkpoint is saved on the way, and
    an interrupted run (Ctrl-C) saves where it stands before it stops.
    """
    steps = sampled_steps(algo)
    iterations, wall_time = 0, 0.0
    try:
        while steps < config.timesteps:
            start = time.perf_counter()
            result = algo.train()
            elapsed = time.perf_counter() - start
            new_steps = sampled_steps(algo)
            iterations += 1
            wall_time += elapsed
            log(
                f"iteration {algo.iteration}: {new_steps}/{config.timesteps} env steps "
                f"(+{new_steps - steps} in {elapsed:.1f} s, "
                f"{(new_steps - steps) / elapsed:.0f} env steps/s), "
                f"mean team return {team_return(result):.2f}"
            )
            steps = new_steps
            if checkpoint_every and iterations % checkpoint_every == 0 and steps < config.timesteps:
                checkpoint = save_checkpoint(algo, config, config.record(versions()))
                log(f"checkpoint at {steps} env steps: {checkpoint}")
    except KeyboardInterrupt:
        checkpoint = save_checkpoint(algo, config, config.record(versions()))
        log(f"interrupted at {sampled_steps(algo)} env steps; checkpoint {checkpoint}")
        raise
    record = config.record(versions())
    checkpoint = save_checkpoint(algo, config, record)
    rate = f", {steps / wall_time:.0f} env steps/s" if wall_time > 0 else ""
    log(f"{steps} env steps in {iterations} iterations{rate}; checkpoint {checkpoint}")
    return RllibRun(checkpoint, steps, iterations, wall_time)


_PPO_OPTIONS = (
    # (flag, PPOSettings field, type, help)
    ("--lr", "lr", float, "Adam step size"),
    ("--train-batch-size", "train_batch_size", int, "team steps per iteration"),
    ("--minibatch-size", "minibatch_size", int, "samples (robot steps) per gradient step"),
    ("--num-epochs", "num_epochs", int, "passes over each train batch"),
    ("--gamma", "gamma", float, "discount per control period"),
    ("--lambda", "lambda_", float, "GAE λ"),
)
_RUN_OPTIONS = ("env_id", "action_mode", "seed", "num_env_runners")
"""Options a resumed run takes from its checkpoint (with the PPO ones and --env-kwarg)."""


def build_parser() -> argparse.ArgumentParser:
    """The command-line interface of the module docstring."""
    parser = argparse.ArgumentParser(
        prog="python -m agents.train_rllib",
        description="Train one PPO policy shared by every robot (residual on the HQP by "
        "default) with Ray RLlib on the PettingZoo parallel transport env.",
    )
    add = parser.add_argument
    add("--env-id", help=f"registered environment id (default {RllibConfig.env_id})")
    add_env_kwarg_option(parser)
    add("--action-mode", help="residual (default), gain_residual, safe_residual or direct")
    add(
        "--timesteps",
        type=int,
        default=RllibConfig.timesteps,
        help=f"team steps to sample in all (default {RllibConfig.timesteps})",
    )
    add("--seed", type=int, help="RLlib's seed; env runner w first resets with seed + w")
    add("--out", default=RllibConfig.out, help=f"output folder (default {RllibConfig.out})")
    add("--num-env-runners", type=int, help="remote sampling workers (default 0: the driver)")
    add("--address", help="join this running Ray cluster (e.g. auto) instead of a local Ray")
    add("--num-cpus", type=int, help="CPUs of the local Ray (default: the machine's cores)")
    add("--resume", type=Path, metavar="CHECKPOINT_DIR", help="continue from this checkpoint")
    add(
        "--checkpoint-every",
        type=int,
        default=10,
        metavar="K",
        help="also save the checkpoint every K iterations (0: only at the end; default 10)",
    )
    defaults = PPOSettings()
    for flag, name, kind, text in _PPO_OPTIONS:
        metavar = flag.lstrip("-").replace("-", "_").upper()
        add(
            flag,
            dest=name,
            type=kind,
            metavar=metavar,
            help=f"{text} (default: agents/hyperparams/ppo.yml's for the id and mode, else "
            f"{getattr(defaults, name)})",
        )
    return parser


def config_from_args(args: argparse.Namespace) -> RllibConfig:
    """The :class:`RllibConfig` of parsed arguments (a resumed run's from its checkpoint).

    Raises:
        ValueError: for a bad value, or with ``--resume``, an option that the checkpoint
            sets.
        FileNotFoundError: for a resume folder that is not an agents.train_rllib checkpoint.
    """
    ppo = {name: getattr(args, name) for _, name, _, _ in _PPO_OPTIONS}
    ppo = {name: value for name, value in ppo.items() if value is not None}
    run = {name: getattr(args, name) for name in _RUN_OPTIONS if getattr(args, name) is not None}
    if args.resume is not None:
        given = sorted([*ppo, *run] + (["env_kwarg"] if args.env_kwarg else []))
        if given:
            flags = ", ".join("--" + name.rstrip("_").replace("_", "-") for name in given)
            raise ValueError(
                f"{flags}: a resumed run keeps its checkpoint's settings; drop them, or start "
                "a new run without --resume"
            )
        record = read_checkpoint_config(args.resume)
        return RllibConfig.from_record(record, timesteps=args.timesteps, out=args.out)
    tuned = hyperparameters(
        run.get("env_id", RllibConfig.env_id), run.get("action_mode", RllibConfig.action_mode)
    )
    return RllibConfig(
        **run,
        env_kwargs={**(tuned.get("env_kwargs") or {}), **parse_env_kwargs(args.env_kwarg)},
        timesteps=args.timesteps,
        out=args.out,
        ppo=PPOSettings(**{**_tuned_ppo(tuned), **ppo}),
    )


def _tuned_ppo(tuned: dict[str, Any]) -> dict[str, Any]:
    """The :class:`PPOSettings` that the SB3 hyperparameter file sets for the id and mode.

    The discount, GAE λ, step size, epochs, layer sizes and the start of the policy (zero
    head, log-std) carry over; the batch sizes do not (RLlib's are counted otherwise).
    """
    names = {
        "gamma": "gamma",
        "gae_lambda": "lambda_",
        "learning_rate": "lr",
        "n_epochs": "num_epochs",
        "zero_head": "zero_head",
    }
    settings = {names[key]: value for key, value in tuned.items() if key in names}
    policy = tuned.get("policy_kwargs") or {}
    if "log_std_init" in policy:
        settings["initial_log_std"] = policy["log_std_init"]
    if "net_arch" in policy:
        settings["hidden"] = tuple(policy["net_arch"])
    return settings


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return 0 (exit code 2 with a message for bad input)."""
    run_command(argv)
    return 0


def run_command(argv: Sequence[str] | None = None) -> RllibRun:
    """Run the command line and return what the run left (exit 2 for bad input)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.num_cpus is not None and args.num_cpus < 1:
        parser.error(f"--num-cpus must be >= 1, got {args.num_cpus}")
    if args.checkpoint_every < 0:
        parser.error(f"--checkpoint-every must be >= 0, got {args.checkpoint_every}")
    if args.address is not None and args.num_cpus is not None:
        parser.error("--num-cpus sets a local Ray's CPUs; a cluster (--address) has its own")
    try:
        config = config_from_args(args)
        check_run(config, args.resume)
    except (ValueError, FileNotFoundError) as error:
        parser.error(str(error))
    try:
        return train(
            config,
            resume=args.resume,
            address=args.address,
            num_cpus=args.num_cpus,
            checkpoint_every=args.checkpoint_every,
        )
    except ConnectionError as error:
        parser.error(
            f"no Ray cluster at --address {args.address} ({error}); start one with "
            "`ray start --head`, or drop --address for a local Ray"
        )


if __name__ == "__main__":
    sys.exit(main())
