"""PettingZoo entry point of the transport environment, version 0.

``transport_v0.parallel_env(**kwargs)`` builds the parallel environment
(:class:`~hqp_env.envs.TransportParallelEnv`, one agent per robot) and
``transport_v0.env(**kwargs)`` its AEC form through PettingZoo's standard
``parallel_to_aec`` wrapper (which also enforces the call order). Keywords: those of
:class:`~hqp_env.envs.TransportEnv`.
"""

from __future__ import annotations

from typing import Any

from pettingzoo import AECEnv
from pettingzoo.utils.conversions import parallel_to_aec

from hqp_env.envs.parallel_env import TransportParallelEnv

__all__ = ["env", "parallel_env"]


def parallel_env(**kwargs: Any) -> TransportParallelEnv:
    """The parallel environment: every robot acts at every step."""
    return TransportParallelEnv(**kwargs)


def env(**kwargs: Any) -> AECEnv:
    """The AEC environment: the robots act in turn, applied together after the last one."""
    return parallel_to_aec(parallel_env(**kwargs))
