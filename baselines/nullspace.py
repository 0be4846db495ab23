r"""Null-space projection (the [14] family): equalities only, wheel limits by saturation.

With A_1 = J_f J_x, b_1 = -λ_f (d - d*) (formation) and A_2 = J_n J_x,
b_2 = -(λ_p (p_c - p_d), λ_θ wrap(θ_c - θ_d)) (navigation), the classic two-task cascade is

.. math:: u_1 = A_1^+ b_1, \qquad N_1 = I - A_1^+ A_1, \qquad
          u = u_1 + (A_2 N_1)^+ (b_2 - A_2 u_1),

the navigation projected into the formation's null space (u = u_1 alone in S1). It is the
HQP's solution when no inequality is active, but it has no place for inequalities: there is no
obstacle avoidance, and the wheel limits are applied afterwards by per-robot saturation
(:func:`~baselines.saturation.saturate_wheels`), which no longer respects the formation.
"""

from __future__ import annotations

import numpy as np

from baselines.base import BaselineController, TeamState
from baselines.saturation import saturate_wheels
from hqp_env.control.controller import ControlOutput, Stage
from hqp_env.control.tasks import Proximity

__all__ = ["NullSpaceController"]

#: Singular values below this fraction of the largest are zero in the pseudo-inverses.
PINV_RCOND = 1e-10


class NullSpaceController(BaselineController):
    """Formation first, navigation in its null space, then wheel saturation.

    Takes :class:`~hqp_env.control.team.TeamController`'s arguments; obstacle readings are
    ignored (equality tasks only).
    """

    def command(
        self, state: TeamState, individual: Proximity | None, team: Proximity | None
    ) -> ControlOutput:
        """The projected command, saturated at the wheels (see the module docstring)."""
        p = self.params
        A1, b1 = self.tasks.formation_level(state)[:2]
        A1_pinv = np.linalg.pinv(A1, rcond=PINV_RCOND)
        u = A1_pinv @ b1
        if self.stage is Stage.CARRYING:
            navigation = self.tasks.navigation_level(state)
            projector = np.eye(u.shape[0]) - A1_pinv @ A1
            A2 = navigation.A
            u = u + np.linalg.pinv(A2 @ projector, rcond=PINV_RCOND) @ (navigation.b - A2 @ u)
        commands = saturate_wheels(u.reshape(self.n, 2), p)
        return ControlOutput(commands, self.stage, state.error_norm, None, False)
