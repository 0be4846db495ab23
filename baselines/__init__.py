"""Baselines for the paper's comparison and the evaluation that reproduces the paper.

Controllers of the team (:class:`~hqp_env.control.team.TeamController`: ``step``, ``reset``,
the tasks and the stage machine), so that :func:`hqp_env.sim.mission.run_mission` runs any of them:

- ``hqp``: the paper's hierarchical QP, :class:`hqp_env.TransportController` itself;
- ``leader_follower``: separation-bearing leader-follower of the paper's reference [11]
  (:class:`~baselines.leader_follower.LeaderFollowerController`);
- ``weighted_qp``: formation and navigation in one weighted cost
  (:class:`~baselines.weighted_qp.WeightedQPController`);
- ``nullspace``: null-space projection of the [14] family, wheel limits by saturation
  (:class:`~baselines.nullspace.NullSpaceController`).

Beside them, for the RL environments, the radius oracle
(:class:`~baselines.oracle.RadiusOracle`): the HQP with each robot's command divided by its
true wheel-radius ratio, a policy of :class:`~hqp_env.envs.TransportEnv` that shows the
headroom a residual policy has on a miscalibrated plant.

``python -m baselines.evaluate`` runs them through scenarios and writes figures, metrics and
a table beside the paper's numbers (:mod:`baselines.evaluate`); ``--monte-carlo N`` runs them
over seeded random scenarios (:mod:`baselines.monte_carlo`).
"""

from baselines.leader_follower import LeaderFollowerController
from baselines.nullspace import NullSpaceController
from baselines.registry import CONTROLLER_NAMES, make_controller
from baselines.weighted_qp import WeightedQPController

__all__ = [
    "CONTROLLER_NAMES",
    "LeaderFollowerController",
    "NullSpaceController",
    "WeightedQPController",
    "make_controller",
]
