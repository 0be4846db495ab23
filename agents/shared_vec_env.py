"""The PettingZoo parallel env as an SB3 VecEnv whose slots are robots: one shared policy.

:class:`SharedPolicyVecEnv` runs ``copies`` parallel envs of n robots in this process and
shows SB3 one slot per robot: ``num_envs = copies · n``, slot ``c · n + i`` being robot i of
copy c. Every slot observes its robot's local observation and acts with its robot's
(a_v, a_ω); each step of a copy applies its n actions together (one control period) and gives
every slot of it the team's reward. So one PPO policy, trained on every robot's experience,
is executed decentralised on each robot's own observation.

What SuperSuit's ``pettingzoo_env_to_vec_env_v1`` + ``concat_vec_envs_v1`` do not do, and
this does:

- **Time limits.** When an episode ends by truncation (the time limit) and not by a true
  end, every slot's info has ``TimeLimit.truncated = True`` and the ``terminal_observation``,
  so PPO bootstraps the value of the cut-off state instead of treating it as terminal.
- **Seeding.** :meth:`seed` (which ``PPO(..., seed=k)`` calls) seeds copy c's next reset with
  k + c, as the centralised trainer seeds env c; later resets, the automatic ones at an
  episode's end among them, continue each copy's generator.

Rendering gives one frame per copy (:meth:`get_images`), not one per slot.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvStepReturn

from hqp_env.envs import TransportParallelEnv

__all__ = ["SharedPolicyVecEnv"]


class SharedPolicyVecEnv(VecEnv):
    """One VecEnv slot per robot of ``len(env_fns)`` parallel envs (module doc).

    Args:
        env_fns: functions that each build one :class:`~hqp_env.envs.TransportParallelEnv`;
            every env must have the same robot count and spaces.

    Raises:
        ValueError: for no env, or envs whose robot counts or spaces differ.
    """

    def __init__(self, env_fns: Sequence[Callable[[], TransportParallelEnv]]) -> None:
        if not env_fns:
            raise ValueError("SharedPolicyVecEnv needs at least one env function")
        self.envs = [make() for make in env_fns]
        first = self.envs[0]
        self.agents = list(first.possible_agents)
        self.team_size = len(self.agents)
        agent = self.agents[0]
        for env in self.envs[1:]:
            if (
                env.possible_agents != self.agents
                or env.observation_space(agent) != first.observation_space(agent)
                or env.action_space(agent) != first.action_space(agent)
            ):
                raise ValueError(
                    "every env of a SharedPolicyVecEnv must have the same robots and spaces; "
                    f"got {env.possible_agents} against {self.agents}"
                )
        self._actions: np.ndarray | None = None
        super().__init__(
            len(self.envs) * self.team_size,
            first.observation_space(self.agents[0]),
            first.action_space(self.agents[0]),
        )

    def seed(self, seed: int | None = None) -> list[int | None]:
        """Seed copy c's next reset with ``seed + c`` (a random base for ``None``)."""
        if seed is None:
            seed = int(np.random.default_rng().integers(np.iinfo(np.uint32).max))
        self._seeds = [seed + copy for copy in range(len(self.envs)) for _ in self.agents]
        return self._seeds

    def reset(self) -> np.ndarray:
        """Reset every copy and observe every slot.

        The seeds of :meth:`seed` and the options of :meth:`set_options` serve this reset
        only.
        """
        rows = []
        for copy, env in enumerate(self.envs):
            first = copy * self.team_size
            observations, infos = env.reset(seed=self._seeds[first], options=self._options[first])
            rows.append(self._stacked(observations))
            for index, agent in enumerate(self.agents):
                self.reset_infos[first + index] = infos[agent]
        self._reset_seeds()
        self._reset_options()
        return np.concatenate(rows)

    def step_async(self, actions: np.ndarray) -> None:
        """Keep the slots' actions, (num_envs, 2), for :meth:`step_wait`."""
        self._actions = np.asarray(actions).reshape(self.num_envs, -1)

    def step_wait(self) -> VecEnvStepReturn:
        """Step every copy one control period; a copy whose episode ended is reset.

        Returns:
            observations (num_envs, d), rewards (num_envs,), dones (num_envs,) and one info
            per slot, with ``terminal_observation`` and ``TimeLimit.truncated`` at an end.
        """
        if self._actions is None:
            raise RuntimeError("step_wait() without step_async(actions)")
        n = self.team_size
        observations = np.empty((self.num_envs, *self.observation_space.shape), np.float32)
        rewards = np.empty(self.num_envs, np.float32)
        dones = np.zeros(self.num_envs, bool)
        infos: list[dict[str, Any]] = []
        for copy, env in enumerate(self.envs):
            team = self._actions[copy * n : (copy + 1) * n]
            step = env.step(dict(zip(self.agents, team, strict=True)))
            next_observations, team_rewards, terminations, truncations, agent_infos = step
            slots = slice(copy * n, (copy + 1) * n)
            observations[slots] = self._stacked(next_observations)
            rewards[slots] = [team_rewards[agent] for agent in self.agents]
            slot_infos = [dict(agent_infos[agent]) for agent in self.agents]
            terminated = any(terminations.values())
            if terminated or any(truncations.values()):
                dones[slots] = True
                for index, info in enumerate(slot_infos):
                    info["terminal_observation"] = observations[copy * n + index].copy()
                    info["TimeLimit.truncated"] = not terminated
                reset_observations, reset_infos = env.reset()  # the copy's generator goes on
                observations[slots] = self._stacked(reset_observations)
                for index, agent in enumerate(self.agents):
                    self.reset_infos[copy * n + index] = reset_infos[agent]
            infos.extend(slot_infos)
        self._actions = None
        return observations, rewards, dones, infos

    def close(self) -> None:
        """Close every copy."""
        for env in self.envs:
            env.close()

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        """The attribute of the copy behind each slot of ``indices``."""
        return [getattr(self._env_of(slot), attr_name) for slot in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        """Set the attribute on the copies behind the slots of ``indices``."""
        for slot in self._get_indices(indices):
            setattr(self._env_of(slot), attr_name, value)

    def env_method(
        self, method_name: str, *method_args: Any, indices: Any = None, **method_kwargs: Any
    ) -> list[Any]:
        """Call the method once per copy behind the slots of ``indices``.

        Returns:
            One result per slot: its copy's.
        """
        slots = list(self._get_indices(indices))
        copies = dict.fromkeys(slot // self.team_size for slot in slots)  # in order, once each
        for copy in copies:
            copies[copy] = getattr(self.envs[copy], method_name)(*method_args, **method_kwargs)
        return [copies[slot // self.team_size] for slot in slots]

    def get_images(self) -> list[np.ndarray | None]:
        """Each copy's frame (``render_mode="rgb_array"``), once per copy."""
        return [env.render() for env in self.envs]

    def env_is_wrapped(self, wrapper_class: type, indices: Any = None) -> list[bool]:
        """False for every slot: the copies are PettingZoo envs, not Gymnasium wrappers."""
        return [False for _ in self._get_indices(indices)]

    def _env_of(self, slot: int) -> TransportParallelEnv:
        return self.envs[slot // self.team_size]

    def _stacked(self, observations: dict[str, np.ndarray]) -> np.ndarray:
        return np.stack([observations[agent] for agent in self.agents])
