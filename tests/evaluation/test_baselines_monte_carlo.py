"""Monte Carlo mode: seeded random scenarios per controller, bootstrap intervals from scipy."""

import json

import numpy as np
import pytest
from scipy.stats import bootstrap

from baselines.evaluate import main
from baselines.monte_carlo import MC_METRICS, bootstrap_interval, monte_carlo


def test_bootstrap_interval_is_scipys_bca_interval_of_the_mean():
    data = [0.1, 0.4, 0.35, 0.8, 0.2, 0.55]
    got = bootstrap_interval(data, seed=3)
    expected = bootstrap(
        (np.array(data),), np.mean, n_resamples=2000, method="BCa", rng=np.random.default_rng(3)
    ).confidence_interval
    assert got["mean"] == pytest.approx(np.mean(data))
    assert (got["low"], got["high"]) == pytest.approx((expected.low, expected.high))
    assert got["low"] < got["mean"] < got["high"]
    assert got["count"] == 6


def test_degenerate_samples_get_their_value_or_nothing():
    assert bootstrap_interval([2.0, 2.0, 2.0]) == {"mean": 2.0, "low": 2.0, "high": 2.0, "count": 3}
    assert bootstrap_interval([]) == {"mean": None, "low": None, "high": None, "count": 0}
    success = bootstrap_interval([1.0, 1.0, 0.0, 1.0])
    assert success["mean"] == 0.75 and 0.0 <= success["low"] <= 0.75 <= success["high"] <= 1.0


def test_monte_carlo_runs_the_same_seeds_for_every_controller():
    report = monte_carlo(["hqp", "nullspace"], 2, seed_start=5, time_limit=2.0, progress=False)
    assert report["seeds"] == [5, 6]
    for entry in report["controllers"].values():
        assert [run["seed"] for run in entry["runs"]] == [5, 6]
        assert set(entry["summary"]) == {label for label, _ in MC_METRICS}
        success = entry["summary"]["success_rate"]
        assert success["mean"] == 0.0, "2 s is too short to reach a goal"
        assert entry["summary"]["time_to_goal_s"]["count"] == 0
        clearance = entry["summary"]["min_clearance_m"]
        values = [run["min_clearance_m"] for run in entry["runs"]]
        assert clearance["mean"] == pytest.approx(np.mean(values))
        assert clearance["low"] <= clearance["mean"] <= clearance["high"]


def test_the_command_writes_the_json_and_the_table(tmp_path, capsys):
    args = [
        "--monte-carlo",
        "2",
        "--controller",
        "hqp",
        "--time-limit",
        "1",
        "--out",
        str(tmp_path),
        "--quiet",
    ]
    assert main(args) == 0
    report = json.loads((tmp_path / "monte_carlo.json").read_text())
    assert list(report["controllers"]) == ["hqp"]
    table = (tmp_path / "monte_carlo.md").read_text()
    assert "| hqp |" in table and "bootstrap CI" in table
    assert table in capsys.readouterr().out
