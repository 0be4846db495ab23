"""hqp-env: cooperative transport by wheeled robots with the HQP controller of Koung et al.

The numerical core needs no physics engine: :mod:`hqp_env.hqp` (a general hierarchical QP
solver on piqp), :mod:`hqp_env.tasks` (formation, navigation, obstacle and wheel-limit rows),
:mod:`hqp_env.controller` (the paper's S1/S2 controller) and :mod:`hqp_env.kinematic_sim`.
"""

from hqp_env.controller import ControlOutput, Stage, TransportController
from hqp_env.hqp import HQPResult, HQPSolver, Level, solve_hqp
from hqp_env.params import ControllerParams

__version__ = "0.1.0"

__all__ = [
    "ControlOutput",
    "ControllerParams",
    "HQPResult",
    "HQPSolver",
    "Level",
    "Stage",
    "TransportController",
    "__version__",
    "solve_hqp",
]
