"""Environments for training and evaluation, one BLAS and one torch thread per process.

The HQP in every step is many small QPs: multi-threaded BLAS only adds contention (and with
several env processes on a few cores it is catastrophic), so every process that runs an
environment uses one thread. :func:`single_thread` sets it for the current process and for
the subprocesses it starts (``OPENBLAS_NUM_THREADS`` and friends are read when numpy loads,
so a worker inherits them from the environment of its parent).
"""

from __future__ import annotations

import functools
import os
from pathlib import Path
from typing import Any

import gymnasium as gym
import pettingzoo
import torch
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecEnv, VecMonitor

import hqp_env  # noqa: F401 (registers the environment ids)
from agents.shared_vec_env import SharedPolicyVecEnv
from hqp_env.envs import TransportParallelEnv

__all__ = [
    "MONITOR_KEYWORDS",
    "make_env",
    "make_parallel_env",
    "make_shared_vec_env",
    "make_training_vec_env",
    "single_thread",
]

_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
MONITOR_KEYWORDS = ("is_success", "goals_reached")
"""Info entries that the monitor log keeps per episode, beside return, length and time."""


def single_thread() -> None:
    """One BLAS thread (this process and the subprocesses it starts) and one torch thread."""
    for name in _THREAD_VARIABLES:
        os.environ[name] = "1"
    torch.set_num_threads(1)


def make_env(env_id: str, **env_kwargs: Any) -> gym.Env:
    """``gym.make(env_id, **env_kwargs)`` in a single-threaded process.

    Module-level (picklable by reference), so that a :class:`SubprocVecEnv` worker imports
    :mod:`hqp_env` (which registers the ids) before building its env.

    Raises:
        ValueError: for an unknown keyword or a bad value (from the environment).
        gymnasium.error.Error: for an unknown id.
    """
    single_thread()
    return gym.make(env_id, **env_kwargs)


def make_parallel_env(env_id: str, **env_kwargs: Any) -> TransportParallelEnv:
    """``pettingzoo.make("parallel", env_id, **env_kwargs)`` in a single-threaded process.

    The id sets the same keywords as in Gymnasium's registry (plant, reward, history).

    Raises:
        ValueError: for an unknown id, an unknown keyword or a bad value.
    """
    single_thread()
    if env_id not in pettingzoo.parallel_registry:
        known = ", ".join(name for name in pettingzoo.parallel_registry if "hqp_env" in name)
        raise ValueError(f"no parallel env {env_id!r} in PettingZoo's registry; known: {known}")
    return pettingzoo.make("parallel", env_id, **env_kwargs)


def make_shared_vec_env(
    env_id: str, env_kwargs: dict[str, Any], n_envs: int, seed: int, monitor_dir: Path
) -> VecEnv:
    """One slot per robot of ``n_envs`` parallel envs, monitored (:mod:`agents.shared_vec_env`).

    Copy c is seeded with ``seed + c`` at its first reset; every slot's episodes are logged to
    ``monitor_dir/shared.monitor.csv`` (one line per robot and episode).
    """
    monitor_dir.mkdir(parents=True, exist_ok=True)
    venv = SharedPolicyVecEnv(
        [functools.partial(make_parallel_env, env_id, **env_kwargs) for _ in range(n_envs)]
    )
    venv.seed(seed)
    return VecMonitor(venv, filename=str(monitor_dir / "shared"), info_keywords=MONITOR_KEYWORDS)


def make_training_vec_env(
    env_id: str, env_kwargs: dict[str, Any], n_envs: int, seed: int, monitor_dir: Path
) -> VecEnv:
    """``n_envs`` monitored envs: subprocesses when ``n_envs > 1``, else in this process.

    Env i is seeded with ``seed + i`` at its first reset (SB3's ``make_vec_env``), and its
    episodes are logged to ``monitor_dir/i.monitor.csv`` with :data:`MONITOR_KEYWORDS`.
    """
    single_thread()
    monitor_dir.mkdir(parents=True, exist_ok=True)
    return make_vec_env(
        functools.partial(make_env, env_id),
        n_envs=n_envs,
        seed=seed,
        monitor_dir=str(monitor_dir),
        env_kwargs=env_kwargs,
        vec_env_cls=SubprocVecEnv if n_envs > 1 else DummyVecEnv,
        monitor_kwargs={"info_keywords": MONITOR_KEYWORDS},
    )
