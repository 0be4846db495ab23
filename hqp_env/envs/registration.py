"""The Gymnasium ids of the transport environment."""

from __future__ import annotations

import gymnasium as gym

__all__ = ["ENV_IDS", "register_envs"]

ENTRY_POINT = "hqp_env.envs.transport_env:TransportEnv"

ENV_IDS = {
    "hqp_env/Transport-v0": {},
    "hqp_env/TransportDisturbed-v0": {"scenario": "sim2", "disturbances": "disturbed"},
    "hqp_env/TransportMission-v0": {"start": "mission"},
}
"""Registered ids and the keywords each sets (see :class:`~hqp_env.envs.TransportEnv`).

``TransportDisturbed-v0`` defaults to the noise-free ``sim2`` scenario, not to
``experiment`` (the other ids' default): the preset's 0.3 s actuator lag low-pass filters the
wheel commands, and with it the ``experiment`` scenario's 0.034 m localisation noise, so on
``experiment`` the "disturbed" HQP would fight its own pins less than the nominal one (mean
pin force 77 N against 180 N). Without noise the preset only makes things worse: larger pin
forces and wheel slip. A ``scenario`` keyword still overrides the default."""


def register_envs() -> None:
    """Register :data:`ENV_IDS` with Gymnasium (ids already registered are left alone)."""
    for env_id, kwargs in ENV_IDS.items():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=ENTRY_POINT, kwargs=dict(kwargs))
