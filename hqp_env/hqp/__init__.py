"""Layer 1: a general hierarchical QP solver on piqp, ``solve_hqp(levels, G, h)``.

It knows nothing of robots. May import: :mod:`hqp_env.common` only (numpy, numba, piqp).
"""

from hqp_env.hqp.blocks import BlockLevels, LevelBlocks
from hqp_env.hqp.piqp_backend import PiqpBackend
from hqp_env.hqp.problem import Level
from hqp_env.hqp.result import HQPResult, HQPStatus, LevelReport
from hqp_env.hqp.solver import HQPSolver, solve_hqp

__all__ = [
    "BlockLevels",
    "HQPResult",
    "HQPSolver",
    "HQPStatus",
    "Level",
    "LevelBlocks",
    "LevelReport",
    "PiqpBackend",
    "solve_hqp",
]
