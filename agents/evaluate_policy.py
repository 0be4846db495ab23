"""Does the policy help? A trained policy, the HQP alone and the radius oracle, same episodes.

Usage::

    python -m agents.evaluate_policy \
        --model results/rl/TransportMiscalibrated-v0/residual/seed0/model.zip \
        --episodes 50 --seed 100000 --out eval.json

``--model`` is a ``model.zip`` of :mod:`agents.train_ppo` (a centralised policy) or of
:mod:`agents.train_shared` (one policy for every robot, run robot by robot on each one's
local observation in the PettingZoo parallel env, :class:`~agents.team_env.TeamEnv`), or the
checkpoint folder of :mod:`agents.train_rllib` (its shared RLModule, deterministic; needs ray:
run it with ``.venv-rllib/bin/python``, see ``make rllib``). The environment is the one the
model was trained on (the ``config.json`` beside the model, or inside the checkpoint), with
the ``--env-kwarg`` changes; the VecNormalize statistics beside the model
(``vecnormalize.pkl``, or :func:`~agents.config.normalization_path`'s name for a best model
or a checkpoint) are loaded with it, frozen. :func:`evaluate_policy` runs the policy
(deterministic: the Gaussian's mean), the HQP alone (a = 0 in ``residual`` mode, or in
``safe_residual`` mode if the model was trained in it: both send the HQP's command bit for
bit, as ``gain_residual`` does) and the radius oracle
(:class:`~baselines.oracle.RadiusOracle`: the HQP's command divided by each robot's true
wheel-radius ratio) on episodes from seeds ``seed``, ``seed + 1``, ...: the same scenarios,
plant draws and noise for all three. Per policy
(``policy``, ``hqp``, ``oracle``) the JSON has ``success_rate``, ``mean_time_to_goal``,
``mean_pin_force``, ``p95_pin_force``, ``max_pin_force``, ``cost_sum``,
``collision_episodes`` and more (:class:`~agents.episodes.PolicyMetrics`), and every
episode. It goes to ``--out`` (default ``evaluation.json`` beside the model or the checkpoint
folder) and ``.md``
beside it, and the table is printed. The reported evaluations use seeds from 100000
(:data:`~agents.config.TEST_SEED`), disjoint from training and validation. Exit code 2, with
a message, for bad input. ``PPO.load`` unpickles: load only files you trust.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3 import PPO
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv, VecNormalize

from agents.config import (
    TEST_SEED,
    add_env_kwarg_option,
    load_run_config,
    normalization_path,
    parse_env_kwargs,
)
from agents.envs import make_env, make_parallel_env, single_thread
from agents.episodes import EpisodeStats, PolicyMetrics, run_episodes, summarise, zero_policy
from agents.shared_vec_env import SharedPolicyVecEnv
from agents.team_env import TeamEnv, shared_actor
from baselines.oracle import RadiusOracle
from hqp_env.world.specs import check_count

__all__ = [
    "Evaluation",
    "build_parser",
    "evaluate_actor",
    "evaluate_policy",
    "evaluation_table",
    "load_normalization",
    "load_policy",
    "main",
    "model_policy",
    "policy_env",
    "statistics_path",
    "write_evaluation",
]

_HQP_MODES = ("residual", "safe_residual")


@dataclass(frozen=True)
class Evaluation:
    """A policy, the HQP alone and the radius oracle on the same seeded episodes.

    Attributes:
        env_id: the environment id.
        env_kwargs: the policy's environment keywords.
        hqp_action_mode: the action mode the HQP alone and the oracle ran in.
        seed: seed of the first episode.
        policy: the trained policy's figures.
        hqp: the HQP's figures.
        oracle: the radius oracle's figures.
        policy_episodes: the policy's episodes.
        hqp_episodes: the HQP's episodes.
        oracle_episodes: the oracle's episodes.
    """

    env_id: str
    env_kwargs: dict[str, Any]
    hqp_action_mode: str
    seed: int
    policy: PolicyMetrics
    hqp: PolicyMetrics
    oracle: PolicyMetrics
    policy_episodes: list[EpisodeStats]
    hqp_episodes: list[EpisodeStats]
    oracle_episodes: list[EpisodeStats]


def load_normalization(path: str | Path, env: gym.Env) -> VecNormalize:
    """Saved VecNormalize statistics for ``env``'s spaces, frozen (no updates, raw reward).

    Args:
        path: the ``.pkl`` of the statistics.
        env: the env the policy acts in: a Gymnasium env of the model's spaces, or a
            :class:`~agents.team_env.TeamEnv` for a shared policy (statistics of one robot's
            local observation).

    Raises:
        FileNotFoundError: for a missing file.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no normalisation statistics {path}")
    if isinstance(env, TeamEnv):
        venv: VecEnv = SharedPolicyVecEnv([lambda: env.env])
    else:
        venv = DummyVecEnv([lambda: env])
    statistics = VecNormalize.load(str(path), venv)
    statistics.training = False
    statistics.norm_reward = False
    return statistics


def model_policy(
    model: BaseAlgorithm, normalization: VecNormalize | None = None
) -> Callable[[np.ndarray], np.ndarray]:
    """The deterministic action of ``model`` for a raw observation (normalised first)."""

    def act(observation: np.ndarray) -> np.ndarray:
        if normalization is not None:
            observation = normalization.normalize_obs(observation)
        return model.predict(observation, deterministic=True)[0]

    return act


def load_policy(model_path: str | Path, env: gym.Env) -> Callable[[np.ndarray], np.ndarray]:
    """The deterministic policy of a saved model, its statistics loaded if it was normalised.

    Args:
        model_path: a ``model.zip`` (or best model, or checkpoint) of :mod:`agents.train_ppo`
            or :mod:`agents.train_shared`, its ``config.json`` beside it.
        env: the env the policy acts in (:func:`policy_env`): of the model's spaces, or the
            :class:`~agents.team_env.TeamEnv` of a shared policy, which then acts for every
            robot on its own row of the observation.

    Raises:
        FileNotFoundError: for a missing model, config or statistics file.
        ValueError: for a config that is not a training run's.
    """
    path = statistics_path(model_path)
    statistics = load_normalization(path, env) if path is not None else None
    act = model_policy(PPO.load(model_path, device="cpu"), statistics)
    return shared_actor(act) if load_run_config(model_path).agent == "shared" else act


def policy_env(env_id: str, env_kwargs: dict[str, Any], agent: str = "centralised") -> gym.Env:
    """The env a policy of ``agent`` acts in: ``gym.make``, or the parallel env as a team.

    Raises:
        ValueError: for an unknown agent, id or keyword, or a bad value.
        gymnasium.error.Error: for an unknown Gymnasium id.
    """
    if agent == "centralised":
        return make_env(env_id, **env_kwargs)
    if agent in ("shared", "rllib"):
        return TeamEnv(make_parallel_env(env_id, **env_kwargs))
    raise ValueError(f"agent must be centralised, shared or rllib, got {agent!r}")


def statistics_path(model_path: str | Path) -> Path | None:
    """The VecNormalize statistics a saved model needs; ``None`` if it was not normalised.

    Raises:
        FileNotFoundError: for a missing model or config, or missing statistics of a model
            trained with VecNormalize.
        ValueError: for a config that is not a training run's.
    """
    if load_run_config(model_path).normalize is None:
        return None
    path = normalization_path(model_path)
    if not path.is_file():
        raise FileNotFoundError(f"the model was trained with VecNormalize but {path} is missing")
    return path


def evaluate_policy(
    model: BaseAlgorithm,
    env_id: str,
    env_kwargs: dict[str, Any],
    episodes: int = 10,
    seed: int = TEST_SEED,
    normalization: str | Path | None = None,
    agent: str = "centralised",
) -> Evaluation:
    """Run ``model`` (deterministic), the HQP alone and the oracle on the same episodes.

    Args:
        model: a trained SB3 model of the env's spaces (of one robot's for ``shared``).
        env_id: the environment id the model acts in.
        env_kwargs: its keywords (as for ``gym.make``).
        episodes: episode count per policy (>= 1).
        seed: episode k starts from ``reset(seed=seed + k)``.
        normalization: the model's VecNormalize statistics (``None``: it has none).
        agent: ``"centralised"`` (the model acts for the team) or ``"shared"`` (it acts for
            each robot on its local observation, in the parallel env).

    Raises:
        ValueError: for fewer than one episode, a negative seed, or spaces that do not
            match the model's.
        FileNotFoundError: for a missing statistics file.
    """
    single_thread()
    env = policy_env(env_id, env_kwargs, agent)
    acting = env.env if isinstance(env, TeamEnv) else env
    for kind in ("observation_space", "action_space"):
        space = getattr(acting, kind)
        space = space(acting.possible_agents[0]) if callable(space) else space
        if space != getattr(model, kind):
            env.close()
            raise ValueError(
                f"the env's {kind} {space} is not the model's {getattr(model, kind)}; "
                "evaluate with the robot count, obstacle_slots, history and privileged "
                "settings the model was trained with"
            )
    statistics = load_normalization(normalization, env) if normalization else None
    act = model_policy(model, statistics)
    return evaluate_actor(
        act if agent == "centralised" else shared_actor(act),
        env,
        env_id,
        env_kwargs,
        episodes,
        seed,
    )


def evaluate_actor(
    policy: Callable[[np.ndarray], np.ndarray],
    env: gym.Env,
    env_id: str,
    env_kwargs: dict[str, Any],
    episodes: int = 10,
    seed: int = TEST_SEED,
) -> Evaluation:
    """Run ``policy`` in ``env``, and the HQP alone and the oracle, on the same episodes.

    Args:
        policy: the observation of ``env`` to its action.
        env: the env the policy acts in (:func:`policy_env`), closed here.
        env_id: its id; the HQP and the oracle run in ``gym.make(env_id, ...)``.
        env_kwargs: its keywords.
        episodes: episode count per policy (>= 1).
        seed: episode k starts from ``reset(seed=seed + k)``.

    Raises:
        ValueError: for fewer than one episode or a negative seed.
    """
    try:
        episodes = check_count(episodes, "episodes")
        seed = check_count(seed, "seed", low=0)
        policy_runs = run_episodes(env, policy, episodes, seed)
    finally:
        env.close()
    single_thread()
    mode = env_kwargs.get("action_mode", "residual")
    hqp_mode = mode if mode in _HQP_MODES else "residual"
    reference_kwargs = {**env_kwargs, "action_mode": hqp_mode}
    if mode not in _HQP_MODES:
        reference_kwargs.pop("action_scale", None)  # a residual's scale, not the policy's
    hqp_env = make_env(env_id, **reference_kwargs)
    hqp_runs = run_episodes(hqp_env, zero_policy(hqp_env), episodes, seed)
    oracle_runs = run_episodes(hqp_env, RadiusOracle(hqp_env), episodes, seed)
    hqp_env.close()
    return Evaluation(
        env_id=env_id,
        env_kwargs=dict(env_kwargs),
        hqp_action_mode=hqp_mode,
        seed=seed,
        policy=summarise(policy_runs),
        hqp=summarise(hqp_runs),
        oracle=summarise(oracle_runs),
        policy_episodes=policy_runs,
        hqp_episodes=hqp_runs,
        oracle_episodes=oracle_runs,
    )


def _cell(value: float | None, digits: int) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def evaluation_table(evaluation: Evaluation) -> str:
    """The Markdown table of an evaluation, one row per policy."""
    mode = evaluation.env_kwargs.get("action_mode", "residual")
    rows = [
        (f"PPO ({mode}, deterministic)", evaluation.policy),
        (f"HQP alone (a = 0, {evaluation.hqp_action_mode})", evaluation.hqp),
        ("radius oracle (u_hqp / ratio)", evaluation.oracle),
    ]
    lines = [
        "| policy | episodes | success rate | mean time to goal [s] | mean pin force [N] "
        "| p95 pin force [N] | max pin force [N] | collision episodes | cost sum "
        "| mean return |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name, metrics in rows:
        lines.append(
            f"| {name} | {metrics.episodes} | {metrics.success_rate:.2f} "
            f"| {_cell(metrics.mean_time_to_goal, 2)} | {metrics.mean_pin_force:.1f} "
            f"| {metrics.p95_pin_force:.1f} | {metrics.max_pin_force:.1f} "
            f"| {metrics.collision_episodes} | {metrics.cost_sum:.0f} "
            f"| {metrics.mean_return:.2f} |"
        )
    return "\n".join(lines) + "\n"


def write_evaluation(evaluation: Evaluation, path: Path) -> None:
    """Write the evaluation as JSON to ``path`` and its table to ``path`` with ``.md``."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(asdict(evaluation), indent=2) + "\n")
    path.with_suffix(".md").write_text(evaluation_table(evaluation))


def build_parser() -> argparse.ArgumentParser:
    """The command-line interface of the module docstring."""
    parser = argparse.ArgumentParser(
        prog="python -m agents.evaluate_policy",
        description="Evaluate a trained policy against the HQP alone and the radius oracle.",
    )
    parser.add_argument(
        "--model",
        required=True,
        type=Path,
        help="a model.zip of train_ppo or train_shared, or a checkpoint folder of train_rllib",
    )
    parser.add_argument("--episodes", type=int, default=10, help="episodes per policy")
    parser.add_argument(
        "--seed", type=int, default=TEST_SEED, help="seed of the first episode (test seeds)"
    )
    add_env_kwarg_option(
        parser, "change an env keyword of the training run (YAML value); repeatable"
    )
    parser.add_argument(
        "--out", type=Path, help="JSON output (default: evaluation.json beside the model)"
    )
    return parser


def _evaluate_rllib(
    checkpoint: Path, changes: dict[str, Any], episodes: int, seed: int
) -> Evaluation:
    """An RLlib checkpoint's shared policy (the RLModule's deterministic action) evaluated.

    Raises:
        ModuleNotFoundError: without ray (``make rllib`` installs it in its own venv).
        FileNotFoundError, ValueError: for a folder that is not an RLlib checkpoint of
            :mod:`agents.train_rllib`.
    """
    try:
        from agents.rllib_policy import load_rllib_policy
    except ModuleNotFoundError as error:
        raise ValueError(
            f"{checkpoint} is a folder: an RLlib checkpoint needs ray ({error}); install it "
            "with `make rllib` and run .venv-rllib/bin/python -m agents.evaluate_policy"
        ) from None
    policy = load_rllib_policy(checkpoint)
    env_kwargs = {**policy.env_kwargs, **changes}
    env = policy_env(policy.env_id, env_kwargs, "rllib")
    return evaluate_actor(shared_actor(policy.act), env, policy.env_id, env_kwargs, episodes, seed)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command; return its exit code (2, with a message, for bad input)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        changes = parse_env_kwargs(args.env_kwarg)
        if args.model.is_dir():
            evaluation = _evaluate_rllib(args.model, changes, args.episodes, args.seed)
        else:
            config = load_run_config(args.model)
            model = PPO.load(args.model, device="cpu")
            evaluation = evaluate_policy(
                model,
                config.env_id,
                {**config.environment_kwargs, **changes},
                args.episodes,
                args.seed,
                normalization=statistics_path(args.model),
                agent=config.agent,
            )
    except (ValueError, FileNotFoundError, gym.error.Error) as error:
        parser.error(str(error))
    out = args.out or args.model.parent / "evaluation.json"  # beside an RLlib checkpoint too
    write_evaluation(evaluation, out)
    print(evaluation_table(evaluation), end="")
    print(f"written: {out} and {out.with_suffix('.md')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
