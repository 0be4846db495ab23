"""The evaluation command: runs controllers through scenarios and reproduces the paper.

Usage::

    python -m baselines.evaluate --out results                    # the paper's set
    python -m baselines.evaluate --scenario sim2 --controller nullspace --out results
    python -m baselines.evaluate --scenario my_mission.yaml --controller hqp --planner on
    python -m baselines.evaluate --monte-carlo 20 --controller hqp --controller weighted_qp
    python -m baselines.evaluate --monte-carlo 200 --workers 2
    .venv-rllib/bin/python -m baselines.evaluate --monte-carlo 2000 --ray-address auto
    python -m baselines.evaluate --scenario sim2 --video docs/images/sim2_hqp.gif

Without ``--scenario`` and ``--controller`` it runs the paper's set (:data:`PAPER_SET`): Sim I
with the HQP and the leader-follower, Sim II and the experiment with the HQP. ``--scenario``
and ``--controller`` may be repeated (every pair is run); alone, ``--scenario`` runs the HQP
and ``--controller`` the paper's three scenarios. Each run writes ``DIR/<run>/metrics.json``
and four figures (:mod:`baselines.figures`); at the end ``DIR/summary.md``, the table of the
runs beside the paper's numbers and the targets they allow to check, is written and printed.
``--monte-carlo N`` runs the controllers (all four by default) over N random scenarios instead
and writes ``DIR/monte_carlo.json`` and ``DIR/monte_carlo.md``. Exit code 2, with a message,
for bad input.

``--workers K`` runs the Monte Carlo runs (scenario x controller) in K local processes, one
BLAS thread each (default: serially in this process). ``--ray-address ADDR`` runs them as Ray
tasks instead, where ray is importable (the rllib venv: ``make rllib``, then
``.venv-rllib/bin/python -m baselines.evaluate ...``): ``auto`` or ``HOST:6379`` joins a running
cluster (``ray start --head`` on one machine, ``ray start --address=HEAD:6379`` on the others,
each with this package installed), ``local`` starts a Ray on this machine for the command and
shuts it down after. Not both at once. For the same seeds the files are those of a serial
run, except each run's wall-clock ``median_control_step_us`` (:mod:`baselines.parallel`).

``--video PATH`` also writes an animation of the run, drawn by the project's renderer
(:class:`~hqp_env.rendering.render.TransportRenderer`, headless): a looping GIF or WebP, chosen by
PATH's suffix (``.gif`` or ``.webp``; any other is refused before a run starts), 400 x 300
pixels, 10 frames per simulated second played in real time, at most 300 frames (a longer
mission plays faster; :mod:`baselines.video`). With a single run the animation is PATH; with
several, every run gets its own file named after it, ``<PATH's stem>_<run><suffix>`` beside
PATH (``--video demo.gif`` over the paper's set writes ``demo_sim1_hqp.gif``,
``demo_sim1_leader_follower.gif``, ``demo_sim2_hqp.gif`` and ``demo_experiment_hqp.gif``).
Not with ``--monte-carlo``.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from pathlib import Path

from tqdm import tqdm

from baselines.monte_carlo import monte_carlo, monte_carlo_table, write_monte_carlo
from baselines.paper import PAPER_SET
from baselines.parallel import ray_available
from baselines.registry import CONTROLLER_NAMES
from baselines.runs import RunResult, RunSpec, execute, write_run
from baselines.summary import markdown_summary
from baselines.video import VideoRecorder, check_video_path, video_paths
from hqp_env.scenarios import Scenario, resolve_scenario

__all__ = ["build_parser", "evaluate", "main", "paper_specs"]

_PAPER_SCENARIOS = tuple(dict.fromkeys(scenario for scenario, _ in PAPER_SET))


def build_parser() -> argparse.ArgumentParser:
    """The command-line interface of the module docstring."""
    parser = argparse.ArgumentParser(
        prog="python -m baselines.evaluate",
        description="Run transport controllers through scenarios; reproduce the paper's runs.",
    )
    parser.add_argument(
        "--scenario",
        action="append",
        metavar="NAME_OR_FILE",
        help="built-in name (sim1, sim2, experiment, u_trap), 'random' or a .yaml/.json file; "
        "repeatable",
    )
    parser.add_argument(
        "--controller",
        action="append",
        metavar="NAME",
        help=f"one of {', '.join(CONTROLLER_NAMES)}; repeatable",
    )
    parser.add_argument("--out", default="results", type=Path, help="output folder")
    parser.add_argument(
        "--planner",
        choices=("on", "off"),
        default="off",
        help="track the planner's waypoints (hqp_env.planning) before every goal",
    )
    parser.add_argument(
        "--time-limit",
        type=float,
        metavar="SECONDS",
        help="cut every mission after this simulated time (a short horizon)",
    )
    parser.add_argument(
        "--monte-carlo", type=int, metavar="N", help="run N seeded random scenarios instead"
    )
    parser.add_argument("--seed-start", type=int, default=0, help="first Monte Carlo seed")
    parser.add_argument(
        "--workers",
        type=int,
        metavar="K",
        help="run the Monte Carlo runs in K local processes (default: serially, in this one)",
    )
    parser.add_argument(
        "--ray-address",
        metavar="ADDR",
        help="run the Monte Carlo runs as Ray tasks (rllib venv): 'auto' or HOST:6379 joins a "
        "running cluster, 'local' starts a Ray on this machine",
    )
    parser.add_argument("--no-figures", action="store_true", help="write metrics only")
    parser.add_argument(
        "--video",
        type=Path,
        metavar="PATH",
        help="also write an animation of the run, a GIF or WebP by PATH's suffix (.gif, .webp; "
        "400x300, 10 fps of simulated time, at most 300 frames); with several runs, one file "
        "per run, PATH's stem followed by _<run>, beside PATH",
    )
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    return parser


def paper_specs(*, planner: bool = False, time_limit: float | None = None) -> list[RunSpec]:
    """The paper's runs (:data:`~baselines.paper.PAPER_SET`)."""
    return [
        RunSpec(_limited(resolve_scenario(scenario), time_limit), controller, planner)
        for scenario, controller in PAPER_SET
    ]


def _limited(scenario: Scenario, time_limit: float | None) -> Scenario:
    return scenario if time_limit is None else scenario.with_changes(time_limit=time_limit)


def _requested_specs(args: argparse.Namespace) -> list[RunSpec]:
    planner = args.planner == "on"
    if args.scenario is None and args.controller is None:
        return paper_specs(planner=planner, time_limit=args.time_limit)
    names = args.scenario if args.scenario is not None else list(_PAPER_SCENARIOS)
    controllers = args.controller if args.controller is not None else ["hqp"]
    scenarios = [_limited(resolve_scenario(name), args.time_limit) for name in names]
    return [RunSpec(s, c, planner) for s in scenarios for c in controllers]


def evaluate(
    specs: Sequence[RunSpec],
    out_dir: Path,
    *,
    figures: bool = True,
    progress: bool = True,
    video: Path | None = None,
) -> list[RunResult]:
    """Run every spec, write its folder, then ``out_dir / "summary.md"``.

    Args:
        specs: the runs.
        out_dir: the output folder.
        figures: whether to write each run's figures.
        progress: whether to show a progress bar.
        video: the animation's file (``--video``, the module docstring): with one spec that
            file, with several one per run (:func:`~baselines.video.video_paths`).

    Returns:
        The results, in the order of ``specs``.

    Raises:
        ValueError: for a video suffix other than ``.gif`` or ``.webp`` (before any run).
    """
    out_dir = Path(out_dir)
    videos = [None] * len(specs) if video is None else video_paths(video, [s.name for s in specs])
    out_dir.mkdir(parents=True, exist_ok=True)
    results = []
    with tqdm(list(zip(specs, videos, strict=True)), desc="runs", disable=not progress) as bar:
        for spec, path in bar:
            bar.set_postfix_str(spec.name)
            recorder = None if path is None else VideoRecorder(spec.scenario)
            result = execute(spec, on_period=recorder)
            write_run(result, out_dir, figures=figures)
            if recorder is not None:
                recorder.save(path)
            results.append(result)
    (out_dir / "summary.md").write_text(markdown_summary(results), encoding="utf-8")
    return results


def _checked(args: argparse.Namespace) -> None:
    """Raise ValueError for arguments argparse cannot check itself."""
    for name in args.controller or ():
        if name not in CONTROLLER_NAMES:
            raise ValueError(
                f"unknown controller {name!r}; choose one of {', '.join(CONTROLLER_NAMES)}"
            )
    if args.video is not None:
        check_video_path(args.video)
        if args.monte_carlo is not None:
            raise ValueError("--video animates the evaluation runs; drop it with --monte-carlo")
    if args.time_limit is not None and not (math.isfinite(args.time_limit) and args.time_limit > 0):
        raise ValueError(f"--time-limit must be a number of seconds > 0, got {args.time_limit}")
    if args.monte_carlo is not None:
        if args.monte_carlo < 1:
            raise ValueError(f"--monte-carlo needs a count >= 1, got {args.monte_carlo}")
        if args.scenario is not None:
            raise ValueError("--monte-carlo draws its own scenarios; drop --scenario")
        if args.planner == "on":
            raise ValueError("--monte-carlo runs without the planner; drop --planner on")
    _checked_backend(args)


def _checked_backend(args: argparse.Namespace) -> None:
    """Raise ValueError for bad ``--workers`` / ``--ray-address`` arguments."""
    if args.workers is None and args.ray_address is None:
        return
    if args.monte_carlo is None:
        raise ValueError(
            "--workers and --ray-address run the Monte Carlo runs in parallel; add "
            "--monte-carlo N, or drop them"
        )
    if args.workers is not None and args.workers < 1:
        raise ValueError(
            f"--workers needs a count >= 1 (1 runs serially in this process), got {args.workers}"
        )
    if args.workers is not None and args.ray_address is not None:
        raise ValueError(
            "--workers (local processes) and --ray-address (Ray tasks) exclude each other; "
            "give one of them"
        )
    if args.ray_address is not None and not ray_available():
        raise ValueError(
            "--ray-address needs ray, which this Python cannot import: build the rllib venv "
            "with `make rllib` and run `.venv-rllib/bin/python -m baselines.evaluate ...`"
        )


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command; returns the exit code (0, or 2 for bad input)."""
    args = build_parser().parse_args(argv)
    try:
        _checked(args)
        if args.monte_carlo is not None:
            report = monte_carlo(
                args.controller or list(CONTROLLER_NAMES),
                args.monte_carlo,
                seed_start=args.seed_start,
                time_limit=args.time_limit,
                progress=not args.quiet,
                workers=args.workers,
                ray_address=args.ray_address,
            )
            write_monte_carlo(report, args.out)
            print(monte_carlo_table(report))
            return 0
        specs = _requested_specs(args)
        results = evaluate(
            specs,
            args.out,
            figures=not args.no_figures,
            progress=not args.quiet,
            video=args.video,
        )
    except ValueError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    except ConnectionError as error:
        print(
            f"error: no Ray cluster at --ray-address {args.ray_address} ({error}); start one "
            "with `ray start --head`, or use --ray-address local for a Ray on this machine",
            file=sys.stderr,
        )
        return 2
    print(markdown_summary(results))
    print(f"results written to {args.out}/")
    if args.video is not None:
        for path in video_paths(args.video, [spec.name for spec in specs]):
            print(f"animation written to {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
