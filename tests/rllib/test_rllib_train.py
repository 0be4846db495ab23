"""agents.train_rllib: one iteration, the checkpoint and its config.json, resume, the CLI."""

import json

import pytest

pytest.importorskip(
    "ray", reason="needs the rllib extra: install with make rllib; run by make test-rllib"
)

from agents.rllib_config import CHECKPOINT_NAME, read_checkpoint_config
from agents.train_rllib import run_command

ENV_KWARGS = ["--env-kwarg", "time_limit=3"]
TINY_PPO = ["--train-batch-size", "64", "--minibatch-size", "32", "--num-epochs", "1"]


def test_one_iteration_writes_the_checkpoint_and_its_config(trained):
    run, out = trained
    checkpoint = out / CHECKPOINT_NAME
    assert run.checkpoint == checkpoint
    assert run.iterations == 1
    assert run.env_steps >= 64  # the sampled env-step counter advanced by one train batch
    assert (checkpoint / "rllib_checkpoint.json").is_file()
    assert (checkpoint / "learner_group" / "learner" / "rl_module" / "shared").is_dir()
    inside = json.loads((checkpoint / "config.json").read_text())
    assert inside == json.loads((out / "config.json").read_text())
    assert inside["agent"] == "rllib"
    assert inside["env_id"] == "hqp_env/TransportMiscalibrated-v0"
    assert inside["env_kwargs"] == {
        "action_mode": "residual",
        "action_scale": [0.2, 0.7],
        "time_limit": 3,
    }
    assert inside["privileged"] is False
    assert (inside["seed"], inside["timesteps"]) == (3, 64)
    assert inside["ppo"]["train_batch_size"] == 64
    assert inside["ppo"]["use_kl_loss"] is False and inside["ppo"]["vf_clip_param"] is None
    assert {"ray", "torch", "gymnasium", "pettingzoo"} <= set(inside["versions"])
    assert read_checkpoint_config(checkpoint) == inside


def test_resume_continues_the_counter_to_the_new_budget(trained, tmp_path):
    run, _ = trained
    target = run.env_steps + 1
    out = tmp_path / "resumed"
    resumed = run_command(
        ["--resume", str(run.checkpoint), "--timesteps", str(target), "--out", str(out)]
    )
    assert resumed.iterations == 1
    assert resumed.env_steps >= target > run.env_steps
    config = read_checkpoint_config(out / CHECKPOINT_NAME)
    assert config["timesteps"] == target
    assert config["env_kwargs"] == {
        "action_mode": "residual",
        "action_scale": [0.2, 0.7],
        "time_limit": 3,
    }
    assert config["ppo"]["train_batch_size"] == 64


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--lr", "-1"], "lr must be"),
        (["--gamma", "1.5"], "gamma must be"),
        (["--minibatch-size", "4096"], "minibatch_size (4096) must be <="),
        (["--env-id", "hqp_env/Nope-v0"], "unknown env id"),
        (["--env-kwarg", "action_mode=direct"], "--action-mode"),
        (["--env-kwarg", "no_such_keyword=1"], "no_such_keyword"),
        (["--seed", "4999", "--num-env-runners", "1"], "seed + num_env_runners"),
        (["--num-cpus", "0"], "--num-cpus"),
    ],
)
def test_bad_options_exit_with_code_2(argv, message, tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_info:
        run_command([*argv, "--out", str(tmp_path / "out"), "--timesteps", "1"])
    assert exit_info.value.code == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_an_output_folder_that_is_not_a_checkpoint_is_not_replaced(tmp_path, capsys):
    (tmp_path / "checkpoint").mkdir()
    (tmp_path / "checkpoint" / "notes.txt").write_text("mine")
    with pytest.raises(SystemExit) as exit_info:
        run_command(["--out", str(tmp_path), "--timesteps", "1"])
    assert exit_info.value.code == 2
    assert "is not an RLlib checkpoint" in capsys.readouterr().err
    assert (tmp_path / "checkpoint" / "notes.txt").read_text() == "mine"


def test_resume_rejects_settings_and_non_checkpoints(trained, tmp_path, capsys):
    run, _ = trained
    with pytest.raises(SystemExit) as exit_info:
        run_command(["--resume", str(run.checkpoint), "--lr", "1e-3", *ENV_KWARGS, *TINY_PPO])
    assert exit_info.value.code == 2
    assert "keeps its checkpoint's settings" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exit_info:
        run_command(["--resume", str(tmp_path)])
    assert exit_info.value.code == 2
    assert "rllib_checkpoint.json" in capsys.readouterr().err


def test_the_checkpoint_is_saved_on_the_way(ray_session, tmp_path, capsys):
    out = tmp_path / "run"
    argv = ["--timesteps", "128", "--out", str(out), "--checkpoint-every", "1"]
    run = run_command([*argv, *ENV_KWARGS, *TINY_PPO])
    assert run.iterations == 2
    printed = capsys.readouterr().out
    assert printed.count("checkpoint at 64 env steps") == 1  # after the first iteration
    assert read_checkpoint_config(run.checkpoint)["timesteps"] == 128
