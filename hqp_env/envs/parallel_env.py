"""The PettingZoo parallel environment ``transport_v0``: one agent per robot."""

from __future__ import annotations

import os
from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from pettingzoo import ParallelEnv

from hqp_env.envs.actions import checked_action
from hqp_env.envs.adapter import CoreAdapter
from hqp_env.envs.layouts import (
    centralised_observation,
    centralised_size,
    local_observations,
    local_size,
)
from hqp_env.envs.observation import OBSERVATION_LIMIT
from hqp_env.envs.rendering import RENDER_FPS, RENDER_MODES
from hqp_env.scenarios import Scenario

__all__ = ["TransportParallelEnv"]


class TransportParallelEnv(CoreAdapter, ParallelEnv):
    r"""The transport task of :class:`~hqp_env.envs.TransportEnv` with one agent per robot.

    ## Agents

    ``robot_0`` ... ``robot_{n-1}``, in the scenario's robot order. Every agent acts at
    every step; all leave together when the episode ends.

    ## Action Space

    ``Box(-1, 1, (2,), float32)`` per agent: (a_v, a_ω) of its robot, in the same action
    modes as :class:`~hqp_env.envs.TransportEnv` (``residual``, ``gain_residual``, ``direct``,
    ``safe_residual``): the team's actions are stacked in robot order and applied together
    (``safe_residual`` solves one hierarchy for the whole team).

    ## Observation Space

    ``Box(-10, 10, (10 + 3k + 4(n - 1) + 5,), float32)`` per agent, local to robot i and in
    the formation frame (see :mod:`hqp_env.envs.layouts`):

    | entries | size | observation |
    |---|---|---|
    | own | 10 | robot i's row of the per-robot table of :class:`~hqp_env.envs.TransportEnv` |
    | own obstacles | 3k | the k nearest obstacles to p_i: (π · direction, π), π = 1 - d/ρ |
    | others | 4(n - 1) | for j = i+1, ..., i+n-1 (mod n): p_j - p_i in F [2 m], then |
    | | | robot j's offset-point error [0.1 m] |
    | goal | 4 | target position in F [10 m], cos and sin of wrap(ψ_t - ψ) |
    | stage | 1 | 1 in S2, 0 in S1 |

    The per-robot table: offset-point error [0.1 m], cos and sin of the heading relative to
    the formation, centre velocity in F [v_max], turn rate [ω_max], the HQP's command
    [v_max, ω_max] and the pin force [100 N].

    :meth:`state` gives the centralised observation of :class:`~hqp_env.envs.TransportEnv`
    (for centralised critics), in :attr:`state_space`.

    ## Rewards

    One team reward, the same for every agent, with the components, ``cost`` and
    ``is_success`` in every agent's info (:mod:`hqp_env.envs.reward`).

    ## Arguments

    Those of :class:`~hqp_env.envs.TransportEnv`.
    """

    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": list(RENDER_MODES),
        "render_fps": RENDER_FPS,
        "name": "transport_v0",
        "is_parallelizable": True,
    }

    def __init__(
        self,
        scenario: str | os.PathLike[str] | Scenario = "experiment",
        action_mode: str = "residual",
        render_mode: str | None = None,
        render_width: int = 640,
        render_height: int = 480,
        **options: Any,
    ) -> None:
        super().__init__(scenario, action_mode, render_mode, render_width, render_height, **options)
        n, slots, extra = self._core.n, self._core.episode.obstacle_slots, self._core.extra_width
        self.possible_agents = [f"robot_{index}" for index in range(n)]
        self.agents: list[str] = []
        self._observation_space = spaces.Box(
            -OBSERVATION_LIMIT, OBSERVATION_LIMIT, (local_size(n, slots, extra),), np.float32
        )
        self._action_space = spaces.Box(-1.0, 1.0, (2,), np.float32)
        self.observation_spaces = dict.fromkeys(self.possible_agents, self._observation_space)
        self.action_spaces = dict.fromkeys(self.possible_agents, self._action_space)
        self.state_space = spaces.Box(
            -OBSERVATION_LIMIT, OBSERVATION_LIMIT, (centralised_size(n, slots, extra),), np.float32
        )
        self._np_random: np.random.Generator | None = None

    def observation_space(self, agent: str) -> spaces.Box:
        """Every agent's observation space (class doc)."""
        return self._observation_space

    def action_space(self, agent: str) -> spaces.Box:
        """Every agent's action space: (a_v, a_ω) in [-1, 1]."""
        return self._action_space

    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, dict[str, Any]]]:
        """Start an episode; the generator is seeded by ``seed`` (or on first use).

        ``options`` is accepted for the PettingZoo API (its checker passes some) and unused:
        the episode's settings are keywords of :func:`hqp_env.transport_v0.parallel_env`.
        """
        if seed is not None or self._np_random is None:
            self._np_random, _ = seeding.np_random(seed)
        info = self._core.reset(self._np_random)
        self.agents = list(self.possible_agents)
        self._renderer.reset()
        if self.render_mode == "human":
            self.render()
        return self._observations(), {agent: dict(info) for agent in self.agents}

    def step(self, actions: dict[str, np.ndarray]) -> tuple[dict, dict, dict, dict, dict]:
        """Apply every agent's action for one control period.

        Raises:
            ValueError: for a missing, unknown, wrongly shaped, complex or non-finite action.
            RuntimeError: before reset() or after the episode has ended.
        """
        if not self.agents:
            raise RuntimeError("the episode has ended (no agents left); call reset()")
        unknown = sorted(set(actions) - set(self.agents))
        missing = [agent for agent in self.agents if agent not in actions]
        if unknown or missing:
            raise ValueError(
                f"actions must give one (a_v, a_ω) per agent of {self.agents}; missing "
                f"{missing}, unknown {unknown}"
            )
        team = np.concatenate(
            [checked_action(actions[agent], 1, f"action of {agent}") for agent in self.agents]
        )
        outcome = self._core.step(team)
        if self.render_mode == "human":
            self.render()
        observations = self._observations()
        agents = self.agents
        rewards = dict.fromkeys(agents, outcome.reward)
        terminations = dict.fromkeys(agents, outcome.terminated)
        truncations = dict.fromkeys(agents, outcome.truncated)
        infos = {agent: dict(outcome.info) for agent in agents}
        if outcome.terminated or outcome.truncated:
            self.agents = []
        return observations, rewards, terminations, truncations, infos

    def state(self) -> np.ndarray:
        """The centralised observation of the current state (in :attr:`state_space`).

        Raises:
            RuntimeError: before the first :meth:`reset`.
        """
        return centralised_observation(self._core.features(), self._core.robot_extras())

    def _observations(self) -> dict[str, np.ndarray]:
        rows = local_observations(self._core.features(), self._core.robot_extras())
        return dict(zip(self.possible_agents, rows, strict=True))
