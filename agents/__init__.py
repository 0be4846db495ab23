"""Residual reinforcement learning on top of the HQP transport controller.

- :mod:`agents.train_ppo`: ``python -m agents.train_ppo`` trains a stable-baselines3 PPO
  policy whose action is a residual on the HQP's command (:func:`~agents.train_ppo.train`).
- :mod:`agents.evaluate_policy`: ``python -m agents.evaluate_policy`` runs a trained policy
  and the HQP alone on the same seeded episodes (:func:`~agents.evaluate_policy.evaluate_policy`).
- :mod:`agents.config`: the run's settings (:class:`~agents.config.TrainConfig`).
- :mod:`agents.episodes`: seeded episodes of any policy and their figures.
- :mod:`agents.envs`: single-threaded environment factories for training.

The modules import stable-baselines3 and torch (the ``rl`` extra); import them directly.
"""
