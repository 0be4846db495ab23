"""The S1/S2 state machine of the paper: forming without the payload, then carrying it.

The team starts in S1 (unless told otherwise), switches to S2 when the formation error
||d - d*|| falls below ``carry_threshold`` and back to S1 when it rises above
``reform_threshold`` (:class:`~hqp_env.common.params.ControllerParams`); the gap between the
two keeps noise from toggling the stage.
"""

from __future__ import annotations

import enum

from hqp_env.common.params import ControllerParams

__all__ = ["Stage", "StageMachine"]


class Stage(enum.Enum):
    """Behaviour state of Table I."""

    FORMING = "S1"
    CARRYING = "S2"


class StageMachine:
    """The stage, switched on the formation error with hysteresis (module docstring).

    Args:
        params: the thresholds' source (``carry_threshold``, ``reform_threshold`` [m]).
        stage: the starting stage.

    Attributes:
        stage: the current stage.
    """

    def __init__(self, params: ControllerParams, stage: Stage = Stage.FORMING) -> None:
        self.carry_threshold = params.carry_threshold
        self.reform_threshold = params.reform_threshold
        self.stage = stage

    def reset(self, stage: Stage = Stage.FORMING) -> None:
        """Return to ``stage`` (S1 by default), as at the start of a mission."""
        self.stage = stage

    def update(self, error_norm: float) -> Stage:
        """The stage after seeing the formation error ||d - d*|| [m]."""
        if self.stage is Stage.FORMING and error_norm < self.carry_threshold:
            self.stage = Stage.CARRYING
        elif self.stage is Stage.CARRYING and error_norm > self.reform_threshold:
            self.stage = Stage.FORMING
        return self.stage
