"""The Gymnasium ids of the transport environment."""

from __future__ import annotations

import gymnasium as gym

__all__ = ["ENV_IDS", "register_envs"]

ENTRY_POINT = "hqp_env.envs.transport_env:TransportEnv"

ENV_IDS = {
    "hqp_env/Transport-v0": {},
    "hqp_env/TransportDisturbed-v0": {"disturbances": "disturbed"},
    "hqp_env/TransportMission-v0": {"start": "mission"},
}
"""Registered ids and the keywords each sets (see :class:`~hqp_env.envs.TransportEnv`)."""


def register_envs() -> None:
    """Register :data:`ENV_IDS` with Gymnasium (ids already registered are left alone)."""
    for env_id, kwargs in ENV_IDS.items():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=ENTRY_POINT, kwargs=dict(kwargs))
