"""The residual-RL study behind the README's table (``make rl-results``).

Usage::

    python -m agents.study train --jobs 2        # every missing seed, two runs side by side
    python -m agents.study train --methods rllib # only the missing seeds of these methods
    python -m agents.study evaluate --episodes 50
    python -m agents.study report
    python -m agents.study all                   # the three in turn

The study (:data:`STUDY`) trains, at the same budget per run (the hyperparameter file's
``n_timesteps``), on the training seeds fixed in advance (0, 1, 2, ...):

- on ``hqp_env/TransportMiscalibrated-v0``: residual PPO (5 seeds), gain-residual PPO
  (``gain_residual``: a residual proportional to the HQP's command, 5 seeds), safe-residual PPO
  (3 seeds) and plain PPO (``direct``, 3 seeds), and one residual policy shared by every
  robot, trained with SB3 (``shared``, :mod:`agents.train_shared`, 3 seeds; ``shared_gain``,
  the same in ``gain_residual`` mode, 3 seeds) and with RLlib
  (``rllib``, :mod:`agents.train_rllib`, 3 seeds at 100k team steps, in the RLlib venv of
  ``make rllib``);
- on ``hqp_env/TransportRandomPlant-v0``: residual and gain-residual PPO (5 seeds each), and
  gain-residual PPO at 1M steps (``gain_residual_1m``, 5 seeds), and gain-residual PPO at
  500k steps trained with ``pin_force_weight=3`` (``gain_residual_pin3``, 5 seeds).

**train** runs the method's trainer (:data:`METHODS`) for every (task, method, seed) whose
``results/rl/<task>/<method>/seed<k>/model.zip`` (an RLlib run: ``checkpoint/``) is
missing, logging under ``runs/study/`` (git-ignored), and as each run ends copies its small
artifacts to the results folder: the final ``model.zip``, ``vecnormalize.pkl``,
``config.json`` and ``evaluations.npz`` (the EvalCallback's validation curve; an RLlib run
has none), or an RLlib run's checkpoint folder. So a study cut short keeps every finished
seed, and the next call trains only what is missing. No run is ever trained with a
privileged observation.

**evaluate** runs every committed policy, and once per task the HQP alone and the radius
oracle, on ``--episodes`` test episodes from seed 100000 (:data:`~agents.config.TEST_SEED`),
disjoint from the training and validation seeds, and writes ``summary.json`` beside each
policy and ``references.json`` per task.

**report** aggregates across seeds with rliable: the interquartile mean (IQM) and its 95 %
stratified-bootstrap interval of each method's mean pin force as a fraction of the HQP's
on the same episodes, with the success rate, time to goal, p95 and max pin force and the
safety cost, the HQP and the oracle beside; it writes ``results/rl/summary.json`` and
``summary.md`` and the learning curves ``docs/rl/curves_<task>.png`` (IQM over seeds of the
validation pin force against env steps, with its 95 % band).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import shutil
import subprocess
import sys
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from agents.config import TEST_SEED
from hqp_env.world.specs import check_count

__all__ = [
    "METHODS",
    "RESULTS",
    "STUDY",
    "Method",
    "StudyRun",
    "main",
    "missing_runs",
    "policy_digest",
    "study_runs",
]

RESULTS = Path("results/rl")
"""The committed results: one folder per task, method and seed."""
LOGS = Path("runs/study")
"""The runs' full output (checkpoints, tensorboard, monitors; git-ignored)."""
ARTIFACTS = ("model.zip", "vecnormalize.pkl", "config.json", "evaluations.npz")
"""What is copied from a finished run into its results folder."""

STUDY: dict[str, dict[str, int]] = {
    "hqp_env/TransportMiscalibrated-v0": {
        "residual": 5,
        "gain_residual": 5,
        "safe_residual": 3,
        "direct": 3,
        "shared": 3,
        "shared_gain": 3,
        "rllib": 3,
    },
    "hqp_env/TransportRandomPlant-v0": {
        "residual": 5,
        "gain_residual": 5,
        "gain_residual_1m": 5,
        "gain_residual_pin3": 5,
    },
}
"""Task → method → number of training seeds (0, 1, ...)."""


@dataclass(frozen=True)
class Method:
    """How a method of the study trains.

    Attributes:
        module: the training command's module.
        action_mode: its ``--action-mode``.
        rllib: it runs in the RLlib venv (:data:`RLLIB_PYTHON`), its policy a checkpoint
            folder.
        timesteps: its budget in team steps; ``None``: its hyperparameter file's.
        env_kwargs: ``key=value`` env keywords passed as ``--env-kwarg``, over the
            hyperparameter file's.
    """

    module: str
    action_mode: str
    rllib: bool = False
    timesteps: int | None = None
    env_kwargs: tuple[str, ...] = ()


METHODS = {
    "residual": Method("agents.train_ppo", "residual"),
    "gain_residual": Method("agents.train_ppo", "gain_residual"),
    "gain_residual_1m": Method("agents.train_ppo", "gain_residual", timesteps=1_000_000),
    "gain_residual_pin3": Method(
        "agents.train_ppo", "gain_residual", timesteps=500_000, env_kwargs=("pin_force_weight=3",)
    ),
    "safe_residual": Method("agents.train_ppo", "safe_residual"),
    "direct": Method("agents.train_ppo", "direct"),
    "shared": Method("agents.train_shared", "residual"),
    "shared_gain": Method("agents.train_shared", "gain_residual"),
    "rllib": Method("agents.train_rllib", "residual", rllib=True, timesteps=100_000),
}
"""The methods: the centralised policies in their four action modes (the gain residual also
at 1M steps, ``gain_residual_1m``: its random-plant curves were still falling at the YAML's
300k; and at 500k steps trained with three times the pin-force weight, ``gain_residual_pin3``:
the same physical metrics judge it), and one residual policy shared by every robot, with SB3
(additive and gain residual) and with RLlib (at 100k team steps: RLlib samples several times
slower here)."""
RLLIB_PYTHON = Path(".venv-rllib/bin/python")
"""The RLlib venv's interpreter (``make rllib``)."""
RLLIB_CHECKPOINT = "checkpoint"
"""An RLlib run's checkpoint folder, in its output folder and in its results folder."""
TRAINING_ORDER = (
    ("hqp_env/TransportMiscalibrated-v0", "residual"),
    ("hqp_env/TransportRandomPlant-v0", "residual"),
    ("hqp_env/TransportMiscalibrated-v0", "gain_residual"),
    ("hqp_env/TransportRandomPlant-v0", "gain_residual"),
    ("hqp_env/TransportMiscalibrated-v0", "shared_gain"),
    ("hqp_env/TransportMiscalibrated-v0", "safe_residual"),
    ("hqp_env/TransportMiscalibrated-v0", "direct"),
    ("hqp_env/TransportMiscalibrated-v0", "shared"),
    ("hqp_env/TransportMiscalibrated-v0", "rllib"),
    ("hqp_env/TransportRandomPlant-v0", "gain_residual_1m"),
    ("hqp_env/TransportRandomPlant-v0", "gain_residual_pin3"),
)
"""The order the groups are trained in: the residual policies first."""
EVAL_FREQ = 25_000
"""Env steps between the EvalCallback's validation evaluations (the learning curves' points)."""
EVAL_EPISODES = 10
"""Validation episodes per evaluation."""


@dataclass(frozen=True)
class StudyRun:
    """One training run of the study.

    Attributes:
        env_id: the task.
        method: a key of :data:`METHODS`.
        seed: the training seed.
    """

    env_id: str
    method: str
    seed: int

    @property
    def task(self) -> str:
        """The env id without its namespace (``TransportMiscalibrated-v0``)."""
        return self.env_id.split("/")[-1]

    @property
    def results(self) -> Path:
        """``results/rl/<task>/<method>/seed<k>``."""
        return RESULTS / self.task / self.method / f"seed{self.seed}"

    @property
    def logs(self) -> Path:
        """``runs/study/<task>/<method>/seed<k>``."""
        return LOGS / self.task / self.method / f"seed{self.seed}"

    @property
    def policy(self) -> Path:
        """The committed policy: ``model.zip``, or an RLlib run's checkpoint folder."""
        name = RLLIB_CHECKPOINT if METHODS[self.method].rllib else "model.zip"
        return self.results / name


def study_runs() -> list[StudyRun]:
    """Every run of :data:`STUDY`, in :data:`TRAINING_ORDER` (a cut study has whole groups)."""
    runs = [
        StudyRun(env_id, method, seed)
        for env_id, methods in STUDY.items()
        for method, seeds in methods.items()
        for seed in range(seeds)
    ]
    return sorted(runs, key=lambda run: (TRAINING_ORDER.index((run.env_id, run.method)), run.seed))


def missing_runs(methods: Sequence[str] | None = None) -> list[StudyRun]:
    """The runs whose final model is not in the results folder yet (of ``methods``: all)."""
    runs = study_runs()
    if methods is not None:
        runs = [run for run in runs if run.method in methods]
    return [run for run in runs if not run.policy.exists()]


def _command(run: StudyRun, timesteps: int | None) -> list[str]:
    method = METHODS[run.method]
    python = str(RLLIB_PYTHON) if method.rllib else sys.executable
    command = [python, "-m", method.module, "--env-id", run.env_id]
    command += ["--action-mode", method.action_mode, "--seed", str(run.seed)]
    command += ["--out", str(run.logs)]
    if not method.rllib:
        command += ["--final-eval-episodes", "0", "--eval-freq", str(EVAL_FREQ)]
        command += ["--eval-episodes", str(EVAL_EPISODES)]
    budget = timesteps if timesteps is not None else method.timesteps
    if budget is not None:
        command += ["--timesteps", str(budget)]
    for item in method.env_kwargs:
        command += ["--env-kwarg", item]
    return command


def _collect(run: StudyRun) -> None:
    """Copy a finished run's artifacts into its results folder (the policy last)."""
    run.results.mkdir(parents=True, exist_ok=True)
    for name in sorted(ARTIFACTS, key=lambda name: name == "model.zip"):
        source = run.logs / name
        if source.is_file():
            shutil.copy2(source, run.results / name)
    if METHODS[run.method].rllib:
        shutil.copytree(run.logs / RLLIB_CHECKPOINT, run.results / RLLIB_CHECKPOINT)


def _finished(run: StudyRun) -> bool:
    """Whether a run's output folder holds its final policy."""
    name = RLLIB_CHECKPOINT if METHODS[run.method].rllib else "model.zip"
    return (run.logs / name).exists()


def train(
    jobs: int, timesteps: int | None = None, methods: Sequence[str] | None = None
) -> list[StudyRun]:
    """Train every missing run (of ``methods``: all), ``jobs`` at a time; return those that failed.

    Each run's stdout and stderr go to ``runs/study/<task>/<method>/seed<k>.log``.
    """
    pending = missing_runs(methods)
    if any(METHODS[run.method].rllib for run in pending) and not RLLIB_PYTHON.is_file():
        raise FileNotFoundError(
            f"the RLlib runs need {RLLIB_PYTHON}: build the RLlib venv with `make rllib`"
        )
    failed: list[StudyRun] = []
    active: dict[subprocess.Popen, tuple[StudyRun, float]] = {}
    environment = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
    while pending or active:
        while pending and len(active) < jobs:
            run = pending.pop(0)
            run.logs.parent.mkdir(parents=True, exist_ok=True)
            log = run.logs.with_suffix(".log").open("w")
            process = subprocess.Popen(
                _command(run, timesteps), stdout=log, stderr=subprocess.STDOUT, env=environment
            )
            active[process] = (run, time.perf_counter())
            print(f"started {run.task} {run.method} seed {run.seed}", flush=True)
        time.sleep(2.0)
        for process in [process for process in active if process.poll() is not None]:
            run, start = active.pop(process)
            if process.returncode == 0 and _finished(run):
                _collect(run)
                print(
                    f"finished {run.task} {run.method} seed {run.seed} in "
                    f"{time.perf_counter() - start:.0f} s",
                    flush=True,
                )
            else:
                failed.append(run)
                print(
                    f"FAILED {run.task} {run.method} seed {run.seed} (exit "
                    f"{process.returncode}); see {run.logs.with_suffix('.log')}",
                    flush=True,
                )
    return failed


def policy_digest(policy: Path) -> str:
    """SHA-256 of a policy: a ``model.zip``'s bytes, or an RLlib checkpoint folder's files.

    A folder's digest covers each file's path within it and its bytes, in sorted order.
    """
    digest = hashlib.sha256()
    files = sorted(p for p in policy.rglob("*") if p.is_file()) if policy.is_dir() else [policy]
    for path in files:
        if policy.is_dir():
            digest.update(path.relative_to(policy).as_posix().encode() + b"\0")
        digest.update(path.read_bytes())
    return digest.hexdigest()


def _up_to_date(summary: Path, episodes: int, policy: Path | None = None) -> bool:
    """Whether ``summary`` exists, holds ``episodes`` test episodes and is of ``policy``.

    A run's summary records its policy's :func:`policy_digest`, so a retrained policy is
    evaluated again, and a fresh clone (whatever its files' times) evaluates nothing twice.
    """
    if not summary.is_file():
        return False
    record = json.loads(summary.read_text())
    if policy is not None and record.get("policy_sha256") != policy_digest(policy):
        return False
    return record.get("episodes") == episodes


def evaluate(episodes: int) -> None:
    """Evaluate every committed policy and, once per task, the HQP and the oracle.

    A summary already written for the same episode count and policy is kept.
    """
    from agents.envs import make_env
    from agents.episodes import run_episodes, summarise, zero_policy
    from baselines.oracle import RadiusOracle

    for env_id in STUDY:
        task = env_id.split("/")[-1]
        if _up_to_date(RESULTS / task / "references.json", episodes):
            continue
        env = make_env(env_id)
        references = {
            "episodes": episodes,
            "seed": TEST_SEED,
            "hqp": run_episodes(env, zero_policy(env), episodes, TEST_SEED),
            "oracle": run_episodes(env, RadiusOracle(env), episodes, TEST_SEED),
        }
        env.close()
        record = {
            "env_id": env_id,
            "episodes": episodes,
            "seed": TEST_SEED,
            **{
                name: {
                    "metrics": asdict(summarise(references[name])),
                    "episodes": [asdict(e) for e in references[name]],
                }
                for name in ("hqp", "oracle")
            },
        }
        (RESULTS / task).mkdir(parents=True, exist_ok=True)
        (RESULTS / task / "references.json").write_text(json.dumps(record, indent=2) + "\n")
        print(f"{task}: HQP and oracle on {episodes} test episodes", flush=True)
    for run in study_runs():
        if not run.policy.exists() or _up_to_date(
            run.results / "summary.json", episodes, run.policy
        ):
            continue
        if METHODS[run.method].rllib:
            summary = _rllib_summary(run, episodes)
        else:
            summary = _summary(run, episodes)
        (run.results / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
        print(f"evaluated {run.task} {run.method} seed {run.seed}", flush=True)


def _summary(run: StudyRun, episodes: int) -> dict[str, Any]:
    """The test episodes of an SB3 policy, centralised or shared by the robots."""
    from agents.config import load_run_config
    from agents.episodes import run_episodes
    from agents.evaluate_policy import load_policy, policy_env

    config = load_run_config(run.policy)
    env = policy_env(config.env_id, config.environment_kwargs, config.agent)
    policy_runs = run_episodes(env, load_policy(run.policy, env), episodes, TEST_SEED)
    env.close()
    return _summary_record(run, config.privileged, config.timesteps, episodes, policy_runs)


def _rllib_summary(run: StudyRun, episodes: int) -> dict[str, Any]:
    """The test episodes of an RLlib checkpoint.

    agents.evaluate_policy plays them in the RLlib venv (it needs ray).
    """
    from agents.episodes import EpisodeStats

    if not RLLIB_PYTHON.is_file():
        raise FileNotFoundError(
            f"evaluating {run.policy} needs {RLLIB_PYTHON}: build it with `make rllib`"
        )
    out = run.logs / "test_evaluation.json"
    command = [str(RLLIB_PYTHON), "-m", "agents.evaluate_policy", "--model", str(run.policy)]
    command += ["--episodes", str(episodes), "--seed", str(TEST_SEED), "--out", str(out)]
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
    evaluation = json.loads(out.read_text())
    record = json.loads((run.policy / "config.json").read_text())
    policy_runs = [EpisodeStats(**episode) for episode in evaluation["policy_episodes"]]
    return _summary_record(
        run, bool(record["privileged"]), int(record["timesteps"]), episodes, policy_runs
    )


def _summary_record(
    run: StudyRun, privileged: bool, timesteps: int, episodes: int, policy_runs: list
) -> dict[str, Any]:
    """A run's ``summary.json``: its settings, its metrics and each episode's pin force."""
    from agents.episodes import summarise

    return {
        "env_id": run.env_id,
        "method": run.method,
        "seed": run.seed,
        "privileged": privileged,
        "timesteps": timesteps,
        "episodes": episodes,
        "test_seed": TEST_SEED,
        "policy_sha256": policy_digest(run.policy),
        "metrics": asdict(summarise(policy_runs)),
        "episode_mean_pin_forces": [e.mean_pin_force for e in policy_runs],
    }


def build_parser() -> argparse.ArgumentParser:
    """The command-line interface of the module docstring."""
    parser = argparse.ArgumentParser(prog="python -m agents.study", description=__doc__)
    parser.add_argument("stage", choices=("train", "evaluate", "report", "all"))
    parser.add_argument("--jobs", type=int, default=2, help="training runs side by side")
    parser.add_argument("--episodes", type=int, default=50, help="test episodes per policy")
    parser.add_argument(
        "--timesteps", type=int, help="training steps per run (default: the YAML's budget)"
    )
    parser.add_argument(
        "--methods",
        nargs="+",
        metavar="METHOD",
        help=f"train only these methods' missing seeds, of {', '.join(METHODS)} (default: all)",
    )
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the stage(s); return the exit code (1 if a training run failed)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        jobs = check_count(args.jobs, "--jobs", 1)
        episodes = check_count(args.episodes, "--episodes", 1)
        if args.timesteps is not None:
            check_count(args.timesteps, "--timesteps", 1)
    except ValueError as error:
        parser.error(str(error))
    unknown = sorted(set(args.methods or ()) - set(METHODS))
    if unknown:
        parser.error(
            f"--methods: unknown {', '.join(unknown)}; the methods are {', '.join(METHODS)}"
        )
    failed: list[StudyRun] = []
    if args.stage in ("train", "all"):
        failed = train(jobs, args.timesteps, args.methods)
    if args.stage in ("evaluate", "all"):
        evaluate(episodes)
    if args.stage in ("report", "all"):
        from agents.study_report import write_report

        write_report(RESULTS, Path("docs/rl"))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
