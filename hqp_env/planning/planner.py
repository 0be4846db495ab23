"""Waypoints for a scenario: each leg's shortest path that keeps the team clear of obstacles.

Leg 0 runs from the start formation's centroid (of the start offset points, as
:meth:`~hqp_env.control.tasks.NavigationTask.formation_pose` computes it) to goal 0, leg i from goal
i - 1 to goal i. On each leg the centroid must keep the passing clearance
(:func:`~hqp_env.scenarios.geometry.passing_clearance`) from every obstacle, whatever the
formation's yaw, so that the robots and the payload plate pass. The path is the visibility
graph's shortest path of :func:`~hqp_env.planning.visibility.shortest_path`; its corners are
the waypoints that :class:`~hqp_env.sim.simulation.TransportSimulation` tracks before each goal.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from hqp_env.common.unicycle import offset_points
from hqp_env.control.tasks import NavigationTask
from hqp_env.planning.geometry import convex_parts
from hqp_env.planning.visibility import shortest_path
from hqp_env.scenarios import Scenario
from hqp_env.scenarios.geometry import passing_clearance

__all__ = ["ARC_STEP", "plan_waypoints", "team_clearance"]

ARC_STEP = math.pi / 8
"""Default largest arc [rad] of an inflated corner replaced by one waypoint. *Ours*: 22.5°,
which puts a corner at most 2 % of the clearance farther out than needed."""


def team_clearance(scenario: Scenario) -> float:
    """The clearance [m] the centroid's path needs in a scenario.

    The passing clearance max(R + d_si, √2 (R + m)) of the shape's radius R, the individual
    safety distance d_si and the plate margin m, or the controller's team safety distance d_st
    where that is larger (the team avoidance rows keep the centroid d_st away).
    """
    params = scenario.params
    passing = passing_clearance(
        scenario.shape, scenario.payload.margin, params.individual_safety_distance
    )
    return max(passing, params.team_safety_distance)


def plan_waypoints(
    scenario: Scenario, *, clearance: float | None = None, arc_step: float = ARC_STEP
) -> list[np.ndarray]:
    """Waypoints before every goal of a scenario, for ``run_mission(..., waypoints=...)``.

    Args:
        scenario: the start, goals and obstacles.
        clearance: distance [m] the centroid's path keeps from every obstacle, > 0;
            :func:`team_clearance` of the scenario by default.
        arc_step: largest arc [rad] of an inflated corner that one waypoint replaces, in
            (0, π/2]; smaller gives more waypoints, closer to the shortest path.

    Returns:
        One array per goal of the centroid positions (x, y) [m] to pass through before it,
        shape (k_i, 2), the leg's start and the goal excluded; k_i = 0 for a straight free leg.

    Raises:
        ValueError: for a bad ``clearance`` or ``arc_step``; for a leg whose start or goal is
            closer than the clearance to an obstacle, or whose goal the obstacles wall off
            (the message names the leg, the obstacle and the fix).
    """
    if clearance is None:
        clearance = team_clearance(scenario)
    if not (math.isfinite(clearance) and clearance > 0):
        raise ValueError(f"clearance must be a finite distance > 0 m, got {clearance!r}")
    if not (math.isfinite(arc_step) and 0 < arc_step <= math.pi / 2):
        raise ValueError(f"arc_step must be an angle in (0, π/2] rad, got {arc_step!r}")
    parts = convex_parts(scenario.obstacles)
    points = offset_points(scenario.robots, scenario.params.offset_length)
    start = NavigationTask(scenario.heading_weights, scenario.shape).formation_pose(points)[:2]
    ends = np.vstack((start, scenario.goals[:, :2]))
    waypoints = []
    for leg, (begin, end) in enumerate(itertools.pairwise(ends)):
        try:
            waypoints.append(shortest_path(begin, end, parts, clearance, arc_step))
        except ValueError as error:
            raise ValueError(f"{scenario.name} leg {leg} (to goals[{leg}]): {error}") from error
    return waypoints
