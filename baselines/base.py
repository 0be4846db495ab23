"""What every baseline shares with the HQP controller: the tasks and the S1/S2 switch.

A baseline is a :class:`~hqp_env.control.team.TeamController`, as the HQP controller is: it
holds the team's formation and navigation tasks, offset-point kinematics and wheel limits
(:class:`~hqp_env.control.team.TeamTasks`) and its stage machine (S1 until
||d - d*|| < ``carry_threshold``, back to S1 above ``reform_threshold``,
:class:`~hqp_env.control.stages.StageMachine`), so that the mission runner mounts the payload
at the same switch whatever the controller. Only the control law is its own.
"""

from __future__ import annotations

import abc
from collections.abc import Sequence

import numpy as np

from hqp_env.common.proximity import Proximity
from hqp_env.control.controller import ControlOutput
from hqp_env.control.team import TeamController, TeamState

__all__ = ["BaselineController", "TeamState"]


class BaselineController(TeamController):
    """A transport controller with its own control law and the HQP's tasks and stages.

    Takes :class:`~hqp_env.control.team.TeamController`'s arguments. Subclasses implement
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
        """Update the stage and compute the commands (arguments: ``TeamController.step``).

        Returns:
            The commands and diagnostics; ``levels`` is empty (no stack to track in).

        Raises:
            ValueError: for poses or goal of the wrong shape or with non-finite values.
        """
        state = self.tasks.observe(poses, goal)
        self.stages.update(state.error_norm)
        return self.command(state, individual, team)

    @abc.abstractmethod
    def command(
        self, state: TeamState, individual: Proximity | None, team: Proximity | None
    ) -> ControlOutput:
        """The baseline's output in the current stage (``self.stage``), for ``state``."""
