"""Layer 7: the Gymnasium and PettingZoo environments over the simulation core.

May import: every layer below it (up to :mod:`hqp_env.rendering`).

- :class:`TransportEnv`: the centralised Gymnasium environment, registered on
  ``import hqp_env`` as ``hqp_env/Transport-v0`` (and the variants of
  :data:`~hqp_env.envs.registration.ENV_IDS`).
- :class:`TransportParallelEnv`: the PettingZoo parallel environment, one agent per robot
  (``hqp_env.transport_v0.parallel_env()``; ``transport_v0.env()`` is its AEC form).

Both are thin adapters over :class:`~hqp_env.envs.core.TransportCore`, which runs one
:class:`~hqp_env.sim.simulation.TransportSimulation` per episode; what they share (keywords,
core, renderer) is :class:`~hqp_env.envs.adapter.CoreAdapter`. The environment classes are
imported on first use, so that registering the ids on ``import hqp_env`` stays cheap.
"""

from importlib import import_module
from typing import Any

from hqp_env.envs.registration import ENV_IDS, register_envs

__all__ = [
    "ENV_IDS",
    "TransportCore",
    "TransportEnv",
    "TransportParallelEnv",
    "register_envs",
]

_LAZY = {
    "TransportCore": "hqp_env.envs.core",
    "TransportEnv": "hqp_env.envs.transport_env",
    "TransportParallelEnv": "hqp_env.envs.parallel_env",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'hqp_env.envs' has no attribute {name!r}")
