"""Layer 4: global planning, waypoints around the obstacles for the navigation task to track.

May import: :mod:`hqp_env.common`, :mod:`hqp_env.control`, :mod:`hqp_env.world` and
:mod:`hqp_env.scenarios`.

The reactive HQP controller gets stuck in front of a U-shaped obstacle (the paper's named
limitation, the ``u_trap`` scenario). :func:`plan_waypoints` gives, for every goal, the
corners of the shortest centroid path that keeps the team's passing clearance from every
obstacle (a visibility graph over the obstacles inflated by that clearance); the simulation
tracks them before the goal::

    from hqp_env.sim.mission import run_mission
    from hqp_env.planning import plan_waypoints
    from hqp_env.scenarios import builtin_scenario

    scenario = builtin_scenario("u_trap")
    log = run_mission(scenario, waypoints=plan_waypoints(scenario))
"""

from hqp_env.planning.planner import ARC_STEP, plan_waypoints, team_clearance

__all__ = ["ARC_STEP", "plan_waypoints", "team_clearance"]
