"""The evaluation command end to end (short horizons), its files, and its errors."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from baselines.evaluate import main
from baselines.figures import FIGURE_NAMES
from baselines.metrics import METRIC_NAMES
from baselines.runs import RunSpec, execute
from hqp_env.planning import plan_waypoints
from hqp_env.scenarios import builtin_scenario

ROOT = Path(__file__).resolve().parents[2]
REQUIRED = (
    "reached_goal",
    "time_to_goal_s",
    "max_interdistance_error_s2_m",
    "rms_interdistance_error_s2_m",
    "final_heading_error_deg",
    "s1_duration_s",
    "min_clearance_m",
    "collisions",
    "max_pin_force_N",
    "max_slip_mps",
    "solver_failures",
    "median_control_step_us",
)


def _check_run_folder(folder: Path, controller: str) -> dict:
    for name in FIGURE_NAMES:
        assert (folder / name).stat().st_size > 1000, name
        assert (folder / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    metrics = json.loads((folder / "metrics.json").read_text())
    assert set(REQUIRED) <= set(metrics) and set(METRIC_NAMES) <= set(metrics)
    assert metrics["controller"] == controller
    assert metrics["median_control_step_us"] > 0
    return metrics


def test_the_paper_set_runs_end_to_end_and_writes_every_file(tmp_path, capsys):
    assert main(["--out", str(tmp_path), "--time-limit", "2", "--quiet"]) == 0
    runs = ["sim1_hqp", "sim1_leader_follower", "sim2_hqp", "experiment_hqp"]
    for run in runs:
        _check_run_folder(tmp_path / run, run.split("_", 1)[1])
    summary = (tmp_path / "summary.md").read_text()
    printed = capsys.readouterr().out
    for run in runs:
        assert f"| {run} |" in summary
    assert summary in printed
    assert "Fig. 7; max e_d ±0.018 m" in summary, "the paper's numbers sit beside the runs"
    assert "## Targets" in summary


def test_chosen_scenarios_and_controllers_run_every_pair(tmp_path):
    args = [
        "--scenario",
        "sim1",
        "--scenario",
        "u_trap",
        "--controller",
        "nullspace",
        "--controller",
        "weighted_qp",
        "--time-limit",
        "1",
        "--out",
        str(tmp_path),
        "--quiet",
        "--no-figures",
    ]
    assert main(args) == 0
    folders = sorted(path.name for path in tmp_path.iterdir() if path.is_dir())
    assert folders == [
        "sim1_nullspace",
        "sim1_weighted_qp",
        "u_trap_nullspace",
        "u_trap_weighted_qp",
    ]
    metrics = json.loads((tmp_path / "sim1_nullspace" / "metrics.json").read_text())
    assert metrics["simulated_time_s"] == pytest.approx(1.0)
    assert not (tmp_path / "sim1_nullspace" / "trajectories.png").exists()


def test_a_scenario_file_runs_in_a_subprocess(tmp_path):
    scenario_file = ROOT / "hqp_env" / "scenarios" / "data" / "sim1.yaml"
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "baselines.evaluate",
            "--scenario",
            str(scenario_file),
            "--controller",
            "leader_follower",
            "--time-limit",
            "1.5",
            "--out",
            str(tmp_path),
        ],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    _check_run_folder(tmp_path / "sim1_leader_follower", "leader_follower")
    assert "| sim1_leader_follower |" in done.stdout
    assert "runs" in done.stderr, "the progress bar goes to stderr"


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--scenario", "sim3"], "cannot resolve the scenario 'sim3'"),
        (["--controller", "pid"], "unknown controller 'pid'; choose one of hqp"),
        (["--time-limit", "-1"], "--time-limit must be a number of seconds > 0"),
        (["--monte-carlo", "0"], "--monte-carlo needs a count >= 1"),
        (["--monte-carlo", "2", "--scenario", "sim1"], "drop --scenario"),
    ],
)
def test_bad_input_exits_2_with_a_clear_message(tmp_path, capsys, args, message):
    assert main([*args, "--out", str(tmp_path), "--quiet"]) == 2
    assert message in capsys.readouterr().err


def test_a_bad_scenario_file_exits_2_naming_the_file(tmp_path, capsys):
    bad = tmp_path / "broken.yaml"
    bad.write_text("robots: [[0, 0, 0]]\nshape: [[0, 0]]\n")
    assert main(["--scenario", str(bad), "--out", str(tmp_path), "--quiet"]) == 2
    error = capsys.readouterr().err
    assert "broken.yaml" in error and "error:" in error


def test_unknown_planner_value_is_rejected_by_the_parser(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["--planner", "maybe"])
    assert exit_info.value.code == 2
    assert "invalid choice: 'maybe'" in capsys.readouterr().err


def test_the_planner_waypoints_are_tracked_before_the_goal():
    scenario = builtin_scenario("u_trap").with_changes(time_limit=3.0)
    first_waypoint = plan_waypoints(scenario)[0][0]
    result = execute(RunSpec(scenario, "hqp", planner=True))
    assert result.spec.name == "u_trap_hqp_planner"
    np.testing.assert_allclose(result.log.targets[0], [*first_waypoint, scenario.goals[0, 2]])
