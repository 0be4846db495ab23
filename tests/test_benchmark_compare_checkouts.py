"""benchmarks/compare_checkouts.py: its workers' figures and its error for a bad baseline."""

import importlib.util
from pathlib import Path

import pytest

_ROOT = Path(__file__).resolve().parents[1]
_SPEC = importlib.util.spec_from_file_location(
    "compare_checkouts", _ROOT / "benchmarks" / "compare_checkouts.py"
)
compare_checkouts = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(compare_checkouts)


def test_the_control_worker_times_both_kinds_of_step_of_this_checkout():
    figures = compare_checkouts.worker(_ROOT, "control", repeats=1)
    for name in compare_checkouts.FIGURES["control"]:
        assert 0.0 < figures[name] < 1e5, name
    assert figures["closed_p10"] <= figures["closed_median"]
    assert figures["qp_p10"] <= figures["qp_median"]
    assert figures["last_command_sum"] == repr(float(figures["last_command_sum"]))


def test_the_world_and_env_workers_run_this_checkouts_benchmarks():
    world = compare_checkouts.worker(_ROOT, "world", repeats=1)
    assert 0.0 < world["world_step"] < 1e5 and 0.0 < world["sense"] < 1e5
    env = compare_checkouts.worker(_ROOT, "env", repeats=1)
    assert 10.0 < env["steps_per_second"] < 1e6


def test_a_baseline_that_is_not_a_checkout_is_a_clear_error(tmp_path, capsys):
    with pytest.raises(SystemExit) as stopped:
        compare_checkouts.main(["--baseline", str(tmp_path)])
    assert stopped.value.code == 2
    assert "git worktree add" in capsys.readouterr().err
