"""Tasks of the paper: each returns its matrix and vector for a state, on the offset points.

Equality tasks return ``(J, e)`` with the task J ṗ = -λ e; inequality tasks return ``(C, d)``
with C ṗ <= d; wheel limits act on the commands u directly. The controller multiplies by
J_x (ṗ = J_x u) and decides the priorities. The per-state arithmetic is compiled, in
:mod:`hqp_env.control.rows`.
"""

from hqp_env.control.tasks.formation import FormationTask, complete_edges, minimally_rigid_edges
from hqp_env.control.tasks.navigation import NavigationTask, wrap_angle
from hqp_env.control.tasks.obstacles import Proximity, individual_avoidance, team_avoidance
from hqp_env.control.tasks.wheel_limits import wheel_limit_constraints

__all__ = [
    "FormationTask",
    "NavigationTask",
    "Proximity",
    "complete_edges",
    "individual_avoidance",
    "minimally_rigid_edges",
    "team_avoidance",
    "wheel_limit_constraints",
    "wrap_angle",
]
