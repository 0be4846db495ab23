"""Monte Carlo as Ray tasks (--ray-address): the serial run's files, bit for bit."""

import json

import pytest

pytest.importorskip(
    "ray", reason="needs the rllib extra: install with make rllib; run by make test-rllib"
)

from baselines.evaluate import main

WALL_CLOCK = "median_control_step_us"
# 3 scenarios x 2 controllers, 4 s each: the mounting and some carrying (S2) in every run.
TINY = ["--monte-carlo", "3", "--seed-start", "4", "--time-limit", "4", "--quiet"]
CONTROLLERS = ["--controller", "hqp", "--controller", "weighted_qp"]


def without_wall_clock(report: dict) -> dict:
    """The report without each run's wall-clock step time, the one key that may differ."""
    for entry in report["controllers"].values():
        for run in entry["runs"]:
            assert run.pop(WALL_CLOCK) > 0
    return report


def test_ray_tasks_write_the_serial_runs_files(ray_session, tmp_path):
    import ray

    assert main([*TINY, *CONTROLLERS, "--out", str(tmp_path / "serial")]) == 0
    # "local" with the session's Ray already initialised: the tasks run on it, left running.
    on_ray_args = ["--ray-address", "local", "--out", str(tmp_path / "ray")]
    assert main([*TINY, *CONTROLLERS, *on_ray_args]) == 0
    assert ray.is_initialized()
    serial, on_ray = (
        without_wall_clock(json.loads((tmp_path / out / "monte_carlo.json").read_text()))
        for out in ("serial", "ray")
    )
    assert [run["seed"] for run in on_ray["controllers"]["weighted_qp"]["runs"]] == [4, 5, 6]
    assert on_ray == serial
    assert json.dumps(on_ray) == json.dumps(serial), "same keys in the same order, same bits"
    tables = [(tmp_path / out / "monte_carlo.md").read_text() for out in ("serial", "ray")]
    assert tables[0] == tables[1]
