"""The residual PPO scripts: a tiny training run, the saved model, the evaluation, the CLIs."""

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch
from stable_baselines3 import PPO

from agents import evaluate_policy as evaluate_cli
from agents import train_ppo
from agents.config import TrainConfig, load_run_config, parse_env_kwargs
from agents.envs import make_env
from agents.evaluate_policy import evaluate_policy

ROOT = Path(__file__).resolve().parents[1]
TINY = {
    "scenario": "sim1",
    "timesteps": 256,
    "n_envs": 1,
    "n_steps": 128,
    "batch_size": 64,
    "n_epochs": 2,
    "env_kwargs": {"time_limit": 2.0},
    "eval_episodes": 1,
}
RANDOM_SHORT = {"scenario": "random", "n_robots": 4, "action_mode": "residual", "time_limit": 3.0}


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    config = TrainConfig(out=str(tmp_path_factory.mktemp("tiny")), **TINY)
    return config, train_ppo.train(config, log_to_stdout=False)


def read_csv(path, skip=0):
    with path.open() as handle:
        for _ in range(skip):
            handle.readline()
        return list(csv.DictReader(handle))


def test_tiny_training_writes_model_config_and_logs(tiny_run):
    config, run = tiny_run
    out = Path(config.out)
    assert run.model_path == out / "model.zip" and run.model_path.is_file()
    assert load_run_config(run.model_path) == config
    record = json.loads((out / "config.json").read_text())
    assert record["gym_make"] == {"id": config.env_id, **config.environment_kwargs}
    assert record["ppo"]["policy_kwargs"]["log_std_init"] == -2.0
    progress = read_csv(out / "progress.csv")
    assert [int(row["time/total_timesteps"]) for row in progress] == [128, 256]
    episodes = read_csv(out / "monitor" / "0.monitor.csv", skip=1)  # first line: JSON header
    assert episodes and {"r", "l", "t", "is_success", "goals_reached"} <= set(episodes[0])
    assert all(int(row["l"]) <= 40 for row in episodes)  # time_limit 2 s at dt 0.05 s
    evaluation = json.loads((out / "evaluation.json").read_text())
    assert evaluation["policy"]["episodes"] == evaluation["hqp"]["episodes"] == 1
    assert "| HQP alone" in (out / "evaluation.md").read_text()


def test_n_robots_reaches_the_environment_only_for_random_scenarios():
    fixed = TrainConfig(scenario="sim2", n_robots=5).environment_kwargs
    assert "n_robots" not in fixed
    env = make_env("hqp_env/Transport-v0", **fixed)
    assert env.action_space.shape == (12,)  # sim2's six robots
    assert TrainConfig(scenario="random", n_robots=5).environment_kwargs["n_robots"] == 5


def test_saved_model_loads_and_acts_in_the_action_space(tiny_run):
    config, run = tiny_run
    model = PPO.load(run.model_path, device="cpu")
    env = make_env(config.env_id, **config.environment_kwargs)
    observation, _ = env.reset(seed=3)
    action, _ = model.predict(observation, deterministic=True)
    assert action.shape == env.action_space.shape == (8,)
    assert env.action_space.contains(action.astype(np.float32))
    assert torch.allclose(model.policy.log_std, torch.full((8,), -2.0), atol=0.1)


def test_zero_policy_evaluates_exactly_as_the_hqp(tiny_run):
    _, run = tiny_run
    model = PPO.load(run.model_path, device="cpu")
    trained = evaluate_policy(model, "hqp_env/Transport-v0", RANDOM_SHORT, episodes=2, seed=5)
    assert trained.policy.mean_return != trained.hqp.mean_return  # the residual acts
    with torch.no_grad():
        model.policy.action_net.weight.zero_()
        model.policy.action_net.bias.zero_()
    zero = evaluate_policy(model, "hqp_env/Transport-v0", RANDOM_SHORT, episodes=2, seed=5)
    assert zero.policy == zero.hqp
    assert zero.policy_episodes == zero.hqp_episodes
    assert zero.hqp == trained.hqp  # the same seeded episodes every time
    first, second = zero.hqp_episodes
    assert (first.seed, second.seed) == (5, 6)
    assert first.episode_return != second.episode_return  # two different random scenarios


def test_direct_mode_is_compared_with_the_hqp_in_residual_mode(tiny_run):
    _, run = tiny_run
    model = PPO.load(run.model_path, device="cpu")
    kwargs = {**RANDOM_SHORT, "action_mode": "direct", "time_limit": 1.0}
    evaluation = evaluate_policy(model, "hqp_env/Transport-v0", kwargs, episodes=1, seed=5)
    assert evaluation.hqp_action_mode == "residual"
    assert evaluation.hqp.mean_return > evaluation.policy.mean_return  # near-zero direct: stop


def test_evaluation_refuses_an_env_of_other_spaces(tiny_run):
    _, run = tiny_run
    model = PPO.load(run.model_path, device="cpu")
    with pytest.raises(ValueError, match="robot count and obstacle_slots"):
        evaluate_policy(model, "hqp_env/Transport-v0", {**RANDOM_SHORT, "n_robots": 5})


def test_env_kwargs_are_yaml_values():
    parsed = parse_env_kwargs(
        ["time_limit=20", "action_scale=[0.2, 0.5]", "terminate_on_collision=false", "x=sim2"]
    )
    assert parsed == {
        "time_limit": 20,
        "action_scale": [0.2, 0.5],
        "terminate_on_collision": False,
        "x": "sim2",
    }


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        (["--action-mode", "hover"], "action mode must be one of residual, direct"),
        (["--timesteps", "-5"], "timesteps must be an integer >= 1, got -5"),
        (["--env-kwarg", "time_limit"], "--env-kwarg takes key=value"),
        (["--env-kwarg", "time_limit=[1,"], "is not a YAML value"),
        (["--env-kwarg", "wobble=1"], "unknown environment keyword 'wobble'"),
        (["--env-kwarg", "time_limit=-1"], "time_limit must be finite and > 0"),
        (["--env-kwarg", "scenario=sim2"], "have their own options"),
        (["--env-id", "hqp_env/Nothing-v0"], "Nothing"),
        (["--n-steps", "16", "--batch-size", "64", "--n-envs", "1"], "batch_size (64) must be"),
    ],
)
def test_bad_training_arguments_exit_2_with_a_message(arguments, message, tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_info:
        train_ppo.main([*arguments, "--out", str(tmp_path / "run")])
    assert exit_info.value.code == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "run").exists()


def test_evaluation_of_a_missing_model_exits_2(tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_info:
        evaluate_cli.main(["--model", str(tmp_path / "model.zip")])
    assert exit_info.value.code == 2
    assert "no model file" in capsys.readouterr().err


def test_train_command_with_two_subprocess_envs_then_evaluate(tmp_path, capsys):
    out = tmp_path / "run"
    command = [
        sys.executable, "-m", "agents.train_ppo", "--scenario", "random", "--n-envs", "2",
        "--timesteps", "256", "--n-steps", "128", "--batch-size", "64", "--n-epochs", "1",
        "--env-kwarg", "time_limit=2", "--eval-episodes", "1", "--quiet", "--out", str(out),
    ]  # fmt: skip
    environment = {**os.environ, "OPENBLAS_NUM_THREADS": "1"}
    done = subprocess.run(
        command, cwd=ROOT, env=environment, capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    assert "trained 256 steps" in done.stdout and "| PPO (residual" in done.stdout
    assert load_run_config(out / "model.zip") == TrainConfig(
        scenario="random",
        n_envs=2,
        timesteps=256,
        n_steps=128,
        batch_size=64,
        n_epochs=1,
        env_kwargs={"time_limit": 2},
        eval_episodes=1,
        out=str(out),
    )
    for rank in (0, 1):
        assert read_csv(out / "monitor" / f"{rank}.monitor.csv", skip=1)
    target = tmp_path / "eval" / "result.json"
    code = evaluate_cli.main(
        ["--model", str(out / "model.zip"), "--episodes", "2", "--seed", "7", "--out", str(target)]
    )
    assert code == 0
    result = json.loads(target.read_text())
    assert [episode["seed"] for episode in result["hqp_episodes"]] == [7, 8]
    assert "| HQP alone (a = 0, residual)" in capsys.readouterr().out
