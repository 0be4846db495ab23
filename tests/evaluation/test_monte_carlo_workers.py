"""Monte Carlo in local worker processes: the serial run's files, and the errors of the flags."""

import json
import os

import pytest

from baselines.evaluate import main
from baselines.parallel import THREAD_VARIABLES, ray_available


def test_two_workers_write_the_serial_runs_files(tiny_monte_carlo):
    environment = {name: os.environ.get(name) for name in THREAD_VARIABLES}
    serial, serial_table = tiny_monte_carlo("serial")
    two, two_table = tiny_monte_carlo("two", "--workers", "2")
    assert serial["seeds"] == [4, 5, 6]
    assert [run["seed"] for run in two["controllers"]["weighted_qp"]["runs"]] == [4, 5, 6]
    assert two == serial
    assert json.dumps(two) == json.dumps(serial), "same keys in the same order, same bits"
    assert serial_table == two_table
    assert {name: os.environ.get(name) for name in THREAD_VARIABLES} == environment


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--monte-carlo", "2", "--workers", "0"], "--workers needs a count >= 1"),
        (["--monte-carlo", "2", "--workers", "-3"], "got -3"),
        (
            ["--monte-carlo", "2", "--workers", "2", "--ray-address", "auto"],
            "--workers (local processes) and --ray-address (Ray tasks) exclude each other",
        ),
        (["--workers", "2"], "add --monte-carlo N, or drop them"),
        (["--scenario", "sim1", "--ray-address", "auto"], "add --monte-carlo N"),
    ],
)
def test_bad_parallel_flags_exit_2_with_a_clear_message(tmp_path, capsys, args, message):
    assert main([*args, "--out", str(tmp_path), "--quiet"]) == 2
    assert message in capsys.readouterr().err
    assert not any(tmp_path.iterdir()), "refused before any run"


@pytest.mark.skipif(ray_available(), reason="ray is importable here: the rllib venv")
def test_ray_address_without_ray_points_to_the_rllib_venv(tmp_path, capsys):
    assert main(["--monte-carlo", "2", "--ray-address", "auto", "--out", str(tmp_path)]) == 2
    error = capsys.readouterr().err
    assert "--ray-address needs ray" in error
    assert "make rllib" in error and ".venv-rllib/bin/python -m baselines.evaluate" in error
