"""Seeded evaluation episodes of a policy, and their summary.

A policy here is any function from an observation to an action. :func:`run_episodes` plays
episode k from ``env.reset(seed=seed + k)`` to its end, so two policies run on the same
seeds meet the same scenarios (``scenario="random"`` draws them from the reset seed) and the
same localisation noise. :func:`summarise` reduces the episodes to the figures of
:class:`PolicyMetrics`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import gymnasium as gym
import numpy as np

__all__ = [
    "EpisodeStats",
    "Policy",
    "PolicyMetrics",
    "run_episode",
    "run_episodes",
    "summarise",
    "zero_policy",
]

Policy = Callable[[np.ndarray], np.ndarray]
"""An observation to an action of the env's action space."""


@dataclass(frozen=True)
class EpisodeStats:
    """One episode's figures.

    Attributes:
        seed: the reset seed.
        success: the last goal was reached.
        episode_return: sum of the rewards.
        steps: control periods played.
        end_time: simulated time at the end [s].
        mean_formation_error: mean over the periods of the true ||d - d*|| [m].
        max_formation_error: its largest value [m].
        max_pin_force: largest payload pin force of any robot [N] (0 unmounted).
        cost: sum of the safety cost (periods with a contact or a formation breach).
        mean_pin_force: time-mean over the mounted periods of the team's mean pin force
            mean_i F_i [N] (0 if never mounted).
        p95_pin_force: 95th percentile of the robots' pin forces F_i over the mounted
            periods and the robots [N] (0 if never mounted).
        collided: some period had a contact.
    """

    seed: int
    success: bool
    episode_return: float
    steps: int
    end_time: float
    mean_formation_error: float
    max_formation_error: float
    max_pin_force: float
    cost: float
    mean_pin_force: float
    p95_pin_force: float
    collided: bool


@dataclass(frozen=True)
class PolicyMetrics:
    """A policy's figures over seeded episodes.

    Attributes:
        episodes: episode count.
        success_rate: fraction of episodes that reached the last goal.
        mean_return: mean episode return.
        mean_time_to_goal: mean end time of the successful episodes [s] (None: none).
        mean_formation_error: mean of the episodes' mean ||d - d*|| [m].
        max_formation_error: largest ||d - d*|| of any episode [m].
        max_pin_force: largest pin force of any episode [N].
        cost_sum: safety cost summed over the episodes (contact or breach periods).
        mean_pin_force: mean over the episodes of their mean pin force [N]
            (:attr:`EpisodeStats.mean_pin_force`).
        p95_pin_force: mean over the episodes of their 95th-percentile pin force [N].
        collision_episodes: episodes with a contact.
    """

    episodes: int
    success_rate: float
    mean_return: float
    mean_time_to_goal: float | None
    mean_formation_error: float
    max_formation_error: float
    max_pin_force: float
    cost_sum: float
    mean_pin_force: float
    p95_pin_force: float
    collision_episodes: int


def run_episode(env: gym.Env, policy: Policy, seed: int) -> EpisodeStats:
    """Play one episode of ``policy`` from ``env.reset(seed=seed)``.

    ``env`` must be a :class:`~hqp_env.envs.TransportEnv` (possibly wrapped): the pin forces
    are read from its simulation's readout.
    """
    observation, _ = env.reset(seed=seed)
    readout_owner = env.unwrapped.core
    episode_return, cost, collided = 0.0, 0.0, False
    errors: list[float] = []
    forces: list[np.ndarray] = []
    while True:
        observation, reward, terminated, truncated, info = env.step(policy(observation))
        episode_return += float(reward)
        cost += info["cost"]
        collided = collided or info["collided"]
        errors.append(info["formation_error"])
        pins = readout_owner.simulation.world.readout.pin_forces
        if pins is not None:
            forces.append(np.array(pins))
        if terminated or truncated:
            table = np.array(forces) if forces else np.zeros((1, 1))
            return EpisodeStats(
                seed=seed,
                success=bool(info["is_success"]),
                episode_return=episode_return,
                steps=len(errors),
                end_time=float(info["time"]),
                mean_formation_error=float(np.mean(errors)),
                max_formation_error=float(np.max(errors)),
                max_pin_force=float(table.max()),
                cost=cost,
                mean_pin_force=float(table.mean()),
                p95_pin_force=float(np.percentile(table, 95)),
                collided=collided,
            )


def zero_policy(env: gym.Env) -> Policy:
    """The policy that always plays a = 0: the HQP alone in the residual modes."""
    zero = np.zeros(env.action_space.shape, dtype=env.action_space.dtype)
    return lambda _: zero


def run_episodes(env: gym.Env, policy: Policy, episodes: int, seed: int) -> list[EpisodeStats]:
    """Episodes k = 0 .. episodes - 1 of ``policy``, episode k from seed ``seed + k``."""
    return [run_episode(env, policy, seed + k) for k in range(episodes)]


def summarise(episodes: list[EpisodeStats]) -> PolicyMetrics:
    """The :class:`PolicyMetrics` of some episodes.

    Raises:
        ValueError: for no episodes.
    """
    if not episodes:
        raise ValueError("no episodes to summarise; evaluate at least one episode")
    successes = [episode.end_time for episode in episodes if episode.success]
    return PolicyMetrics(
        episodes=len(episodes),
        success_rate=len(successes) / len(episodes),
        mean_return=float(np.mean([episode.episode_return for episode in episodes])),
        mean_time_to_goal=float(np.mean(successes)) if successes else None,
        mean_formation_error=float(np.mean([e.mean_formation_error for e in episodes])),
        max_formation_error=max(episode.max_formation_error for episode in episodes),
        max_pin_force=max(episode.max_pin_force for episode in episodes),
        cost_sum=float(sum(episode.cost for episode in episodes)),
        mean_pin_force=float(np.mean([episode.mean_pin_force for episode in episodes])),
        p95_pin_force=float(np.mean([episode.p95_pin_force for episode in episodes])),
        collision_episodes=sum(episode.collided for episode in episodes),
    )
