r"""A weighted single QP: formation and navigation in one cost, priority by weights.

The gain-tuning approach the paper argues against. In S2,

.. math:: \min_u\; w_f \|J_f J_x u + λ_f (d - d^*)\|^2
          + w_n \|J_n J_x u + (λ_p (p_c - p_d), λ_θ \operatorname{wrap}(θ_c - θ_d))\|^2
          \quad \text{s.t. team avoidance}, \quad J_{lim} u \le ω_{lim},

with the team avoidance rows and their softening as in the HQP's navigation level and the
wheel limits hard; it is solved by :class:`~hqp_env.hqp.HQPSolver` with one level (plus the
minimum-norm choice). The formation gives way to the navigation in proportion to
w_n / w_f instead of never. In S1 there is no navigation, and the QP is the HQP's S1 level
(formation subject to individual avoidance).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Literal

import numpy as np

from baselines.base import BaselineController, TeamState
from hqp_env.common.params import ControllerParams
from hqp_env.control.controller import ControlOutput, Stage
from hqp_env.control.tasks import Proximity
from hqp_env.hqp import HQPSolver, Level
from hqp_env.world.specs import check_positive

__all__ = ["WeightedQPController"]


class WeightedQPController(BaselineController):
    """Formation and navigation weighted in one QP, wheel limits hard.

    Args:
        shape: desired offset-point positions q_i in the formation frame [m], shape (n, 2).
        heading_weights: a_i of the heading point, shape (n,).
        params: geometry, limits, gains, safety distances and switching thresholds.
        edges: formation edge set (see :class:`~hqp_env.control.team.TeamTasks`).
        stage: the starting stage.
        formation_weight: w_f, > 0. *Ours*: 10.
        navigation_weight: w_n, > 0. *Ours*: 1.

    Raises:
        ValueError: for non-positive or non-finite weights (and as the HQP controller does).
    """

    def __init__(
        self,
        shape: np.ndarray | Sequence[Sequence[float]],
        heading_weights: np.ndarray | Sequence[float],
        params: ControllerParams | None = None,
        edges: Literal["complete", "minimal"] | Sequence[Sequence[int]] = "complete",
        stage: Stage = Stage.FORMING,
        *,
        formation_weight: float = 10.0,
        navigation_weight: float = 1.0,
    ) -> None:
        self.formation_weight = check_positive(formation_weight, "formation_weight")
        self.navigation_weight = check_positive(navigation_weight, "navigation_weight")
        super().__init__(shape, heading_weights, params, edges, stage)
        self.solver = HQPSolver()

    def command(
        self, state: TeamState, individual: Proximity | None, team: Proximity | None
    ) -> ControlOutput:
        """The weighted QP's optimum (the zero command and ``fallback`` if it fails)."""
        if self.stage is Stage.FORMING:
            level = self.tasks.formation_level(state, individual)
        else:
            A, b, _, _ = self.tasks.formation_level(state)
            navigation = self.tasks.navigation_level(state, team)
            root_f, root_n = math.sqrt(self.formation_weight), math.sqrt(self.navigation_weight)
            level = Level(
                np.vstack((root_f * A, root_n * navigation.A)),
                np.concatenate((root_f * b, root_n * navigation.b)),
                navigation.C,
                navigation.d,
            )
        result = self.solver.solve((level,), *self.wheel_limits, check=False)
        if not result.success:
            return ControlOutput(np.zeros((self.n, 2)), self.stage, state.error_norm, result, True)
        commands = result.x.reshape(self.n, 2).copy()
        return ControlOutput(commands, self.stage, state.error_norm, result, False)
