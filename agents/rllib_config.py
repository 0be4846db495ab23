"""The settings of an RLlib PPO run and the ``config.json`` that a checkpoint carries.

:class:`PPOSettings` holds the PPO and model settings, SB3's defaults rather than RLlib's
(RLlib's: lr 5e-5, λ 1, 30 epochs, a KL penalty, the squared value error clipped at 10, a
256×256 model with a state-dependent log-std). :class:`RllibConfig` holds the run: the
environment, the budget, the seed and the output folder. :func:`write_run_config` writes the
run's ``config.json`` into the checkpoint folder and beside it, so that the environment's
keywords are recoverable from the checkpoint folder alone; :func:`read_checkpoint_config`
reads it back. This module does not import ray.
"""

from __future__ import annotations

import dataclasses
import json
import math
import numbers
import sys
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

from agents.config import CONFIG_NAME, MAX_TRAINING_SEED, TEST_SEED, VALIDATION_SEED
from hqp_env.envs.config import ACTION_MODES
from hqp_env.envs.registration import ENV_IDS
from hqp_env.world.specs import check_count, check_positive

__all__ = [
    "AGENT",
    "CHECKPOINT_NAME",
    "CONFIG_NAME",
    "MODE_DEFAULTS",
    "PPOSettings",
    "RllibConfig",
    "json_values",
    "read_checkpoint_config",
    "write_run_config",
]

AGENT = "rllib"
"""The ``agent`` entry of the config.json of an RLlib run."""
CHECKPOINT_NAME = "checkpoint"
"""Folder of the run's checkpoint under ``--out`` (``Algorithm.save_to_path``)."""


MODE_DEFAULTS = {
    "residual": {"zero_head": True, "initial_log_std": -2.0},
    "direct": {"zero_head": False, "initial_log_std": -0.5},
}
"""The start of the policy per action mode, as in ``agents/hyperparams/ppo.yml``: in the
residual modes (``residual``, ``gain_residual``, ``safe_residual``) exactly the HQP with a
small exploration, in ``direct`` RLlib's small random head and a wider one."""


@dataclass(frozen=True)
class PPOSettings:
    """PPO's and the model's settings (RLlib's names), SB3's defaults.

    Attributes:
        lr: Adam step size.
        gamma: discount per control period, in (0, 1].
        lambda_: GAE λ, in [0, 1].
        num_epochs: passes over each train batch (>= 1).
        train_batch_size: team steps (env steps, one per control period) per iteration.
        minibatch_size: samples per gradient step; a sample is one robot's step, so a train
            batch holds ``train_batch_size * n`` of them for n robots. The default 256 with 4
            robots gives 32 minibatches per epoch, SB3's 2048 / 64.
        clip_param: PPO's ratio clip ε.
        vf_loss_coeff: weight of the value loss.
        entropy_coeff: weight of the entropy bonus.
        grad_clip: global-norm gradient clip (SB3's ``max_grad_norm``).
        hidden: hidden layer sizes of the actor and of the critic (separate networks, tanh).
        initial_log_std: the free log-std at the start; ``None``: the action mode's
            (:data:`MODE_DEFAULTS`: -2 in the residual modes, a std of 0.14 in action units).
        zero_head: start the policy head's output layer at zero (mean action 0: the HQP in
            the residual modes); ``None``: the action mode's (:data:`MODE_DEFAULTS`).

    PPO runs without a KL penalty and with the value loss unclipped (RLlib clips the
    squared error itself, at 10 by default, which fights unnormalised returns).

    Raises:
        ValueError: for a value out of its range (the message names the setting).
    """

    lr: float = 3e-4
    gamma: float = 0.99
    lambda_: float = 0.95
    num_epochs: int = 10
    train_batch_size: int = 2048
    minibatch_size: int = 256
    clip_param: float = 0.2
    vf_loss_coeff: float = 0.5
    entropy_coeff: float = 0.0
    grad_clip: float = 0.5
    hidden: tuple[int, ...] = (128, 128)
    initial_log_std: float | None = None
    zero_head: bool | None = None

    def __post_init__(self) -> None:
        for name in ("lr", "clip_param", "grad_clip"):
            object.__setattr__(self, name, check_positive(getattr(self, name), name))
        for name in ("vf_loss_coeff", "entropy_coeff"):
            value = check_positive(getattr(self, name), name, zero_allowed=True)
            object.__setattr__(self, name, value)
        gamma, lambda_ = self.gamma, self.lambda_
        if not _is_number(gamma) or not 0 < gamma <= 1:
            raise ValueError(f"gamma must be a number in (0, 1], got {gamma!r}")
        if not _is_number(lambda_) or not 0 <= lambda_ <= 1:
            raise ValueError(f"lambda_ (GAE λ) must be a number in [0, 1], got {lambda_!r}")
        object.__setattr__(self, "gamma", float(gamma))
        object.__setattr__(self, "lambda_", float(lambda_))
        for name in ("num_epochs", "train_batch_size", "minibatch_size"):
            object.__setattr__(self, name, check_count(getattr(self, name), name))
        if self.minibatch_size > self.train_batch_size:
            raise ValueError(
                f"minibatch_size ({self.minibatch_size}) must be <= train_batch_size "
                f"({self.train_batch_size}): RLlib checks it against the batch's team steps"
            )
        if isinstance(self.hidden, str | bytes) or not self.hidden:
            raise ValueError(f"hidden must be a non-empty list of layer sizes, got {self.hidden!r}")
        hidden = tuple(check_count(size, "hidden layer size") for size in self.hidden)
        object.__setattr__(self, "hidden", hidden)
        log_std = self.initial_log_std
        if log_std is not None:
            if not _is_number(log_std) or not math.isfinite(log_std):
                raise ValueError(f"initial_log_std must be a finite number, got {log_std!r}")
            object.__setattr__(self, "initial_log_std", float(log_std))
        if self.zero_head is not None and not isinstance(self.zero_head, bool):
            raise ValueError(f"zero_head must be true or false, got {self.zero_head!r}")

    def for_mode(self, action_mode: str) -> PPOSettings:
        """These settings, ``zero_head`` and ``initial_log_std`` the action mode's where unset."""
        defaults = MODE_DEFAULTS["direct" if action_mode == "direct" else "residual"]
        unset = {name: value for name, value in defaults.items() if getattr(self, name) is None}
        return dataclasses.replace(self, **unset)

    def to_json(self) -> dict[str, Any]:
        """The settings, and the fixed ones (no KL loss, no value clip), as JSON values."""
        return {
            **json_values(asdict(self)),
            "use_kl_loss": False,
            "vf_clip_param": None,  # not clipped (RLlib gets inf)
            "vf_share_layers": False,
            "free_log_std": True,
            "activation": "tanh",
        }


@dataclass(frozen=True)
class RllibConfig:
    """Every setting of an RLlib PPO run (:mod:`agents.train_rllib`).

    Attributes:
        env_id: a registered id of :data:`hqp_env.envs.registration.ENV_IDS`.
        action_mode: ``"residual"``, ``"gain_residual"``, ``"direct"`` or ``"safe_residual"``.
        env_kwargs: every other keyword of ``transport_v0.parallel_env`` over the id's.
        timesteps: team steps (env steps, one per control period) to sample in all (>= 1);
            training stops after the iteration that reaches them.
        seed: RLlib's seed (torch, numpy; env runner w's first reset is ``seed + w``).
        out: output folder; the checkpoint goes to ``out/checkpoint``.
        num_env_runners: remote sampling workers (0: sample in the driver process).
        ppo: PPO's and the model's settings (the action mode's start where unset).

    Raises:
        ValueError: for a bad value (the message names the setting and the accepted range).
    """

    env_id: str = "hqp_env/TransportMiscalibrated-v0"
    action_mode: str = "residual"
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    timesteps: int = 300_000
    seed: int = 0
    out: str = "runs/rllib"
    num_env_runners: int = 0
    ppo: PPOSettings = field(default_factory=PPOSettings)

    def __post_init__(self) -> None:
        if self.env_id not in ENV_IDS:
            raise ValueError(
                f"unknown env id {self.env_id!r}; registered: {', '.join(sorted(ENV_IDS))}"
            )
        if self.action_mode not in ACTION_MODES:
            raise ValueError(
                f"action mode must be one of {', '.join(ACTION_MODES)}, got {self.action_mode!r}"
            )
        if not isinstance(self.env_kwargs, Mapping):
            raise ValueError(f"env_kwargs must be a mapping, got {self.env_kwargs!r}")
        if "action_mode" in self.env_kwargs:
            raise ValueError("action_mode has its own option (--action-mode), not --env-kwarg")
        for name, low in (("timesteps", 1), ("seed", 0), ("num_env_runners", 0)):
            object.__setattr__(self, name, check_count(getattr(self, name), name, low))
        if self.seed + self.num_env_runners >= MAX_TRAINING_SEED:
            raise ValueError(
                f"seed + num_env_runners must be below {MAX_TRAINING_SEED}, got {self.seed} + "
                f"{self.num_env_runners}: larger training seeds would meet the validation "
                f"seeds ({VALIDATION_SEED}+)"
            )
        if not isinstance(self.ppo, PPOSettings):
            raise ValueError(f"ppo must be a PPOSettings, got {type(self.ppo).__name__}")
        object.__setattr__(self, "ppo", self.ppo.for_mode(self.action_mode))
        object.__setattr__(self, "env_kwargs", dict(self.env_kwargs))

    @property
    def environment_kwargs(self) -> dict[str, Any]:
        """The keywords given to ``pettingzoo.make("parallel", env_id, ...)``."""
        return {"action_mode": self.action_mode, **self.env_kwargs}

    @property
    def privileged(self) -> bool:
        """Whether the policy sees the true plant (the ``privileged`` env keyword)."""
        return bool({**ENV_IDS[self.env_id], **self.env_kwargs}.get("privileged", False))

    @property
    def training_seeds(self) -> list[int]:
        """The first reset seeds of the sampling envs: env runner w's is ``seed + w``.

        With no remote env runner the driver's (w = 0) samples; else runners 1 to N do.
        """
        if self.num_env_runners == 0:
            return [self.seed]
        return [self.seed + w for w in range(1, self.num_env_runners + 1)]

    def record(self, versions: Mapping[str, str]) -> dict[str, Any]:
        """The run's ``config.json``: settings, env keywords, seeds and library versions.

        ``env_kwargs`` holds the keywords given to ``pettingzoo.make`` (``action_mode``
        among them); ``id_kwargs`` the ones the id itself sets beneath them.
        """
        return {
            "agent": AGENT,
            "env_id": self.env_id,
            "env_kwargs": json_values(self.environment_kwargs),
            "id_kwargs": json_values(ENV_IDS[self.env_id]),
            "privileged": self.privileged,
            "seed": self.seed,
            "timesteps": self.timesteps,
            "num_env_runners": self.num_env_runners,
            "ppo": self.ppo.to_json(),
            "seeds": {
                "training": self.training_seeds,
                "validation": VALIDATION_SEED,
                "test": TEST_SEED,
            },
            "versions": {**versions, "python": sys.version.split()[0]},
        }

    @classmethod
    def from_record(cls, record: Mapping[str, Any], **changes: Any) -> RllibConfig:
        """The settings of a ``config.json`` written by :meth:`record`, with ``changes``.

        Raises:
            ValueError: for a record that is not an RLlib run's, or a bad value.
        """
        if record.get("agent") != AGENT or "ppo" not in record:
            raise ValueError(f"not the config.json of an RLlib run (agent {record.get('agent')!r})")
        env_kwargs = dict(record["env_kwargs"])
        known = {item.name for item in fields(PPOSettings)}
        values: dict[str, Any] = {
            "env_id": record["env_id"],
            "action_mode": env_kwargs.pop("action_mode", "residual"),
            "env_kwargs": env_kwargs,
            "timesteps": record["timesteps"],
            "seed": record["seed"],
            "num_env_runners": record.get("num_env_runners", 0),
            "ppo": PPOSettings(**{k: v for k, v in record["ppo"].items() if k in known}),
        }
        values.update(changes)
        return cls(**values)


def _is_number(value: object) -> bool:
    """Whether ``value`` is a real number (a bool is not one here)."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def json_values(value: Any) -> Any:
    """``value`` with tuples as lists and numpy scalars as numbers (JSON's types)."""
    return json.loads(json.dumps(value, default=_plain))


def _plain(value: Any) -> Any:
    if hasattr(value, "tolist"):  # numpy arrays and scalars
        return value.tolist()
    raise TypeError(f"{value!r} ({type(value).__name__}) is not a JSON value")


def write_run_config(record: Mapping[str, Any], *folders: Path) -> None:
    """Write ``record`` as ``config.json`` into every folder of ``folders`` (made if missing)."""
    text = json.dumps(record, indent=2) + "\n"
    for folder in folders:
        folder.mkdir(parents=True, exist_ok=True)
        (folder / CONFIG_NAME).write_text(text)


def read_checkpoint_config(checkpoint_dir: str | Path) -> dict[str, Any]:
    """The ``config.json`` inside an RLlib checkpoint folder written by agents.train_rllib.

    Raises:
        FileNotFoundError: for a missing folder, or a folder without ``config.json`` or
            RLlib's ``rllib_checkpoint.json``.
        ValueError: for a config.json that is not an RLlib run's.
    """
    folder = Path(checkpoint_dir)
    if not folder.is_dir():
        raise FileNotFoundError(
            f"no checkpoint folder {folder}; agents.train_rllib writes one to OUT/{CHECKPOINT_NAME}"
        )
    if not (folder / "rllib_checkpoint.json").is_file():
        raise FileNotFoundError(
            f"{folder} is not an RLlib checkpoint (no rllib_checkpoint.json); pass the folder "
            f"that Algorithm.save_to_path wrote, e.g. OUT/{CHECKPOINT_NAME}"
        )
    path = folder / CONFIG_NAME
    if not path.is_file():
        raise FileNotFoundError(
            f"no {CONFIG_NAME} in {folder}: the env's keywords are unknown; agents.train_rllib "
            "writes it into every checkpoint"
        )
    try:
        record = json.loads(path.read_text())
    except json.JSONDecodeError as error:
        raise ValueError(f"{path} is not JSON ({error})") from None
    if not isinstance(record, dict) or record.get("agent") != AGENT:
        agent = record.get("agent") if isinstance(record, dict) else None
        raise ValueError(f"{path} is not an RLlib run's config (agent {agent!r}, not {AGENT!r})")
    for key in ("env_id", "env_kwargs"):
        if key not in record:
            raise ValueError(f"{path} has no {key!r}")
    return record
