"""A decentralised team seen as one Gymnasium env, to evaluate per-robot policies.

:class:`TeamEnv` wraps a :class:`~hqp_env.envs.TransportParallelEnv`: its observation is the
stack of the robots' local observations, (n, d), and its action the robots' actions
concatenated in robot order, (2n,), with the parallel env's team reward and robot_0's info
(every robot's info is the team's). :func:`shared_actor` turns a per-robot policy into a
policy of this env, so the evaluation episodes of :mod:`agents.episodes` run a shared
policy (SB3's or RLlib's) robot by robot on each robot's own observation. Reset with the same
seed, the parallel env draws the same scenario, plant and noise as ``gym.make`` of the same
id and keywords, so the HQP and the oracle of the centralised env meet the same episodes.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from hqp_env.envs import TransportParallelEnv
from hqp_env.envs.core import TransportCore

__all__ = ["TeamEnv", "shared_actor"]


class TeamEnv(gym.Env):
    """The robots of a parallel env as one env: stacked observations, joined actions.

    Args:
        env: the parallel env (closed with this one).
    """

    def __init__(self, env: TransportParallelEnv) -> None:
        self.env = env
        self.agents = list(env.possible_agents)
        local = env.observation_space(self.agents[0])
        n = len(self.agents)
        self.observation_space = spaces.Box(
            np.broadcast_to(local.low, (n, *local.shape)),
            np.broadcast_to(local.high, (n, *local.shape)),
            dtype=local.dtype,
        )
        self.action_space = spaces.Box(-1.0, 1.0, (2 * n,), np.float32)
        self.metadata = env.metadata
        self.render_mode = env.render_mode

    @property
    def core(self) -> TransportCore:
        """The parallel env's episode core (what :func:`agents.episodes.run_episode` reads)."""
        return self.env.core

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset the parallel env; the robots' observations stacked in robot order."""
        observations, infos = self.env.reset(seed=seed, options=options)
        return self._stacked(observations), infos[self.agents[0]]

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Robot i acts with ``action[2i : 2i + 2]``; the team's reward and outcome."""
        team = np.asarray(action, dtype=np.float32).reshape(len(self.agents), 2)
        observations, rewards, terminations, truncations, infos = self.env.step(
            dict(zip(self.agents, team, strict=True))
        )
        first = self.agents[0]
        return (
            self._stacked(observations),
            float(rewards[first]),
            bool(terminations[first]),
            bool(truncations[first]),
            infos[first],
        )

    def render(self) -> Any:
        """The parallel env's frame."""
        return self.env.render()

    def close(self) -> None:
        """Close the parallel env."""
        self.env.close()

    def _stacked(self, observations: dict[str, np.ndarray]) -> np.ndarray:
        return np.stack([observations[agent] for agent in self.agents])


def shared_actor(act: Callable[[np.ndarray], np.ndarray]) -> Callable[[np.ndarray], np.ndarray]:
    """A :class:`TeamEnv` policy from a per-robot one.

    Args:
        act: the robots' local observations, (n, d), to their actions, (n, 2) (one policy
            applied to every row).

    Returns:
        The stacked observations to the joined action, (2n,).
    """
    return lambda observations: np.asarray(act(observations), dtype=np.float32).reshape(-1)
