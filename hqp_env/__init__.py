"""hqp-env: cooperative transport by wheeled robots with the HQP controller of Koung et al.

The numerical core needs no physics engine: :mod:`hqp_env.hqp` (a general hierarchical QP
solver on piqp), :mod:`hqp_env.tasks` (formation, navigation, obstacle and wheel-limit rows),
:mod:`hqp_env.controller` (the paper's S1/S2 controller) and :mod:`hqp_env.kinematic_sim`.

Importing the package registers the Gymnasium environment ``hqp_env/Transport-v0`` and its
variants (:mod:`hqp_env.envs`); ``from hqp_env import transport_v0`` gives the PettingZoo
one.
"""

from importlib import import_module
from typing import Any

from hqp_env.controller import ControlOutput, Stage, TransportController
from hqp_env.envs.registration import register_envs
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
    "transport_v0",
]

register_envs()


def __getattr__(name: str) -> Any:
    # ``hqp_env.transport_v0`` (PettingZoo) is imported on first use.
    if name == "transport_v0":
        return import_module("hqp_env.transport_v0")
    raise AttributeError(f"module 'hqp_env' has no attribute {name!r}")
