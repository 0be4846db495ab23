"""The study's aggregates across seeds (rliable) and its learning curves.

Scores are per training run: the policy's mean pin force on the test episodes divided by
the HQP's on the same episodes (lower is better; the radius oracle's ratio is the headroom).
rliable's interquartile mean (IQM: the mean of the middle 50 % of the runs) and its 95 %
stratified-bootstrap interval summarise each method; the median over seeds and every
seed's own figures are in the JSON too. The learning curves plot, against env steps, the
IQM over seeds of the validation episodes' mean pin force (the EvalCallback's, recorded in
``evaluations.npz``), with a 95 % bootstrap band, beside the HQP's and the oracle's values
on the same validation episodes.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["aggregate", "write_report"]

_REPS = 20_000
_METHOD_NAMES = {
    "residual": "residual PPO",
    "gain_residual": "gain-residual PPO",
    "gain_residual_1m": "gain-residual PPO, 1M steps",
    "gain_residual_pin3": "gain-residual PPO, pin weight 3, 500k steps",
    "safe_residual": "safe-residual PPO",
    "direct": "plain PPO (direct)",
    "shared": "shared-policy PPO (SB3)",
    "shared_gain": "shared-policy gain-residual PPO (SB3)",
    "rllib": "shared-policy PPO (RLlib)",
}


def _estimates(score_dict: dict, function: Any, reps: int) -> tuple[dict, dict]:
    """The seeded ``rliable.library.get_interval_estimates``.

    rliable 1.2 hands ``random_state`` to arch's bootstrap, which warns that the keyword is
    deprecated; the warning is about rliable's call, not ours, and is silenced here only.
    """
    from rliable import library

    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", "random_state is deprecated", FutureWarning)
        return library.get_interval_estimates(
            score_dict, function, reps=reps, random_state=np.random.RandomState(0)
        )


def _interval(scores: np.ndarray, statistic: str = "iqm") -> tuple[float, float, float]:
    """The rliable point estimate and 95 % stratified-bootstrap interval of (runs,) scores."""
    from rliable import metrics

    function = metrics.aggregate_iqm if statistic == "iqm" else metrics.aggregate_median
    points, intervals = _estimates(
        {"method": scores.reshape(-1, 1)}, lambda x: np.array([function(x)]), _REPS
    )
    low, high = intervals["method"][:, 0]
    return float(points["method"][0]), float(low), float(high)


def _runs(task_folder: Path, method: str) -> list[dict[str, Any]]:
    summaries = sorted((task_folder / method).glob("seed*/summary.json"))
    return [json.loads(path.read_text()) for path in summaries]


def aggregate(results: Path) -> dict[str, Any]:
    """Every task's references and methods, with their IQM, median and per-seed figures."""
    report: dict[str, Any] = {}
    for references_path in sorted(results.glob("*/references.json")):
        task_folder = references_path.parent
        references = json.loads(references_path.read_text())
        hqp, oracle = references["hqp"]["metrics"], references["oracle"]["metrics"]
        task: dict[str, Any] = {
            "env_id": references["env_id"],
            "episodes": references["episodes"],
            "test_seed": references["seed"],
            "hqp": hqp,
            "oracle": {
                **oracle,
                "pin_force_ratio": oracle["mean_pin_force"] / hqp["mean_pin_force"],
            },
            "methods": {},
        }
        for method in _METHOD_NAMES:
            runs = _runs(task_folder, method)
            if not runs:
                continue
            ratios = (
                np.array([r["metrics"]["mean_pin_force"] for r in runs]) / hqp["mean_pin_force"]
            )
            iqm = _interval(ratios, "iqm")
            times = [r["metrics"]["mean_time_to_goal"] for r in runs]
            task["methods"][method] = {
                "seeds": [r["seed"] for r in runs],
                "timesteps": runs[0]["timesteps"],
                "privileged": any(r["privileged"] for r in runs),
                "pin_force_ratio": {
                    "iqm": iqm[0],
                    "ci95": [iqm[1], iqm[2]],
                    "median": float(np.median(ratios)),
                    "per_seed": ratios.tolist(),
                },
                "per_seed": [r["metrics"] for r in runs],
                "checks": {
                    "success_at_least_hqp": all(
                        r["metrics"]["success_rate"] >= hqp["success_rate"] for r in runs
                    ),
                    "cost_at_most_hqp": all(
                        r["metrics"]["cost_sum"] <= hqp["cost_sum"] for r in runs
                    ),
                    "time_within_5_percent": all(
                        t is not None
                        and hqp["mean_time_to_goal"] is not None
                        and t <= 1.05 * hqp["mean_time_to_goal"]
                        for t in times
                    ),
                },
            }
        report[task_folder.name] = task
    return report


def _mean(values: list[float | None]) -> str:
    present = [v for v in values if v is not None]
    return f"{np.mean(present):.2f}" if present else "-"


def summary_table(report: dict[str, Any]) -> str:
    """The Markdown table of the report: per task, the HQP, the oracle and each method."""
    lines = [
        "| task | method | seeds | mean pin force / HQP: IQM [95 % CI] | median | success "
        "| time to goal [s] | mean pin force [N] | p95 pin force [N] | max pin force [N] "
        "| cost sum |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for task_name, task in report.items():
        for name, metrics, ratio in (
            ("HQP alone", task["hqp"], "1"),
            ("radius oracle", task["oracle"], f"{task['oracle']['pin_force_ratio']:.2f}"),
        ):
            lines.append(
                f"| {task_name} | {name} | - | {ratio} | {ratio} | {metrics['success_rate']:.2f} "
                f"| {_mean([metrics['mean_time_to_goal']])} | {metrics['mean_pin_force']:.1f} "
                f"| {metrics['p95_pin_force']:.1f} | {metrics['max_pin_force']:.0f} "
                f"| {metrics['cost_sum']:.0f} |"
            )
        for method, entry in task["methods"].items():
            seeds = entry["per_seed"]
            ratio = entry["pin_force_ratio"]
            lines.append(
                f"| {task_name} | {_METHOD_NAMES[method]} | {len(seeds)} "
                f"| {ratio['iqm']:.2f} [{ratio['ci95'][0]:.2f}, {ratio['ci95'][1]:.2f}] "
                f"| {ratio['median']:.2f} "
                f"| {min(s['success_rate'] for s in seeds):.2f} to "
                f"{max(s['success_rate'] for s in seeds):.2f} "
                f"| {_mean([s['mean_time_to_goal'] for s in seeds])} "
                f"| {np.mean([s['mean_pin_force'] for s in seeds]):.1f} "
                f"| {np.mean([s['p95_pin_force'] for s in seeds]):.1f} "
                f"| {max(s['max_pin_force'] for s in seeds):.0f} "
                f"| {max(s['cost_sum'] for s in seeds):.0f} |"
            )
    return "\n".join(lines) + "\n"


def _validation_references(env_id: str, episodes: int, seed: int) -> dict[str, float]:
    """The HQP's and the oracle's mean pin force on the EvalCallback's validation episodes.

    They replay the callback's episodes: ``reset(seed=seed)`` once, then plain resets.
    """
    from agents.envs import make_env
    from baselines.oracle import RadiusOracle

    values = {}
    for name in ("hqp", "oracle"):
        env = make_env(env_id)
        policy = RadiusOracle(env) if name == "oracle" else None
        forces = []
        for episode in range(episodes):
            observation, _ = env.reset(seed=seed if episode == 0 else None)
            mounted: list[float] = []
            while True:
                action = policy(observation) if policy else np.zeros(env.action_space.shape)
                observation, _, terminated, truncated, info = env.step(action)
                if info["payload_mounted"]:
                    mounted.append(info["mean_pin_force"])
                if terminated or truncated:
                    break
            forces.append(np.mean(mounted))
        env.close()
        values[name] = float(np.mean(forces))
    return values


def plot_curves(results: Path, task_name: str, env_id: str, path: Path) -> None:
    """The learning curves of every method of a task (module doc) as a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from rliable import metrics

    from agents.config import VALIDATION_SEED

    figure, axis = plt.subplots(figsize=(7, 4.5))
    episodes = None
    for method, label in _METHOD_NAMES.items():
        files = sorted((results / task_name / method).glob("seed*/evaluations.npz"))
        curves = [np.load(file) for file in files]
        if not curves:
            continue
        length = min(len(curve["timesteps"]) for curve in curves)
        steps = curves[0]["timesteps"][:length]
        forces = np.array([curve["pin_forces"][:length].mean(axis=1) for curve in curves])
        episodes = curves[0]["pin_forces"].shape[1]
        points, intervals = _estimates(
            {method: forces[:, None, :]},
            lambda x: np.array([metrics.aggregate_iqm(x[..., t]) for t in range(x.shape[-1])]),
            2_000,
        )
        line = axis.plot(steps, points[method], label=f"{label} (IQM, {len(curves)} seeds)")[0]
        axis.fill_between(steps, *intervals[method], color=line.get_color(), alpha=0.2)
    if episodes is not None:
        references = _validation_references(env_id, episodes, VALIDATION_SEED)
        axis.axhline(references["hqp"], color="black", linestyle="--", label="HQP alone")
        axis.axhline(references["oracle"], color="grey", linestyle=":", label="radius oracle")
    axis.set_xlabel("team steps (control periods)")
    axis.set_ylabel("mean pin force on validation episodes [N]")
    axis.set_title(f"{task_name}: learning curves (95 % bootstrap band)")
    axis.legend(fontsize="small")
    axis.grid(alpha=0.3)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)


def write_report(results: Path, figures: Path) -> dict[str, Any]:
    """Write ``summary.json`` / ``summary.md`` in ``results`` and the curves in ``figures``."""
    report = aggregate(results)
    (results / "summary.json").write_text(json.dumps(report, indent=2) + "\n")
    (results / "summary.md").write_text(summary_table(report))
    for task_name, task in report.items():
        if task["methods"]:
            plot_curves(results, task_name, task["env_id"], figures / f"curves_{task_name}.png")
    print(summary_table(report), end="")
    return report
