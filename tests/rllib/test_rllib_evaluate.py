"""agents.evaluate_policy evaluates an RLlib checkpoint folder: the policy, the HQP, the oracle."""

import json

import pytest

pytest.importorskip(
    "ray", reason="needs the rllib extra: install with make rllib; run by make test-rllib"
)

from agents.evaluate_policy import main

METRICS = ("success_rate", "mean_time_to_goal", "mean_pin_force", "max_pin_force", "cost_sum")


def test_evaluation_of_a_checkpoint_writes_the_three_policies(trained, tmp_path):
    run, _ = trained
    out = tmp_path / "e.json"
    argv = ["--model", str(run.checkpoint), "--episodes", "1", "--seed", "100000"]
    code = main([*argv, "--out", str(out), "--env-kwarg", "time_limit=3"])
    assert code == 0
    report = json.loads(out.read_text())
    for name in ("policy", "hqp", "oracle"):
        assert set(METRICS) <= set(report[name]), name
