"""Wall-clock timing of a controller's step, by wrapping the controller."""

from __future__ import annotations

import time
from collections.abc import Sequence

import numpy as np

from hqp_env.common.proximity import Proximity
from hqp_env.control.controller import ControlOutput
from hqp_env.control.stages import Stage
from hqp_env.control.team import TeamController

__all__ = ["TimedController"]


class TimedController:
    """A controller that records how long each of its ``step`` calls takes.

    It has the wrapped controller's ``step`` and ``reset``, so the mission runner runs it in
    the controller's place; timing it from outside measures exactly what the loop pays.

    Args:
        controller: the controller to time.

    Attributes:
        durations_ns: wall-clock duration of every ``step`` call so far [ns].
    """

    def __init__(self, controller: TeamController) -> None:
        self.controller = controller
        self.durations_ns: list[int] = []

    def reset(self, stage: Stage = Stage.FORMING) -> None:
        """Reset the wrapped controller to ``stage``."""
        self.controller.reset(stage)

    def step(
        self,
        poses: np.ndarray,
        goal: np.ndarray | Sequence[float],
        individual: Proximity | None = None,
        team: Proximity | None = None,
    ) -> ControlOutput:
        """The wrapped controller's step, timed with ``time.perf_counter_ns``."""
        start = time.perf_counter_ns()
        output = self.controller.step(poses, goal, individual, team)
        self.durations_ns.append(time.perf_counter_ns() - start)
        return output

    @property
    def median_us(self) -> float:
        """Median step duration [µs]; NaN before the first step."""
        if not self.durations_ns:
            return float("nan")
        return float(np.median(self.durations_ns)) / 1000.0
