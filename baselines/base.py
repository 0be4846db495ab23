"""What every baseline shares with the HQP controller: the tasks and the S1/S2 switch.

A baseline is a :class:`~hqp_env.controller.TransportController` whose control law is
replaced: it keeps the controller's formation and navigation tasks, its offset-point
kinematics, its wheel limits and its stage machine (S1 until ||d - d*|| < ``carry_threshold``,
back to S1 above ``reform_threshold``, :class:`~hqp_env.params.ControllerParams`), so that the
mission runner mounts the payload at the same switch whatever the controller.
"""

from __future__ import annotations

import abc
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from hqp_env.controller import ControlOutput, TransportController
from hqp_env.tasks import Proximity

__all__ = ["BaselineController", "TeamState"]


@dataclass(frozen=True)
class TeamState:
    """The quantities of one control step that every baseline needs.

    Attributes:
        poses: robot centre poses (x, y, θ) [m, m, rad], shape (n, 3).
        points: offset points p_i [m], shape (n, 2).
        jx: J_x = blockdiag(B(θ_i)), shape (2n, 2n), with ṗ = J_x u.
        formation_jacobian: J_f, shape (m, 2n), with ḋ = J_f ṗ.
        formation_error: d - d* [m], shape (m,).
        error_norm: ||d - d*|| [m].
        goal: formation pose to reach (x, y, ψ) [m, m, rad].
    """

    poses: np.ndarray
    points: np.ndarray
    jx: np.ndarray
    formation_jacobian: np.ndarray
    formation_error: np.ndarray
    error_norm: float
    goal: np.ndarray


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
        poses, goal = self._checked_state(poses, goal)
        points, jx = self._kinematics.evaluate(poses)
        jacobian, error = self.formation.evaluate(points)
        error_norm = math.sqrt(error @ error)
        self._switch_stage(error_norm)
        state = TeamState(poses, points, jx, jacobian, error, error_norm, goal)
        return self.command(state, individual, team)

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
