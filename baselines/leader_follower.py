r"""Separation-bearing leader-follower, after the paper's reference [11].

The leader L navigates; each follower j keeps its separation and bearing to the leader only,
measured in the leader's frame (the followers do not see each other). On the offset points,
with ψ_L = θ_L - θ_0 the formation yaw the leader's heading stands for (θ_0 the heading of the
desired shape, :class:`~hqp_env.control.tasks.NavigationTask`) and q_i the desired shape:

.. math::
    p_j^* = p_L + R(ψ_L) (q_j - q_L), \qquad
    \dot p_j = \dot p_L + ω_L\, S R(ψ_L) (q_j - q_L) - λ_f (p_j - p_j^*),
    \quad S = \begin{pmatrix} 0 & -1 \\ 1 & 0 \end{pmatrix},

the feed-forward of the leader's (saturated) motion plus a correction at the formation gain
λ_f. The leader stays still in S1 (the followers form around it) and in S2 drives its offset
point to its place in the goal formation g_L: ṗ_L = -λ_p (p_L - g_L); its heading, hence the
formation's, is not regulated (a unicycle steered by its offset point turns towards its
motion). Every robot's command is u_i = B(θ_i)^{-1} ṗ_i, saturated at the wheels
(:func:`~baselines.saturation.saturate_wheels`). No obstacle avoidance.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Literal

import numpy as np

from baselines.base import BaselineController, TeamState
from baselines.saturation import saturate_wheels
from hqp_env.common.params import ControllerParams
from hqp_env.control.controller import ControlOutput, Stage
from hqp_env.control.tasks import Proximity
from hqp_env.scenarios.geometry import placed_shape

__all__ = ["LeaderFollowerController"]


def _rotation(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


def _unicycle_command(theta: float, point_velocity: np.ndarray, offset_length: float) -> np.ndarray:
    """The command u = B(θ)^{-1} ṗ = (cos θ ẋ + sin θ ẏ, (-sin θ ẋ + cos θ ẏ) / l)."""
    c, s = math.cos(theta), math.sin(theta)
    vx, vy = point_velocity
    return np.array([c * vx + s * vy, (-s * vx + c * vy) / offset_length])


class LeaderFollowerController(BaselineController):
    """Followers keep separation and bearing to one leader; the leader navigates.

    Args:
        shape: desired offset-point positions q_i in the formation frame [m], shape (n, 2).
        heading_weights: a_i of the heading point, shape (n,).
        params: geometry, limits, gains, safety distances and switching thresholds.
        edges: formation edge set of the stage switch's ||d - d*||.
        stage: the starting stage.
        leader: index of the leader robot (the paper's Robot1 is index 0).

    Raises:
        ValueError: for a leader index out of range (and as the HQP controller does).
    """

    def __init__(
        self,
        shape: np.ndarray | Sequence[Sequence[float]],
        heading_weights: np.ndarray | Sequence[float],
        params: ControllerParams | None = None,
        edges: Literal["complete", "minimal"] | Sequence[Sequence[int]] = "complete",
        stage: Stage = Stage.FORMING,
        *,
        leader: int = 0,
    ) -> None:
        super().__init__(shape, heading_weights, params, edges, stage)
        if isinstance(leader, bool) or not isinstance(leader, int) or not 0 <= leader < self.n:
            raise ValueError(f"leader must be a robot index in 0..{self.n - 1}, got {leader!r}")
        self.leader = leader

    def command(
        self, state: TeamState, individual: Proximity | None, team: Proximity | None
    ) -> ControlOutput:
        """Leader and follower commands of the module docstring, saturated at the wheels."""
        p = self.params
        L, shape, l = self.leader, self.formation.shape, p.offset_length
        leader_point, leader_theta = state.points[L], float(state.poses[L, 2])
        commands = np.zeros((self.n, 2))
        if self.stage is Stage.CARRYING:
            goal_point = placed_shape(shape, state.goal)[L]
            leader_velocity = -p.position_gain * (leader_point - goal_point)
            commands[L] = _unicycle_command(leader_theta, leader_velocity, l)
            commands[L] = saturate_wheels(commands[L : L + 1], p)[0]
        leader_omega = commands[L, 1]
        leader_velocity = state.jx[2 * L : 2 * L + 2, 2 * L : 2 * L + 2] @ commands[L]
        rotation = _rotation(leader_theta - self.navigation.reference_heading)
        relative = (shape - shape[L]) @ rotation.T
        desired = leader_point + relative
        swing = leader_omega * np.column_stack((-relative[:, 1], relative[:, 0]))
        velocities = leader_velocity + swing - p.formation_gain * (state.points - desired)
        for j in range(self.n):
            if j != L:
                commands[j] = _unicycle_command(float(state.poses[j, 2]), velocities[j], l)
        commands = saturate_wheels(commands, p)
        return ControlOutput(commands, self.stage, state.error_norm, None, False)
