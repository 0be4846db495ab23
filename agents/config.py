"""The settings of a PPO run: the YAML hyperparameters, the command line over them, ``config.json``.

:class:`TrainConfig` holds every setting of :mod:`agents.train_ppo` and
:mod:`agents.train_shared` (its ``agent``: ``centralised`` or ``shared``).
:func:`resolve_config` builds one from a tracked hyperparameter file
(``agents/hyperparams/ppo.yml``, or ``ppo_shared.yml`` for the shared policy; rl-zoo3's
conventions, keyed by env id and then by action mode where the settings differ) with the
command line's options over it. :func:`parse_env_kwargs` reads the repeated
``--env-kwarg key=value`` options, each value a YAML scalar, sequence or mapping.

Seeds, fixed so that training, model selection and the reported evaluation never share an
episode: training env i of a run of seed k starts from ``reset(seed=k + i)`` (k small, i <
n_envs); the EvalCallback's episodes start from :data:`VALIDATION_SEED` every time; the
reported evaluations start from :data:`TEST_SEED`.
"""

from __future__ import annotations

import argparse
import copy
import inspect
import json
import re
from collections.abc import Iterable, Mapping
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

import yaml

from hqp_env.envs.config import ACTION_MODES
from hqp_env.world.specs import check_count

__all__ = [
    "AGENTS",
    "CONFIG_NAME",
    "HYPERPARAMS_PATH",
    "SHARED_HYPERPARAMS_PATH",
    "TEST_SEED",
    "VALIDATION_SEED",
    "TrainConfig",
    "add_env_kwarg_option",
    "hyperparameters",
    "load_run_config",
    "normalization_path",
    "parse_env_kwargs",
    "resolve_config",
]

CONFIG_NAME = "config.json"
"""File name of a run's settings, beside its ``model.zip``."""
HYPERPARAMS_PATH = Path(__file__).with_name("hyperparams") / "ppo.yml"
"""The tracked hyperparameter file of the centralised policy (:mod:`agents.train_ppo`)."""
SHARED_HYPERPARAMS_PATH = HYPERPARAMS_PATH.with_name("ppo_shared.yml")
"""The tracked hyperparameter file of the shared policy (:mod:`agents.train_shared`)."""
AGENTS = ("centralised", "shared")
"""What a policy drives: the whole team from the centralised observation, or each robot from
its own local observation (one policy shared by every robot)."""
VALIDATION_SEED = 10_000
"""First reset seed of the EvalCallback's episodes (model selection), the same every time."""
TEST_SEED = 100_000
"""First reset seed of the reported evaluations, disjoint from training and validation."""
MAX_TRAINING_SEED = VALIDATION_SEED // 2
"""Training seeds k + i stay below this, clear of the validation and test seeds."""

_CHECKPOINT = re.compile(r"^(?P<prefix>.+)_(?P<steps>\d+)_steps\.zip$")
_RUN_KEYS = {
    "n_envs",
    "n_timesteps",
    "policy",
    "normalize",
    "env_kwargs",
    "zero_head",
    "warmup_steps",
    "action_modes",
}
_NORMALIZE_KEYS = {"norm_obs", "norm_reward", "clip_obs", "clip_reward", "gamma", "epsilon"}


def _ppo_parameters() -> set[str]:
    from stable_baselines3 import PPO  # the rl extra; imported where it is needed

    return set(inspect.signature(PPO.__init__).parameters) - {"self", "policy", "env", "seed"}


@dataclass(frozen=True)
class TrainConfig:
    """Every setting of a PPO training run (see ``agents/hyperparams/ppo.yml``).

    Attributes:
        env_id: a registered id, e.g. ``hqp_env/TransportMiscalibrated-v0``.
        action_mode: ``"residual"``, ``"gain_residual"``, ``"direct"`` or ``"safe_residual"``.
        env_kwargs: every other keyword of ``gym.make(env_id, ...)``.
        timesteps: training team steps (control periods), summed over the envs (>= 1).
        n_envs: parallel environments (for ``centralised``, a ``SubprocVecEnv`` when > 1;
            for ``shared``, copies of the parallel env in this process).
        seed: seed of PPO (torch, numpy) and of env i's first reset (seed + i), in
            [0, 5000 - n_envs].
        out: output folder of the run.
        policy: the SB3 policy (``MlpPolicy``).
        ppo: the ``stable_baselines3.PPO`` arguments besides policy, env and seed (with
            ``policy_kwargs``).
        normalize: ``VecNormalize`` arguments, or ``None`` for no normalisation.
        zero_head: zero the action net's weight and bias, so that the untrained policy's
            mean action is exactly 0 (the HQP itself in the residual modes).
        warmup_steps: env steps during which only the value function learns (the actor,
            its action net and its log-std frozen), >= 0.
        eval_freq: env steps between EvalCallback evaluations (0: none).
        eval_episodes: episodes per EvalCallback evaluation, from :data:`VALIDATION_SEED`.
        checkpoint_freq: env steps between checkpoints (0: none).
        final_eval_episodes: episodes of the evaluation at the end, from :data:`TEST_SEED`
            (0: none).
        progress_bar: show SB3's progress bar (tqdm and rich).
        agent: ``"centralised"`` (one policy acts for the team on the Gymnasium env) or
            ``"shared"`` (one policy acts for each robot on the PettingZoo parallel env).

    Raises:
        ValueError: for a bad value (the message names the setting and the accepted range).
    """

    env_id: str = "hqp_env/TransportMiscalibrated-v0"
    action_mode: str = "residual"
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    timesteps: int = 300_000
    n_envs: int = 2
    seed: int = 0
    out: str = "runs/ppo"
    policy: str = "MlpPolicy"
    ppo: dict[str, Any] = field(default_factory=dict)
    normalize: dict[str, Any] | None = None
    zero_head: bool = True
    warmup_steps: int = 0
    eval_freq: int = 10_000
    eval_episodes: int = 10
    checkpoint_freq: int = 50_000
    final_eval_episodes: int = 20
    progress_bar: bool = False
    agent: str = "centralised"

    def __post_init__(self) -> None:
        if self.agent not in AGENTS:
            raise ValueError(f"agent must be one of {', '.join(AGENTS)}, got {self.agent!r}")
        if self.action_mode not in ACTION_MODES:
            raise ValueError(
                f"action mode must be one of {', '.join(ACTION_MODES)}, got {self.action_mode!r}"
            )
        if "action_mode" in self.env_kwargs:
            raise ValueError("action_mode has its own option (--action-mode), not --env-kwarg")
        for name, low in (
            ("timesteps", 1),
            ("n_envs", 1),
            ("seed", 0),
            ("warmup_steps", 0),
            ("eval_freq", 0),
            ("eval_episodes", 1),
            ("checkpoint_freq", 0),
            ("final_eval_episodes", 0),
        ):
            object.__setattr__(self, name, check_count(getattr(self, name), name, low))
        if self.seed + self.n_envs > MAX_TRAINING_SEED:
            raise ValueError(
                f"seed + n_envs must be at most {MAX_TRAINING_SEED}, got {self.seed} + "
                f"{self.n_envs}: larger training seeds would meet the validation seeds "
                f"({VALIDATION_SEED}+)"
            )
        for name in ("zero_head", "progress_bar"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"{name} must be true or false, got {getattr(self, name)!r}")
        unknown = sorted(set(self.ppo) - _ppo_parameters())
        if unknown:
            raise ValueError(
                f"unknown PPO argument(s) {unknown} in the hyperparameters; they must be "
                "arguments of stable_baselines3.PPO"
            )
        n_steps, batch_size = self.ppo.get("n_steps", 2048), self.ppo.get("batch_size", 64)
        for name, value in (("n_steps", n_steps), ("batch_size", batch_size)):
            check_count(value, name, 2)
        if self.agent == "centralised":
            self.check_rollout(slots=1)
        if self.normalize is not None:
            if not isinstance(self.normalize, Mapping):
                raise ValueError(
                    f"normalize must be false or a mapping of VecNormalize arguments, got "
                    f"{self.normalize!r}"
                )
            extra = sorted(set(self.normalize) - _NORMALIZE_KEYS)
            if extra:
                raise ValueError(
                    f"unknown VecNormalize argument(s) {extra}; known: "
                    f"{', '.join(sorted(_NORMALIZE_KEYS))}"
                )
            object.__setattr__(self, "normalize", dict(self.normalize))
        object.__setattr__(self, "env_kwargs", dict(self.env_kwargs))
        object.__setattr__(self, "ppo", copy.deepcopy(dict(self.ppo)))

    def check_rollout(self, slots: int) -> None:
        """Check that a minibatch fits in a rollout of n_steps × n_envs × ``slots`` steps.

        Args:
            slots: VecEnv slots per env: 1, or the robot count of a shared policy.

        Raises:
            ValueError: for a batch_size larger than the rollout.
        """
        n_steps, batch_size = self.ppo.get("n_steps", 2048), self.ppo.get("batch_size", 64)
        rollout = n_steps * self.n_envs * slots
        if batch_size > rollout:
            per_robot = " * robots" if self.agent == "shared" else ""
            raise ValueError(
                f"batch_size ({batch_size}) must be <= n_steps * n_envs{per_robot} "
                f"({rollout}), the size of a rollout"
            )

    @property
    def environment_kwargs(self) -> dict[str, Any]:
        """Every keyword given to ``gym.make(env_id, ...)`` (the id's own are beneath)."""
        return {"action_mode": self.action_mode, **self.env_kwargs}

    @property
    def privileged(self) -> bool:
        """Whether the policy sees the true plant (the ``privileged`` env keyword)."""
        return bool(self.env_kwargs.get("privileged", False))

    @property
    def ppo_kwargs(self) -> dict[str, Any]:
        """The ``stable_baselines3.PPO`` arguments of this run (besides policy and env)."""
        return {**copy.deepcopy(self.ppo), "seed": self.seed}

    def to_json(self) -> dict[str, Any]:
        """The settings as JSON values."""
        return json.loads(json.dumps(asdict(self)))

    @classmethod
    def from_json(cls, values: Mapping[str, Any]) -> TrainConfig:
        """The settings written by :meth:`to_json`.

        Raises:
            ValueError: for an unknown setting or a bad value.
        """
        known = {item.name for item in fields(cls)}
        unknown = sorted(set(values) - known)
        if unknown:
            raise ValueError(f"unknown setting(s) {unknown}; known: {', '.join(sorted(known))}")
        return cls(**values)


def hyperparameters(
    env_id: str, action_mode: str, path: str | Path = HYPERPARAMS_PATH
) -> dict[str, Any]:
    """The YAML settings of ``env_id`` (or ``default``), its ``action_mode`` entry merged in.

    Raises:
        FileNotFoundError: for a missing file.
        ValueError: for a file that is not a mapping of ids to mappings, or an unknown key.
    """
    path = Path(path)
    table = yaml.safe_load(path.read_text())
    if not isinstance(table, dict) or "default" not in table:
        raise ValueError(f"{path} must map env ids (and 'default') to settings")
    entry = table.get(env_id, table["default"])
    if not isinstance(entry, dict):
        raise ValueError(f"{path}: the entry of {env_id} must be a mapping")
    modes = entry.get("action_modes") or {}
    settings = {k: copy.deepcopy(v) for k, v in entry.items() if k != "action_modes"}
    if action_mode in modes:
        settings.update(copy.deepcopy(modes[action_mode]))  # each key replaced whole
    return settings


def resolve_config(
    env_id: str,
    action_mode: str = "residual",
    overrides: Mapping[str, Any] | None = None,
    env_kwargs: Mapping[str, Any] | None = None,
    path: str | Path = HYPERPARAMS_PATH,
) -> TrainConfig:
    """The run's settings: the YAML's for the id and mode, then ``overrides`` and keywords.

    Args:
        env_id: the environment id.
        action_mode: the action mode.
        overrides: :class:`TrainConfig` fields (``timesteps``, ``seed``, ...), PPO
            arguments (``learning_rate``, ...) and ``log_std_init`` (into ``policy_kwargs``)
            given on the command line; they win.
        env_kwargs: env keywords given on the command line, merged over the YAML's.
        path: the hyperparameter file.

    Raises:
        ValueError: for an unknown setting or a bad value.
    """
    settings = hyperparameters(env_id, action_mode, path)
    extra = sorted(set(settings) - _RUN_KEYS - _ppo_parameters())
    if extra:
        raise ValueError(f"{path}: unknown setting(s) {extra} for {env_id}")
    overrides = dict(overrides or {})
    own = {item.name for item in fields(TrainConfig)}
    ppo = {k: v for k, v in settings.items() if k not in _RUN_KEYS}
    if "log_std_init" in overrides:
        ppo["policy_kwargs"] = {
            **ppo.get("policy_kwargs", {}),
            "log_std_init": overrides.pop("log_std_init"),
        }
    for key in list(overrides):
        if key not in own:
            if key not in _ppo_parameters():
                raise ValueError(f"unknown setting {key!r}: neither a run setting nor a PPO one")
            ppo[key] = overrides.pop(key)
    normalize = settings.get("normalize", False)
    values: dict[str, Any] = {
        "env_id": env_id,
        "action_mode": action_mode,
        "env_kwargs": {**(settings.get("env_kwargs") or {}), **(env_kwargs or {})},
        "timesteps": settings.get("n_timesteps", TrainConfig.timesteps),
        "n_envs": settings.get("n_envs", TrainConfig.n_envs),
        "policy": settings.get("policy", TrainConfig.policy),
        "normalize": normalize if isinstance(normalize, Mapping) else None,
        "zero_head": settings.get("zero_head", TrainConfig.zero_head),
        "warmup_steps": settings.get("warmup_steps", TrainConfig.warmup_steps),
        "ppo": ppo,
    }
    if normalize is True:
        values["normalize"] = {}
    values.update(overrides)
    return TrainConfig(**values)


ENV_KWARG_HELP = "any other env keyword (YAML value, e.g. time_limit=20); repeatable"
"""The help of a trainer's ``--env-kwarg`` option."""


def add_env_kwarg_option(parser: argparse.ArgumentParser, text: str = ENV_KWARG_HELP) -> None:
    """Add the repeatable ``--env-kwarg KEY=VALUE`` option (read by :func:`parse_env_kwargs`)."""
    parser.add_argument("--env-kwarg", action="append", default=[], metavar="KEY=VALUE", help=text)


def parse_env_kwargs(items: Iterable[str]) -> dict[str, Any]:
    """``key=value`` strings as keywords, each value parsed as YAML (``0.3``, ``[1, 2]``).

    Raises:
        ValueError: for an item without ``=``, a key that is not a Python identifier, a
            value YAML cannot read or a key given twice.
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
            kwargs[key] = yaml.safe_load(text)
        except yaml.YAMLError as error:
            raise ValueError(f"--env-kwarg {key}: {text!r} is not a YAML value ({error})") from None
    return kwargs


def normalization_path(model_path: str | Path) -> Path:
    """Where the VecNormalize statistics of a saved model are.

    ``model.zip`` → ``vecnormalize.pkl``, ``best_model.zip`` → ``best_vecnormalize.pkl``, a
    checkpoint ``<prefix>_<steps>_steps.zip`` → ``<prefix>_vecnormalize_<steps>_steps.pkl``
    (CheckpointCallback's names), anything else ``<stem>_vecnormalize.pkl``.
    """
    model_path = Path(model_path)
    match = _CHECKPOINT.match(model_path.name)
    if model_path.name == "model.zip":
        name = "vecnormalize.pkl"
    elif model_path.name == "best_model.zip":
        name = "best_vecnormalize.pkl"
    elif match is not None:
        name = f"{match['prefix']}_vecnormalize_{match['steps']}_steps.pkl"
    else:
        name = f"{model_path.stem}_vecnormalize.pkl"
    return model_path.with_name(name)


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
