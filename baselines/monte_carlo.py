"""Monte Carlo evaluation: every controller over N seeded random scenarios.

Scenario k is :func:`hqp_env.scenarios.random_scenario` (``seed_start + k``), the same for
every controller. Per controller the report gives, for each metric of :data:`MC_METRICS`, the
mean over the runs where it exists (``time_to_goal_s`` over the successful runs only) and its
95 % bootstrap confidence interval from :func:`scipy.stats.bootstrap` (BCa, seeded; the
percentile method when BCa is undefined). Samples of one value, or of identical values, get
the value itself as their interval.

The runs (scenario x controller) go serially in this process by default, or, through
:func:`baselines.parallel.run_all`, in ``workers`` local processes or as Ray tasks at
``ray_address``. The report is the same in every case, key for key and bit for bit, except
each run's wall-clock ``median_control_step_us``.
"""

from __future__ import annotations

import json
import math
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from scipy.stats import bootstrap
from tqdm import tqdm

from baselines.parallel import run_all
from baselines.runs import RunSpec
from hqp_env.scenarios import Scenario, random_scenario
from hqp_env.world.specs import check_count

__all__ = [
    "MC_METRICS",
    "bootstrap_interval",
    "monte_carlo",
    "monte_carlo_table",
    "write_monte_carlo",
]

MC_METRICS = (
    ("success_rate", "reached_goal"),
    ("time_to_goal_s", "time_to_goal_s"),
    ("rms_interdistance_error_s2_m", "rms_interdistance_error_s2_m"),
    ("max_interdistance_error_s2_m", "max_interdistance_error_s2_m"),
    ("final_heading_error_deg", "final_heading_error_deg"),
    ("min_clearance_m", "min_clearance_m"),
    ("collisions", "collisions"),
    ("max_pin_force_N", "max_pin_force_N"),
    ("max_slip_mps", "max_slip_mps"),
    ("max_wheel_slip_mps", "max_wheel_slip_mps"),
    ("min_goal_distance_m", "min_goal_distance_m"),
    ("solver_failures", "solver_failures"),
)
"""(name in the report, key of the run metrics) pairs."""

CONFIDENCE = 0.95
BOOTSTRAP_RESAMPLES = 2000


def bootstrap_interval(values: Sequence[float], seed: int = 0) -> dict[str, Any]:
    """Mean and 95 % bootstrap confidence interval of the mean of ``values``.

    Returns:
        ``{"mean", "low", "high", "count"}``; the bounds are ``None`` for an empty sample.
    """
    data = np.asarray(values, dtype=float)
    if data.size == 0:
        return {"mean": None, "low": None, "high": None, "count": 0}
    mean = float(data.mean())
    if data.size == 1 or np.ptp(data) == 0.0:
        return {"mean": mean, "low": mean, "high": mean, "count": int(data.size)}
    low = high = math.nan
    for method in ("BCa", "percentile"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            interval = bootstrap(
                (data,),
                np.mean,
                confidence_level=CONFIDENCE,
                n_resamples=BOOTSTRAP_RESAMPLES,
                method=method,
                rng=np.random.default_rng(seed),
            ).confidence_interval
        low, high = float(interval.low), float(interval.high)
        if math.isfinite(low) and math.isfinite(high):
            break
    return {"mean": mean, "low": low, "high": high, "count": int(data.size)}


def _samples(runs: list[dict[str, Any]], key: str) -> list[float]:
    if key == "time_to_goal_s":
        return [run[key] for run in runs if run["reached_goal"] and run[key] is not None]
    return [float(run[key]) for run in runs if run[key] is not None]


def monte_carlo(
    controllers: Sequence[str],
    count: int,
    *,
    seed_start: int = 0,
    time_limit: float | None = None,
    progress: bool = True,
    workers: int | None = None,
    ray_address: str | None = None,
) -> dict[str, Any]:
    """Run every controller on ``count`` random scenarios and summarise.

    Args:
        controllers: controller names (:data:`~baselines.registry.CONTROLLER_NAMES`).
        count: number of random scenarios, >= 1.
        seed_start: seed of the first scenario.
        time_limit: if given, every scenario's time limit [s] (a short horizon for tests).
        progress: show a tqdm progress bar.
        workers: run in this many local processes; ``None`` or 1: serially in this process.
        ray_address: run as Ray tasks at this address (``"auto"``, ``"HOST:6379"``, or
            ``"local"`` for a new Ray on this machine; :mod:`baselines.parallel`); not with
            ``workers``.

    Returns:
        ``{"seeds", "controllers": {name: {"runs": [metrics...], "summary": {metric: ci}}}}``.

    Raises:
        ValueError: for a count below 1, an unknown controller, or a bad backend
            (:func:`~baselines.parallel.check_backend`).
        ConnectionError: when no Ray cluster answers at ``ray_address``.
    """
    check_count(count, "the Monte Carlo count")
    seeds = list(range(seed_start, seed_start + count))
    specs = [RunSpec(_scenario(seed, time_limit), name) for seed in seeds for name in controllers]
    with tqdm(total=len(specs), desc="monte carlo", disable=not progress) as bar:

        def finished(spec: RunSpec) -> None:
            bar.set_postfix_str(f"seed {spec.scenario.seed} {spec.controller}")
            bar.update()

        metrics = run_all(specs, workers=workers, ray_address=ray_address, on_done=finished)
    runs: dict[str, list[dict[str, Any]]] = {name: [] for name in controllers}
    for spec, values in zip(specs, metrics, strict=True):
        runs[spec.controller].append({"seed": spec.scenario.seed, **values})
    report: dict[str, Any] = {"seeds": seeds, "confidence": CONFIDENCE, "controllers": {}}
    for name, results in runs.items():
        summary = {
            label: bootstrap_interval(_samples(results, key), seed=seed_start)
            for label, key in MC_METRICS
        }
        report["controllers"][name] = {"runs": results, "summary": summary}
    return report


def _scenario(seed: int, time_limit: float | None) -> Scenario:
    """Random scenario ``seed``, with its time limit [s] replaced if one is given."""
    scenario = random_scenario(seed)
    return scenario if time_limit is None else scenario.with_changes(time_limit=time_limit)


def _cell(interval: dict[str, Any]) -> str:
    if interval["mean"] is None:
        return "-"
    return f"{interval['mean']:.3g} [{interval['low']:.3g}, {interval['high']:.3g}]"


def monte_carlo_table(report: dict[str, Any]) -> str:
    """Markdown table: one row per controller, mean [95 % CI] per metric."""
    header = ["controller", *(label for label, _ in MC_METRICS)]
    lines = [
        f"Monte Carlo over {len(report['seeds'])} random scenarios (seeds {report['seeds'][0]}"
        f"..{report['seeds'][-1]}); mean [{report['confidence']:.0%} bootstrap CI]",
        "",
        "| " + " | ".join(header) + " |",
        "|" + "---|" * len(header),
    ]
    for name, entry in report["controllers"].items():
        cells = [_cell(entry["summary"][label]) for label, _ in MC_METRICS]
        lines.append("| " + " | ".join([name, *cells]) + " |")
    return "\n".join(lines) + "\n"


def write_monte_carlo(report: dict[str, Any], out_dir: Path) -> tuple[Path, Path]:
    """Write ``monte_carlo.json`` and ``monte_carlo.md`` to ``out_dir``; return their paths."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    json_path, table_path = out_dir / "monte_carlo.json", out_dir / "monte_carlo.md"
    json_path.write_text(json.dumps(report, indent=2) + "\n", encoding="utf-8")
    table_path.write_text(monte_carlo_table(report), encoding="utf-8")
    return json_path, table_path
