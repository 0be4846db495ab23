"""The ids of the transport environment, in Gymnasium's registry and in PettingZoo's.

``gym.make(id, **kwargs)`` builds the centralised :class:`~hqp_env.envs.TransportEnv`;
``pettingzoo.make("parallel", id, **kwargs)`` the parallel environment, one agent per robot
(:func:`hqp_env.transport_v0.parallel_env`), and ``pettingzoo.make("aec", id, **kwargs)`` its
AEC form (:func:`hqp_env.transport_v0.env`). Every id sets the same keywords in the three.
PettingZoo's registry exists from pettingzoo 1.28 (the floor in pyproject).
"""

from __future__ import annotations

import gymnasium as gym
import pettingzoo

__all__ = ["ENV_IDS", "register_envs"]

ENTRY_POINT = "hqp_env.envs.transport_env:TransportEnv"
PETTINGZOO_ENTRY_POINTS = {
    "parallel": "hqp_env.transport_v0:parallel_env",
    "aec": "hqp_env.transport_v0:env",
}
_PETTINGZOO_REGISTRIES = {"parallel": pettingzoo.parallel_registry, "aec": pettingzoo.aec_registry}

ENV_IDS = {
    "hqp_env/Transport-v0": {},
    "hqp_env/TransportDisturbed-v0": {"scenario": "sim2", "disturbances": "disturbed"},
    "hqp_env/TransportMission-v0": {"start": "mission"},
    "hqp_env/TransportMiscalibrated-v0": {
        "scenario": "random",
        "wheel_radius_ratio": (1.10, 0.90, 1.05, 0.95),
        "actuator_lag": 0.0,
        "traction_scale": 1.0,
        "history": 3,
        "pin_force_weight": 1.0,
        "time_penalty": 0.2,
    },
    "hqp_env/TransportRandomPlant-v0": {
        "scenario": "random",
        "plant_ranges": {
            "wheel_radius_ratio": (0.9, 1.1),
            "actuator_lag": (0.0, 0.2),
            "traction_scale": (0.6, 1.0),
        },
        "history": 3,
        "pin_force_weight": 1.0,
        "time_penalty": 0.2,
    },
}
"""Registered ids and the keywords each sets (see :class:`~hqp_env.envs.TransportEnv`).

``TransportDisturbed-v0`` defaults to the noise-free ``sim2`` scenario, not to
``experiment`` (the other ids' default): the preset's 0.3 s actuator lag low-pass filters the
wheel commands, and with it the ``experiment`` scenario's 0.034 m localisation noise, so on
``experiment`` the "disturbed" HQP would fight its own pins less than the nominal one (mean
pin force 77 N against 180 N). Without noise the preset only makes things worse: larger pin
forces and wheel slip. A ``scenario`` keyword still overrides the default.

``TransportMiscalibrated-v0`` and ``TransportRandomPlant-v0`` are the tasks with headroom
for a residual policy: a plant the HQP does not know, a history of commands and achieved
motion in the observation to identify it, and a reward that sees it. The pin-force weight
w_F = 1 per second at 100 N makes the HQP's pin-force penalty on the miscalibrated plant
about 9 per episode (48 N over 19 s), comparable to the success bonus of 10, and the radius
oracle's about 4; the time penalty of 0.2 per second (about 4 per episode) makes a slower
team pay for the pin force it saves."""


def register_envs() -> None:
    """Register :data:`ENV_IDS` with Gymnasium and PettingZoo (registered ids are left alone)."""
    for env_id, kwargs in ENV_IDS.items():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=ENTRY_POINT, kwargs=dict(kwargs))
        for kind, entry_point in PETTINGZOO_ENTRY_POINTS.items():
            registry = _PETTINGZOO_REGISTRIES[kind]
            if env_id not in registry:
                pettingzoo.register(kind, env_id, entry_point=entry_point, kwargs=dict(kwargs))
