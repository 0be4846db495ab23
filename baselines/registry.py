"""The controllers by name, built from a scenario."""

from __future__ import annotations

from collections.abc import Callable

from baselines.leader_follower import LeaderFollowerController
from baselines.nullspace import NullSpaceController
from baselines.weighted_qp import WeightedQPController
from hqp_env.control.controller import TransportController
from hqp_env.control.team import TeamController
from hqp_env.scenarios import Scenario

__all__ = ["CONTROLLER_NAMES", "make_controller"]

_CLASSES: dict[str, Callable[..., TeamController]] = {
    "hqp": TransportController,
    "leader_follower": LeaderFollowerController,
    "weighted_qp": WeightedQPController,
    "nullspace": NullSpaceController,
}

CONTROLLER_NAMES = tuple(_CLASSES)
"""Names accepted by :func:`make_controller`: the paper's HQP first, then the baselines."""


def make_controller(name: str, scenario: Scenario) -> TeamController:
    """The controller ``name`` for the scenario's shape, heading weights and parameters.

    Raises:
        ValueError: for an unknown name; the message lists the known ones.
    """
    if name not in _CLASSES:
        raise ValueError(
            f"unknown controller {name!r}; choose one of {', '.join(CONTROLLER_NAMES)}"
        )
    return _CLASSES[name](scenario.shape, scenario.heading_weights, scenario.params)
