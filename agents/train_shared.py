"""Train one PPO policy shared by every robot: ``python -m agents.train_shared``.

Usage::

    python -m agents.train_shared --seed 0 --out runs/shared/seed0
    python -m agents.evaluate_policy --model runs/shared/seed0/model.zip --episodes 50

Centralised training of a decentralised policy with parameter sharing: every robot of the
PettingZoo parallel env (:func:`hqp_env.transport_v0.parallel_env`, built from the id's
keywords with ``pettingzoo.make("parallel", id, ...)``) is one slot of an SB3 VecEnv
(:class:`~agents.shared_vec_env.SharedPolicyVecEnv`), so one PPO policy learns from every
robot's experience and acts for each robot from that robot's local observation alone. The
default id, ``hqp_env/TransportMiscalibrated-v0``, gives the parallel env that task's plant
(wheel-radius ratios 1.10, 0.90, 1.05, 0.95), history and reward (pin-force weight 1, time
penalty 0.2 per second).

It has the options, toolkit and outputs of :mod:`agents.train_ppo` (YAML hyperparameters,
here ``agents/hyperparams/ppo_shared.yml``; VecNormalize; the EvalCallback on the validation
seeds, counting every robot's episode; checkpoints and ``--resume``; tensorboard; a
progress bar; ``model.zip``, ``vecnormalize.pkl`` and ``config.json`` with ``"agent":
"shared"`` under ``--out``), with two differences of counting:

- ``--timesteps``, ``--eval-freq``, ``--checkpoint-freq`` and ``--warmup-steps`` count team
  steps, one per control period, as for the centralised trainer; SB3 counts one step per
  robot, so its logs, and the checkpoints' names, show n times as many;
- ``--n-steps`` is per slot: a rollout has n_steps × n_envs × n robot steps.

The episodes' ends are marked as SB3 expects: a timeout is a truncation (bootstrapped), not a
true end. ``PPO.load`` unpickles: load only files you trust.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

from agents import train_ppo

__all__ = ["main"]


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command; return its exit code (2, with a message, for bad input)."""
    return train_ppo.main(argv, agent="shared")


if __name__ == "__main__":
    sys.exit(main())
