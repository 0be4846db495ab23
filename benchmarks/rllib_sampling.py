"""Sampling throughput of RLlib PPO on the transport env with 1 and with 2 env runners.

Run (in the rllib venv, ``make rllib``, on an otherwise idle machine)::

    OPENBLAS_NUM_THREADS=1 .venv-rllib/bin/python benchmarks/rllib_sampling.py

For each count of remote env runners it builds the PPO of :mod:`agents.train_rllib` (the
default task, ``hqp_env/TransportMiscalibrated-v0``, one shared policy, one env per runner),
runs one training iteration as a warm-up (Ray actors, imports, piqp set-ups), then
``--iterations`` timed ones, and prints per count:

- sampling: team (env) steps per second of RLlib's own sampling call,
  ``synchronous_parallel_sample``, run on its own for one train batch (what PPO's
  ``training_step`` runs before it learns), summed over the runners;
- iteration: team steps per second of whole ``Algorithm.train()`` calls, sampling and
  learning in turn (PPO does not overlap them).

A team step is one control period of the whole team (n robots, one shared module). On a
2-core machine, 2 runners and the driver's learner compete for the cores: expect little
gain from the second runner there. ``--batch`` and ``--iterations`` are small by default;
``--time-limit`` shortens episodes (more resets per batch).
"""

from __future__ import annotations

import argparse
import time

import ray
from ray.rllib.execution.rollout_ops import synchronous_parallel_sample

from agents.rllib_setup import ppo_config, register_transport_env
from agents.train_rllib import build_parser, config_from_args, sampled_steps

RUNNERS = (1, 2)


def sampling_rate(algo, steps: int) -> float:
    """Team steps per second of one synchronous sampling call of ``steps`` team steps."""
    start = time.perf_counter()
    episodes, _ = synchronous_parallel_sample(  # with metrics: every runner's episodes
        worker_set=algo.env_runner_group,
        max_env_steps=steps,
        _uses_new_env_runners=True,
        _return_metrics=True,
    )
    elapsed = time.perf_counter() - start
    sampled = sum(episode.env_steps() for episode in episodes)
    return sampled / elapsed


def iteration_rate(algo) -> float:
    """Team steps per second of one ``algo.train()`` call."""
    before = sampled_steps(algo)
    start = time.perf_counter()
    algo.train()
    elapsed = time.perf_counter() - start
    return (sampled_steps(algo) - before) / elapsed


def measure(runners: int, batch: int, iterations: int, env_kwargs: dict) -> tuple[float, float]:
    """Mean sampling and iteration throughputs [team steps/s] with ``runners`` env runners."""
    options = ["--num-env-runners", str(runners), "--train-batch-size", str(batch)]
    options += ["--minibatch-size", str(min(256, batch))]
    options += [f"--env-kwarg={key}={value}" for key, value in env_kwargs.items()]
    config = config_from_args(build_parser().parse_args(options))  # the trainer's defaults
    algo = ppo_config(config).build_algo()
    try:
        algo.train()  # warm-up
        sampling = [sampling_rate(algo, batch) for _ in range(iterations)]
        whole = [iteration_rate(algo) for _ in range(iterations)]
    finally:
        algo.stop()
    return sum(sampling) / iterations, sum(whole) / iterations


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--batch", type=int, default=2048, help="team steps per train batch")
    parser.add_argument("--iterations", type=int, default=2, help="timed iterations per count")
    parser.add_argument("--time-limit", type=float, help="episode length [s] (default: the id's)")
    args = parser.parse_args()
    if args.batch < 1 or args.iterations < 1:
        parser.error("--batch and --iterations must be >= 1")
    if args.time_limit is not None and args.time_limit <= 0:
        parser.error(f"--time-limit must be > 0 s, got {args.time_limit}")
    env_kwargs = {} if args.time_limit is None else {"time_limit": args.time_limit}
    ray.init(num_cpus=max(RUNNERS), include_dashboard=False)
    register_transport_env()
    try:
        rows = [(n, *measure(n, args.batch, args.iterations, env_kwargs)) for n in RUNNERS]
    finally:
        ray.shutdown()
    print(f"{'env runners':>11} {'sampling [steps/s]':>19} {'iteration [steps/s]':>20}")
    for runners, sampling, whole in rows:
        print(f"{runners:>11} {sampling:>19.0f} {whole:>20.0f}")
    print(
        f"team (env) steps per second, mean of {args.iterations} timed iterations of "
        f"{args.batch} team steps after a warm-up; RLlib PPO, one shared policy"
    )


if __name__ == "__main__":
    main()
