"""Markdown tables of evaluation runs, beside the paper's numbers, and the issue's targets."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from baselines.paper import PAPER_RESULTS, paper_summary
from baselines.runs import RunResult

__all__ = ["markdown_summary", "run_table", "target_table"]

_COLUMNS = (
    "run",
    "reached",
    "goal times [s]",
    "S1 [s]",
    "max \\|e_d\\| S2 [m]",
    "RMS e_d S2 [m]",
    "final heading [deg]",
    "min clearance [m]",
    "collisions",
    "max pin force [N]",
    "max lateral slip [m/s]",
    "max wheel slip [m/s]",
    "solver failures",
    "median step [us]",
    "paper reports",
)


def _format(value: Any, digits: int = 3) -> str:
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return f"{value:.{digits}g}" if abs(value) < 1e4 else f"{value:.0f}"
    if isinstance(value, (list, tuple)):
        return ", ".join(_format(item, digits) for item in value)
    return str(value)


def _table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


def run_table(results: Sequence[RunResult]) -> str:
    """One row per run with its main metrics and what the paper reports for it."""
    rows = []
    for result in results:
        m = result.metrics
        paper = PAPER_RESULTS.get((result.spec.scenario.name, result.spec.controller))
        rows.append(
            [
                result.spec.name,
                _format(m["reached_goal"]),
                _format(m["goal_times_s"], 4),
                _format(m["s1_duration_s"]),
                _format(m["max_interdistance_error_s2_m"], 2),
                _format(m["rms_interdistance_error_s2_m"], 2),
                _format(m["final_heading_error_deg"], 2),
                _format(m["min_clearance_m"]),
                _format(m["collisions"]),
                _format(m["max_pin_force_N"]),
                _format(m["max_slip_mps"], 2),
                _format(m["max_wheel_slip_mps"], 2),
                _format(m["solver_failures"]),
                _format(m["median_control_step_us"]),
                "-" if paper is None else paper_summary(paper),
            ]
        )
    return _table(_COLUMNS, rows)


def _metric(results: Sequence[RunResult], scenario: str, controller: str, key: str) -> Any:
    for result in results:
        spec = result.spec
        if (spec.scenario.name, spec.controller, spec.planner) == (scenario, controller, False):
            return result.metrics[key]
    return None


def _verdict(ok: bool | None) -> str:
    return "-" if ok is None else ("met" if ok else "**missed**")


def _ratio(results: Sequence[RunResult], key: str) -> float | None:
    ours = _metric(results, "sim1", "hqp", key)
    theirs = _metric(results, "sim1", "leader_follower", key)
    if ours is None or theirs is None:
        return None
    return float("inf") if ours == 0 else theirs / ours


def target_table(results: Sequence[RunResult]) -> str:
    """The issue's targets that the runs allow to check, with the measured values."""
    rows = []
    sim2_error = _metric(results, "sim2", "hqp", "max_interdistance_error_s2_m")
    if sim2_error is not None:
        rows.append(
            [
                "Sim II: max \\|e_d\\| in S2 <= 0.018 m (aim 0.005 m)",
                f"{sim2_error:.4f} m",
                _verdict(sim2_error <= 0.018) + ("" if sim2_error <= 0.005 else " (aim missed)"),
            ]
        )
    sim2_settled = _metric(results, "sim2", "hqp", "max_interdistance_error_s2_after_1s_m")
    if sim2_settled is not None:
        rows.append(
            [
                "Sim II: the same from 1 s after mounting on (aim 0.005 m)",
                f"{sim2_settled:.5f} m",
                _verdict(sim2_settled <= 0.005),
            ]
        )
    sim2_reached = _metric(results, "sim2", "hqp", "reached_goal")
    sim2_heading = _metric(results, "sim2", "hqp", "final_heading_error_deg")
    if sim2_heading is not None:
        rows.append(
            [
                "Sim II: heading error at the goal < 1°",
                f"{sim2_heading:.3f}°",
                _verdict(bool(sim2_reached) and sim2_heading < 1.0),
            ]
        )
    experiment_error = _metric(results, "experiment", "hqp", "max_interdistance_error_s2_m")
    if experiment_error is not None:
        rows.append(
            [
                "Experiment: max \\|e_d\\| in S2 <= 0.06 m",
                f"{experiment_error:.4f} m",
                _verdict(experiment_error <= 0.06),
            ]
        )
    experiment_goals = _metric(results, "experiment", "hqp", "goal_times_s")
    if experiment_goals is not None:
        rows.append(
            [
                "Experiment: goal reached and back",
                _format(experiment_goals, 4) + " s",
                _verdict(all(t is not None for t in experiment_goals)),
            ]
        )
    for key, words in (
        ("max_interdistance_error_s2_m", "max inter-distance error"),
        ("max_pin_force_N", "max pin force"),
        ("max_pin_force_after_1s_N", "max pin force 1 s after mounting on"),
    ):
        ratio = _ratio(results, key)
        if ratio is not None:
            rows.append(
                [
                    f"Sim I: leader-follower / HQP {words} >= 10",
                    f"{ratio:.3g}x",
                    _verdict(ratio >= 10.0),
                ]
            )
    return _table(("target", "measured", "verdict"), rows) if rows else ""


def markdown_summary(results: Sequence[RunResult]) -> str:
    """The run table and, when the runs allow, the target table, as one Markdown document."""
    parts = ["## Runs", "", run_table(results), ""]
    targets = target_table(results)
    if targets:
        parts += ["## Targets", "", targets, ""]
    return "\n".join(parts)
