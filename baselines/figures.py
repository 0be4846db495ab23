"""Figures of a run in the manner of the paper's Figs. 6, 7 and 11 (PNG, matplotlib Agg).

- ``trajectories.png``: obstacles, every robot's centre path, the robots' bodies and the
  payload plate at the start, at the mounting, at every goal and at the end, and the goals;
- ``interdistance_errors.png``: d_k - d*_k of every edge over time, S1 shaded (Figs. 6b, 7a-b,
  11a, 11c);
- ``heading_error.png``: wrap(ψ - ψ_t) over time (Figs. 7c, 11d);
- ``pin_forces.png``: each robot's pin force over time.

Figures are drawn with ``matplotlib.figure.Figure`` and saved by its Agg canvas: no pyplot
state, no display needed.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.patches import Circle as CirclePatch
from matplotlib.patches import Polygon as PolygonPatch

from baselines.clearance import plate_half_extents
from hqp_env.scenarios import Scenario
from hqp_env.scenarios.geometry import footprint
from hqp_env.sim.mission import MissionLog
from hqp_env.world.obstacles import Box, Circle, Compound, Obstacle, Polygon
from hqp_env.world.robots import RobotSpec

__all__ = ["FIGURE_NAMES", "save_figures"]

FIGURE_NAMES = (
    "trajectories.png",
    "interdistance_errors.png",
    "heading_error.png",
    "pin_forces.png",
)
"""Files :func:`save_figures` writes."""

_DPI = 110


def _draw_obstacle(axes: Axes, obstacle: Obstacle) -> None:
    style = {"facecolor": "0.6", "edgecolor": "0.25", "zorder": 1}
    if isinstance(obstacle, Compound):
        for part in obstacle.parts:
            _draw_obstacle(axes, part)
    elif isinstance(obstacle, Circle):
        axes.add_patch(CirclePatch(obstacle.center, obstacle.radius, **style))
    elif isinstance(obstacle, Box):
        axes.add_patch(PolygonPatch(obstacle.vertices(), closed=True, **style))
    elif isinstance(obstacle, Polygon):
        axes.add_patch(PolygonPatch(np.asarray(obstacle.vertices), closed=True, **style))


def _snapshot_rows(log: MissionLog) -> list[int]:
    """Rows to draw the team at: start, mounting, every goal reached, end."""
    rows = {0, log.times.shape[0] - 1}
    for moment in (log.mount_time, *log.goal_times):
        if np.isfinite(moment):
            rows.add(int(np.clip(np.searchsorted(log.times, moment), 0, log.times.shape[0] - 1)))
    return sorted(rows)


def _shade_s1(axes: Axes, log: MissionLog) -> None:
    """Shade the periods spent forming (S1)."""
    forming = log.stages == 1
    if forming.any():
        axes.fill_between(
            log.times,
            0,
            1,
            where=forming,
            transform=axes.get_xaxis_transform(),
            color="0.9",
            label="S1 (forming)",
            step="post",
        )


def _trajectories(log: MissionLog, scenario: Scenario, title: str) -> Figure:
    figure = Figure(figsize=(7.5, 6.0), dpi=_DPI)
    axes = figure.add_subplot()
    for obstacle in scenario.obstacles:
        _draw_obstacle(axes, obstacle)
    colours = [f"C{i % 10}" for i in range(scenario.n)]
    start = scenario.robots
    for i in range(scenario.n):
        path = np.vstack((start[i, :2], log.poses[:, i, :2]))
        axes.plot(path[:, 0], path[:, 1], color=colours[i], lw=1.2, label=f"robot {i + 1}")
    robot = RobotSpec()
    half = plate_half_extents(log)
    for row in _snapshot_rows(log):
        for i, pose in enumerate(log.poses[row]):
            corners = footprint(pose, robot).vertices()
            axes.add_patch(PolygonPatch(corners, closed=True, fill=False, ec=colours[i], lw=0.9))
        plate = log.payload_poses[row]
        if half is not None and np.isfinite(plate[0]):
            corners = Box(tuple(plate[:2]), tuple(2.0 * half), float(plate[2])).vertices()
            axes.add_patch(PolygonPatch(corners, closed=True, fill=False, ec="k", ls="--", lw=0.9))
    goals = scenario.goals
    axes.plot(goals[:, 0], goals[:, 1], "k*", ms=11, label="goals")
    axes.quiver(
        goals[:, 0],
        goals[:, 1],
        np.cos(goals[:, 2]),
        np.sin(goals[:, 2]),
        angles="xy",
        scale_units="xy",
        scale=1.0,
        width=0.004,
        color="k",
    )
    axes.set_aspect("equal", adjustable="datalim")
    axes.autoscale_view()
    axes.set(xlabel="x [m]", ylabel="y [m]", title=f"{title}: trajectories")
    axes.grid(alpha=0.3)
    axes.legend(loc="best", fontsize=7)
    return figure


def _time_plot(log: MissionLog, title: str, ylabel: str) -> tuple[Figure, Axes]:
    figure = Figure(figsize=(7.5, 3.6), dpi=_DPI)
    axes = figure.add_subplot()
    _shade_s1(axes, log)
    axes.set(xlabel="t [s]", ylabel=ylabel, title=title)
    axes.grid(alpha=0.3)
    return figure, axes


def _interdistance_errors(log: MissionLog, title: str) -> Figure:
    figure, axes = _time_plot(log, f"{title}: inter-distance errors", "d - d* [m]")
    for k, (i, j) in enumerate(log.edges):
        axes.plot(log.times, log.formation_errors[:, k], lw=0.9, label=f"d{i + 1}{j + 1}")
    carrying = log.stages == 2
    if carrying.any():
        bound = float(np.abs(log.formation_errors[carrying]).max())
        axes.set_title(f"{title}: inter-distance errors (max |d - d*| in S2: {bound:.4f} m)")
    axes.legend(loc="upper right", fontsize=6, ncol=3)
    return figure


def _heading_error(log: MissionLog, title: str) -> Figure:
    figure, axes = _time_plot(log, f"{title}: heading error", "ψ - ψ_target [deg]")
    axes.plot(log.times, np.degrees(log.navigation_errors[:, 2]), color="C3", lw=1.0)
    return figure


def _pin_forces(log: MissionLog, title: str) -> Figure:
    figure, axes = _time_plot(log, f"{title}: pin forces", "force [N]")
    for i in range(log.pin_forces.shape[1]):
        axes.plot(log.times, log.pin_forces[:, i], lw=0.9, label=f"robot {i + 1}")
    axes.legend(loc="upper right", fontsize=7)
    return figure


def save_figures(log: MissionLog, scenario: Scenario, folder: Path, title: str) -> list[Path]:
    """Draw the run's four figures and save them in ``folder`` (:data:`FIGURE_NAMES`).

    Args:
        log: the run's log.
        scenario: the scenario it ran (obstacles, goals, start, payload margin).
        folder: an existing directory.
        title: the run's name, for the titles.

    Returns:
        The paths written.
    """
    figures = (
        _trajectories(log, scenario, title),
        _interdistance_errors(log, title),
        _heading_error(log, title),
        _pin_forces(log, title),
    )
    paths = []
    for figure, name in zip(figures, FIGURE_NAMES, strict=True):
        figure.tight_layout()
        path = Path(folder) / name
        figure.savefig(path)
        paths.append(path)
    return paths
