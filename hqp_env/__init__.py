"""hqp-env: cooperative transport by wheeled robots with the HQP controller of Koung et al.

The package is layered (docs/architecture.md); each layer imports only those below it:

0. :mod:`hqp_env.common`: the value types of the controller and the world (parameters,
   unicycle geometry, obstacle readings);
1. :mod:`hqp_env.hqp`: a general hierarchical QP solver on piqp;
2. :mod:`hqp_env.control` (the paper's controller, no physics engine) and
   :mod:`hqp_env.world` (the pymunk world);
3. :mod:`hqp_env.scenarios`, then 4. :mod:`hqp_env.planning`;
5. :mod:`hqp_env.sim`: the controller driving the world;
6. :mod:`hqp_env.rendering`;
7. :mod:`hqp_env.envs`: the Gymnasium and PettingZoo environments.

The modules' former paths (``hqp_env.controller``, ``hqp_env.params``, ...) still import, with
a DeprecationWarning, so that pickles saved before the layout load
(:mod:`hqp_env.legacy_paths`).

Importing the package registers the Gymnasium environment ``hqp_env/Transport-v0`` and its
variants (:mod:`hqp_env.envs`); ``from hqp_env import transport_v0`` gives the PettingZoo
one.
"""

from importlib import import_module
from typing import Any

from hqp_env import legacy_paths
from hqp_env.common.params import ControllerParams
from hqp_env.control.controller import ControlOutput, Stage, TransportController
from hqp_env.envs.registration import register_envs
from hqp_env.hqp import HQPResult, HQPSolver, Level, solve_hqp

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

legacy_paths.install()
register_envs()


def __getattr__(name: str) -> Any:
    # ``hqp_env.transport_v0`` (PettingZoo) is imported on first use.
    if name == "transport_v0":
        return import_module("hqp_env.transport_v0")
    raise AttributeError(f"module 'hqp_env' has no attribute {name!r}")
