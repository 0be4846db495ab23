"""Does the residual help? A trained policy against the HQP alone, on the same episodes.

Usage::

    python -m agents.evaluate_policy --model runs/ppo/model.zip
    python -m agents.evaluate_policy --model runs/ppo/model.zip --episodes 20 --seed 1000 \
        --env-kwarg disturbances=disturbed

The environment is the one the model was trained on (the ``config.json`` beside the model),
with the ``--env-kwarg`` changes. :func:`evaluate_policy` runs the policy (deterministic:
the Gaussian's mean) and the HQP alone (a = 0 in ``residual`` mode, or in
``safe_residual`` mode if the model was trained in it: both send the HQP's command bit for
bit) on episodes from seeds ``seed``, ``seed + 1``, ... Per policy: success rate, mean
return, mean time to goal, mean and max formation error, max pin force and the safety cost
summed over the episodes (contact and formation-breach periods). The result goes to
``--out`` (default ``evaluation.json`` beside the model) and ``.md`` beside it, and the
table is printed. Exit code 2, with a message, for bad input.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3 import PPO
from stable_baselines3.common.base_class import BaseAlgorithm

from agents.config import load_run_config, parse_env_kwargs
from agents.envs import make_env, single_thread
from agents.episodes import EpisodeStats, PolicyMetrics, run_episodes, summarise
from hqp_env.world.specs import check_count

__all__ = [
    "Evaluation",
    "build_parser",
    "evaluate_policy",
    "evaluation_table",
    "main",
    "write_evaluation",
]

_HQP_MODES = ("residual", "safe_residual")


@dataclass(frozen=True)
class Evaluation:
    """A policy and the HQP alone on the same seeded episodes.

    Attributes:
        env_id: the environment id.
        env_kwargs: the policy's environment keywords.
        hqp_action_mode: the action mode the HQP alone ran in (with a = 0).
        seed: seed of the first episode.
        policy: the trained policy's figures.
        hqp: the HQP's figures.
        policy_episodes: the policy's episodes.
        hqp_episodes: the HQP's episodes.
    """

    env_id: str
    env_kwargs: dict[str, Any]
    hqp_action_mode: str
    seed: int
    policy: PolicyMetrics
    hqp: PolicyMetrics
    policy_episodes: list[EpisodeStats]
    hqp_episodes: list[EpisodeStats]


def evaluate_policy(
    model: BaseAlgorithm,
    env_id: str,
    env_kwargs: dict[str, Any],
    episodes: int = 10,
    seed: int = 1000,
) -> Evaluation:
    """Run ``model`` (deterministic) and the HQP alone on the same seeded episodes.

    Args:
        model: a trained SB3 model of the env's spaces.
        env_id: the environment id the model acts in.
        env_kwargs: its keywords (as for ``gym.make``).
        episodes: episode count per policy (>= 1).
        seed: episode k starts from ``reset(seed=seed + k)``.

    Raises:
        ValueError: for fewer than one episode, a negative seed, or spaces that do not
            match the model's.
    """
    episodes = check_count(episodes, "episodes")
    seed = check_count(seed, "seed", low=0)
    single_thread()
    mode = env_kwargs.get("action_mode", "residual")
    hqp_mode = mode if mode in _HQP_MODES else "residual"
    policy_env = make_env(env_id, **env_kwargs)
    hqp_env = make_env(env_id, **{**env_kwargs, "action_mode": hqp_mode})
    for kind in ("observation_space", "action_space"):
        if getattr(policy_env, kind) != getattr(model, kind):
            policy_env.close()
            hqp_env.close()
            raise ValueError(
                f"the env's {kind} {getattr(policy_env, kind)} is not the model's "
                f"{getattr(model, kind)}; evaluate with the robot count and obstacle_slots "
                "the model was trained with"
            )
    zero = np.zeros(hqp_env.action_space.shape, dtype=hqp_env.action_space.dtype)

    def act(observation: np.ndarray) -> np.ndarray:
        return model.predict(observation, deterministic=True)[0]

    policy_runs = run_episodes(policy_env, act, episodes, seed)
    hqp_runs = run_episodes(hqp_env, lambda _: zero, episodes, seed)
    policy_env.close()
    hqp_env.close()
    return Evaluation(
        env_id=env_id,
        env_kwargs=dict(env_kwargs),
        hqp_action_mode=hqp_mode,
        seed=seed,
        policy=summarise(policy_runs),
        hqp=summarise(hqp_runs),
        policy_episodes=policy_runs,
        hqp_episodes=hqp_runs,
    )


def _cell(value: float | None, digits: int) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def evaluation_table(evaluation: Evaluation) -> str:
    """The Markdown table of an evaluation, one row per policy."""
    mode = evaluation.env_kwargs.get("action_mode", "residual")
    rows = [
        (f"PPO ({mode}, deterministic)", evaluation.policy),
        (f"HQP alone (a = 0, {evaluation.hqp_action_mode})", evaluation.hqp),
    ]
    lines = [
        "| policy | episodes | success rate | mean return | mean time to goal [s] "
        "| mean ‖d - d*‖ [m] | max ‖d - d*‖ [m] | max pin force [N] | cost sum |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name, metrics in rows:
        lines.append(
            f"| {name} | {metrics.episodes} | {metrics.success_rate:.2f} "
            f"| {metrics.mean_return:.3f} | {_cell(metrics.mean_time_to_goal, 2)} "
            f"| {metrics.mean_formation_error:.4f} | {metrics.max_formation_error:.4f} "
            f"| {metrics.max_pin_force:.1f} | {metrics.cost_sum:.0f} |"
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
        description="Evaluate a trained residual policy against the HQP alone.",
    )
    parser.add_argument("--model", required=True, type=Path, help="a model.zip of train_ppo")
    parser.add_argument("--episodes", type=int, default=10, help="episodes per policy")
    parser.add_argument("--seed", type=int, default=1000, help="seed of the first episode")
    parser.add_argument(
        "--env-kwarg",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="change an env keyword of the training run (YAML value); repeatable",
    )
    parser.add_argument(
        "--out", type=Path, help="JSON output (default: evaluation.json beside the model)"
    )
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command; return its exit code (2, with a message, for bad input)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        config = load_run_config(args.model)
        env_kwargs = {**config.environment_kwargs, **parse_env_kwargs(args.env_kwarg)}
        model = PPO.load(args.model, device="cpu")
        evaluation = evaluate_policy(model, config.env_id, env_kwargs, args.episodes, args.seed)
    except (ValueError, FileNotFoundError, gym.error.Error) as error:
        parser.error(str(error))
    out = args.out or args.model.parent / "evaluation.json"
    write_evaluation(evaluation, out)
    print(evaluation_table(evaluation), end="")
    print(f"written: {out} and {out.with_suffix('.md')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
