"""The settings of a residual PPO run, checked once, and their ``config.json``.

:class:`TrainConfig` holds every setting of :mod:`agents.train_ppo`: the environment (id,
scenario, robot count, action mode, any other keyword), the PPO hyperparameters (exactly the
``stable_baselines3.PPO`` arguments of the same names), the run's size and seed, and the
evaluation at the end. :func:`parse_env_kwargs` reads the repeated ``--env-kwarg key=value``
options, each value a YAML scalar or flow sequence (``0.3``, ``true``, ``null``,
``[0.5, 1.0]``, ``sim2``).
"""

from __future__ import annotations

import json
import math
import numbers
from collections.abc import Iterable
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

import yaml

from hqp_env.envs.config import ACTION_MODES
from hqp_env.world.specs import check_count

__all__ = [
    "CONFIG_NAME",
    "RESERVED_ENV_KEYWORDS",
    "TrainConfig",
    "load_run_config",
    "parse_env_kwargs",
]

CONFIG_NAME = "config.json"
"""File name of a run's settings, beside its ``model.zip``."""

RESERVED_ENV_KEYWORDS = ("scenario", "n_robots", "action_mode")
"""Environment keywords with their own option (``--scenario``, ...), not ``--env-kwarg``."""


def _check_fraction(value: object, name: str, *, open_low: bool = True) -> None:
    valid = isinstance(value, numbers.Real) and not isinstance(value, bool)
    low_ok = valid and (value > 0 if open_low else value >= 0)
    if not (valid and math.isfinite(value) and low_ok and value <= 1):
        bounds = "(0, 1]" if open_low else "[0, 1]"
        raise ValueError(f"{name} must be a number in {bounds}, got {value!r}")


@dataclass(frozen=True)
class TrainConfig:
    """Every setting of a residual PPO training run.

    Attributes:
        env_id: a registered id (``hqp_env/Transport-v0``, ``hqp_env/TransportDisturbed-v0``,
            ``hqp_env/TransportMission-v0``).
        scenario: built-in name, ``"random"`` (a new random scenario per episode) or a file.
        n_robots: robot count of ``scenario="random"`` (>= 3); not passed to the
            environment for other scenarios, which have their own count.
        action_mode: ``"residual"``, ``"direct"`` or ``"safe_residual"``.
        env_kwargs: any other keyword of :class:`~hqp_env.envs.TransportEnv`.
        timesteps: environment steps of training, summed over the envs (>= 1).
        n_envs: parallel environments (subprocesses when > 1).
        seed: seed of PPO (torch, numpy) and of env i's first reset (seed + i).
        out: output folder of the run.
        log_std_init: initial log standard deviation of the Gaussian policy (SB3's default
            is 0, a standard deviation of 1: a full-scale random residual).
        learning_rate: Adam step size.
        n_steps: steps per env per rollout.
        batch_size: minibatch size (<= n_steps * n_envs).
        n_epochs: optimisation epochs per rollout.
        gamma: discount factor per control period.
        gae_lambda: GAE λ.
        clip_range: PPO clip range.
        ent_coef: entropy bonus coefficient.
        net_arch: hidden layer sizes of the policy and the value network.
        eval_episodes: episodes of the evaluation at the end (0: none).
        eval_seed: seed of the first evaluation episode (episode k uses eval_seed + k).

    Raises:
        ValueError: for a bad value (the message names the setting and the accepted range).
    """

    env_id: str = "hqp_env/Transport-v0"
    scenario: str = "random"
    n_robots: int = 4
    action_mode: str = "residual"
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    timesteps: int = 50_000
    n_envs: int = 2
    seed: int = 0
    out: str = "runs/ppo"
    log_std_init: float = -2.0
    learning_rate: float = 3e-4
    n_steps: int = 1024
    batch_size: int = 64
    n_epochs: int = 10
    gamma: float = 0.99
    gae_lambda: float = 0.95
    clip_range: float = 0.2
    ent_coef: float = 0.0
    net_arch: tuple[int, ...] = (64, 64)
    eval_episodes: int = 10
    eval_seed: int = 1000

    def __post_init__(self) -> None:
        if self.action_mode not in ACTION_MODES:
            raise ValueError(
                f"action mode must be one of {', '.join(ACTION_MODES)}, got {self.action_mode!r}"
            )
        reserved = sorted(set(self.env_kwargs) & set(RESERVED_ENV_KEYWORDS))
        if reserved:
            raise ValueError(
                f"env keyword(s) {reserved} have their own options (--scenario, --n-robots, "
                "--action-mode); do not pass them as --env-kwarg"
            )
        for name, low in (
            ("n_robots", 3),
            ("timesteps", 1),
            ("n_envs", 1),
            ("seed", 0),
            ("n_steps", 2),
            ("batch_size", 2),
            ("n_epochs", 1),
            ("eval_episodes", 0),
            ("eval_seed", 0),
        ):
            object.__setattr__(self, name, check_count(getattr(self, name), name, low))
        if self.batch_size > self.n_steps * self.n_envs:
            raise ValueError(
                f"batch_size ({self.batch_size}) must be <= n_steps * n_envs "
                f"({self.n_steps * self.n_envs}), the size of a rollout"
            )
        for name in ("learning_rate", "clip_range"):
            value = getattr(self, name)
            if not (isinstance(value, numbers.Real) and math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
        _check_fraction(self.gamma, "gamma")
        _check_fraction(self.gae_lambda, "gae_lambda", open_low=False)
        if not (math.isfinite(self.ent_coef) and self.ent_coef >= 0):
            raise ValueError(f"ent_coef must be a finite number >= 0, got {self.ent_coef!r}")
        if not math.isfinite(self.log_std_init):
            raise ValueError(f"log_std_init must be finite, got {self.log_std_init!r}")
        if not self.net_arch or any(
            isinstance(size, bool) or not isinstance(size, int) or size < 1
            for size in self.net_arch
        ):
            raise ValueError(f"net_arch must be positive layer sizes, got {self.net_arch!r}")
        object.__setattr__(self, "net_arch", tuple(self.net_arch))
        object.__setattr__(self, "env_kwargs", dict(self.env_kwargs))

    @property
    def environment_kwargs(self) -> dict[str, Any]:
        """Every keyword given to ``gym.make(env_id, ...)``.

        ``n_robots`` only for ``scenario="random"``: a fixed scenario has its own count.
        """
        robots = {"n_robots": self.n_robots} if self.scenario == "random" else {}
        return {
            "scenario": self.scenario,
            **robots,
            "action_mode": self.action_mode,
            **self.env_kwargs,
        }

    @property
    def ppo_kwargs(self) -> dict[str, Any]:
        """The ``stable_baselines3.PPO`` arguments of this run (besides policy and env)."""
        return {
            "learning_rate": self.learning_rate,
            "n_steps": self.n_steps,
            "batch_size": self.batch_size,
            "n_epochs": self.n_epochs,
            "gamma": self.gamma,
            "gae_lambda": self.gae_lambda,
            "clip_range": self.clip_range,
            "ent_coef": self.ent_coef,
            "seed": self.seed,
            "policy_kwargs": {"log_std_init": self.log_std_init, "net_arch": list(self.net_arch)},
        }

    def to_json(self) -> dict[str, Any]:
        """The settings as JSON values (``net_arch`` a list)."""
        values = asdict(self)
        values["net_arch"] = list(self.net_arch)
        return values

    @classmethod
    def from_json(cls, values: dict[str, Any]) -> TrainConfig:
        """The settings written by :meth:`to_json`.

        Raises:
            ValueError: for an unknown setting or a bad value.
        """
        known = {item.name for item in fields(cls)}
        unknown = sorted(set(values) - known)
        if unknown:
            raise ValueError(f"unknown setting(s) {unknown}; known: {', '.join(sorted(known))}")
        return cls(**values)


def parse_env_kwargs(items: Iterable[str]) -> dict[str, Any]:
    """``key=value`` strings as keywords, each value parsed as YAML (``0.3``, ``[1, 2]``).

    Raises:
        ValueError: for an item without ``=``, a key that is not a Python identifier, a
            value YAML cannot read (or a mapping) or a key given twice.
    """
    kwargs: dict[str, Any] = {}
    for item in items:
        key, separator, text = item.partition("=")
        key = key.strip()
        if not separator or not key.isidentifier():
            raise ValueError(
                f"--env-kwarg takes key=value with a keyword name as key "
                f"(e.g. time_limit=20), got {item!r}"
            )
        if key in kwargs:
            raise ValueError(f"--env-kwarg {key} is given twice")
        try:
            value = yaml.safe_load(text)
        except yaml.YAMLError as error:
            raise ValueError(f"--env-kwarg {key}: {text!r} is not a YAML value ({error})") from None
        if isinstance(value, dict):
            raise ValueError(f"--env-kwarg {key}: a mapping is not an env keyword value")
        kwargs[key] = value
    return kwargs


def load_run_config(model_path: str | Path) -> TrainConfig:
    """The :class:`TrainConfig` in the ``config.json`` beside a ``model.zip``.

    Raises:
        FileNotFoundError: when the model or its ``config.json`` is missing.
        ValueError: for a config that is not a training run's.
    """
    model_path = Path(model_path)
    if not model_path.is_file():
        raise FileNotFoundError(f"no model file {model_path} (train one with agents.train_ppo)")
    config_path = model_path.parent / CONFIG_NAME
    if not config_path.is_file():
        raise FileNotFoundError(
            f"no {CONFIG_NAME} beside {model_path}; agents.train_ppo writes it with the model"
        )
    values = json.loads(config_path.read_text())
    if not isinstance(values, dict) or "settings" not in values:
        raise ValueError(f"{config_path} has no 'settings' (not written by agents.train_ppo)")
    return TrainConfig.from_json(values["settings"])
