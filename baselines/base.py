"""What every baseline shares with the HQP controller: the tasks and the S1/S2 switch.

A baseline is a :class:`~hqp_env.controller.TransportController` whose control law is
replaced: it keeps the controller's formation and navigation tasks, its offset-point
kinematics, its wheel limits and its stage machine (S1 until ||d - d*|| < ``carry_threshold``,
back to S1 above ``reform_threshold``, :class:`~hqp_env.params.ControllerParams`), so that the
mission runner mounts the payload at the same switch whatever the controller.
"""

from __future__ import annotations

import abc
from collections.abc import Sequence

import numpy as np

from hqp_env.controller import ControlOutput, TeamState, TransportController
from hqp_env.tasks import Proximity

__all__ = ["BaselineController", "TeamState"]


class BaselineController(TransportController, abc.ABC):
    """A transport controller with its own control law and the HQP's tasks and stages.

    Takes :class:`~hqp_env.controller.TransportController`'s arguments. Subclasses implement
    :meth:`command`; :meth:`step` checks the state, evaluates the tasks and switches the stage
    first, exactly as the HQP controller does.
    """

    def step(
        self,
        poses: np.ndarray,
        goal: np.ndarray | Sequence[float],
        individual: Proximity | None = None,
        team: Proximity | None = None,
    ) -> ControlOutput:
        """Update the stage and compute the baseline's commands for the current state.

        Args:
            poses: robot centre poses (x, y, θ) [m, m, rad], shape (n, 3).
            goal: formation pose to reach (x, y, ψ) [m, m, rad] (used in S2).
            individual: obstacles sensed from each robot's offset point.
            team: obstacles sensed from the centroid.

        Returns:
            The commands and diagnostics; ``levels`` is empty (no stack to track in).

        Raises:
            ValueError: for poses or goal of the wrong shape or with non-finite values.
        """
        return self.command(self.observe(poses, goal), individual, team)

    @abc.abstractmethod
    def command(
        self, state: TeamState, individual: Proximity | None, team: Proximity | None
    ) -> ControlOutput:
        """The baseline's output in the current stage (``self.stage``), for ``state``."""

    def track(self, output: ControlOutput, reference: np.ndarray) -> ControlOutput:
        """Not available: a baseline has no priority stack to follow a reference in.

        Raises:
            TypeError: always; use :class:`~hqp_env.controller.TransportController`.
        """
        raise TypeError(
            f"{type(self).__name__} has no priority stack to track a reference in; use "
            "hqp_env.TransportController (the 'hqp' controller) for track()"
        )
