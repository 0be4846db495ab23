"""The numbers Koung et al. (RA-L 2021) report, to set beside ours (docs/method.md §7).

The paper gives most results as plots; these are the values its text states. ``None`` where
it states nothing for a metric.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["PAPER_RESULTS", "PAPER_SET", "PaperResult", "paper_summary"]


@dataclass(frozen=True)
class PaperResult:
    """What the paper reports for one of its runs.

    Attributes:
        figure: where it shows the run.
        max_interdistance_error_s2_m: bound on |d - d*| during navigation [m].
        s1_duration_s: when S2 starts [s].
        final_heading_error_deg: bound on the heading error at the goal [deg].
        time_to_first_goal_s: when the first goal is reached [s].
        note: what the paper says in words.
    """

    figure: str
    max_interdistance_error_s2_m: float | None = None
    s1_duration_s: float | None = None
    final_heading_error_deg: float | None = None
    time_to_first_goal_s: float | None = None
    note: str = ""


PAPER_RESULTS: dict[tuple[str, str], PaperResult] = {
    ("sim1", "hqp"): PaperResult(
        "Fig. 6a-b", note="(0, 0) to (5, 3) m; inter-distances well maintained"
    ),
    ("sim1", "leader_follower"): PaperResult(
        "Fig. 6c-d", note="followers react only to the leader; inter-distances not kept"
    ),
    ("sim2", "hqp"): PaperResult(
        "Fig. 7",
        max_interdistance_error_s2_m=0.018,
        s1_duration_s=30.0,
        final_heading_error_deg=5.0,
        note="6 robots, pentagon, 3 obstacles, goal heading -90°",
    ),
    ("experiment", "hqp"): PaperResult(
        "Figs. 11-12",
        max_interdistance_error_s2_m=0.06,
        time_to_first_goal_s=80.0,
        note="4 Huskies, 20 kg, 0.034 m localisation error; goal and back",
    ),
}
"""The paper's runs, by (scenario name, controller name)."""

PAPER_SET = tuple(PAPER_RESULTS)
"""The runs the paper shows, in its order: the evaluation's default set."""


def paper_summary(result: PaperResult) -> str:
    """One line of the paper's numbers, for a table cell."""
    parts = [result.figure]
    if result.max_interdistance_error_s2_m is not None:
        parts.append(f"max e_d ±{result.max_interdistance_error_s2_m:g} m")
    if result.s1_duration_s is not None:
        parts.append(f"S2 from ~{result.s1_duration_s:g} s")
    if result.final_heading_error_deg is not None:
        parts.append(f"heading < {result.final_heading_error_deg:g}°")
    if result.time_to_first_goal_s is not None:
        parts.append(f"goal at ~{result.time_to_first_goal_s:g} s")
    if result.note:
        parts.append(result.note)
    return "; ".join(parts)
