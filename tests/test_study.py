"""The study's plan: which runs it has, the command each trains with, what counts as done."""

import json
import os
import sys
from pathlib import Path

import pytest

from agents import study
from agents.study import METHODS, RLLIB_PYTHON, StudyRun


def test_the_plan_has_every_method_and_seed_in_the_training_order():
    runs = study.study_runs()
    assert len(runs) == sum(sum(methods.values()) for methods in study.STUDY.values())
    groups = [(run.env_id, run.method) for run in runs]
    assert groups == sorted(groups, key=study.TRAINING_ORDER.index)  # whole groups, in order
    misc = "hqp_env/TransportMiscalibrated-v0"
    assert [r.seed for r in runs if (r.env_id, r.method) == (misc, "shared")] == [0, 1, 2]
    assert {run.method for run in runs} == set(METHODS)


def test_each_method_trains_with_its_own_command():
    misc = "hqp_env/TransportMiscalibrated-v0"
    centralised = study._command(StudyRun(misc, "direct", 1), None)
    assert centralised[:3] == [sys.executable, "-m", "agents.train_ppo"]
    assert centralised[centralised.index("--action-mode") + 1] == "direct"
    assert "--eval-freq" in centralised and "--timesteps" not in centralised  # the YAML's
    shared = study._command(StudyRun(misc, "shared", 0), 1000)
    assert shared[2] == "agents.train_shared" and shared[-2:] == ["--timesteps", "1000"]
    rllib = study._command(StudyRun(misc, "rllib", 2), None)
    assert rllib[:3] == [str(RLLIB_PYTHON), "-m", "agents.train_rllib"]
    assert rllib[rllib.index("--timesteps") + 1] == str(METHODS["rllib"].timesteps)
    assert "--eval-freq" not in rllib  # RLlib has no EvalCallback


def test_a_run_is_done_when_its_policy_is_committed(tmp_path, monkeypatch):
    monkeypatch.setattr(study, "RESULTS", tmp_path)
    run = StudyRun("hqp_env/TransportMiscalibrated-v0", "rllib", 0)
    assert run in study.missing_runs()
    (tmp_path / run.task / "rllib" / "seed0" / "checkpoint").mkdir(parents=True)
    assert run not in study.missing_runs()
    assert run.policy == tmp_path / run.task / "rllib" / "seed0" / "checkpoint"
    assert StudyRun(run.env_id, "shared", 0).policy.name == "model.zip"


def test_rllib_runs_need_the_rllib_venv(tmp_path, monkeypatch):
    monkeypatch.setattr(study, "RESULTS", tmp_path)
    monkeypatch.setattr(study, "RLLIB_PYTHON", Path(tmp_path / "no-venv" / "python"))
    with pytest.raises(FileNotFoundError, match="make rllib"):
        study.train(jobs=1)


def test_train_can_be_limited_to_some_methods(tmp_path, monkeypatch):
    monkeypatch.setattr(study, "RESULTS", tmp_path)
    chosen = study.missing_runs(["gain_residual_1m", "rllib"])
    assert {run.method for run in chosen} == {"gain_residual_1m", "rllib"}
    assert len(chosen) == sum(
        study.STUDY[t].get(m, 0) for t in study.STUDY for m in ("gain_residual_1m", "rllib")
    )
    long_run = next(run for run in chosen if run.method == "gain_residual_1m")
    command = study._command(long_run, None)
    assert command[command.index("--timesteps") + 1] == "1000000"
    assert command[command.index("--action-mode") + 1] == "gain_residual"
    assert "--env-kwarg" not in command


def test_a_method_passes_its_env_keywords_to_the_trainer(tmp_path, monkeypatch):
    monkeypatch.setattr(study, "RESULTS", tmp_path)
    run = study.missing_runs(["gain_residual_pin3"])[0]
    command = study._command(run, None)
    assert command[command.index("--env-kwarg") + 1] == "pin_force_weight=3"
    assert command[command.index("--timesteps") + 1] == "500000"


def test_an_unknown_method_is_a_clear_error(capsys):
    with pytest.raises(SystemExit):
        study.main(["train", "--methods", "gain_residual", "no_such_method"])
    assert "--methods: unknown no_such_method" in capsys.readouterr().err


def test_a_summary_is_kept_while_its_policy_is_the_same_whatever_the_file_times(tmp_path):
    model = tmp_path / "model.zip"
    model.write_bytes(b"weights")
    summary = tmp_path / "summary.json"
    record = {"episodes": 50, "policy_sha256": study.policy_digest(model)}
    summary.write_text(json.dumps(record))
    os.utime(summary, (0, 0))  # older than the model, as a fresh clone may leave it
    assert study._up_to_date(summary, 50, model)
    assert not study._up_to_date(summary, 20, model)
    model.write_bytes(b"retrained")
    assert not study._up_to_date(summary, 50, model)


def test_a_checkpoint_folder_digest_sees_every_file_and_its_name(tmp_path):
    folder = tmp_path / "checkpoint"
    (folder / "learner").mkdir(parents=True)
    (folder / "learner" / "state.pkl").write_bytes(b"a")
    (folder / "config.json").write_bytes(b"{}")
    first = study.policy_digest(folder)
    (folder / "learner" / "state.pkl").write_bytes(b"b")
    second = study.policy_digest(folder)
    (folder / "learner" / "state.pkl").rename(folder / "learner" / "other.pkl")
    assert len({first, second, study.policy_digest(folder)}) == 3
