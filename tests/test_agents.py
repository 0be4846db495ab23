"""The PPO toolkit: hyperparameters, a tiny run with every callback and its resume, the saved
model with its normalisation, the zero-step residual, the evaluation CLI."""

import json
import pickle
from pathlib import Path

import numpy as np
import pytest
import torch
import yaml
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecNormalize

from agents import evaluate_policy as evaluate_cli
from agents import train_ppo
from agents.callbacks import actor_parameters
from agents.config import (
    HYPERPARAMS_PATH,
    TEST_SEED,
    VALIDATION_SEED,
    TrainConfig,
    hyperparameters,
    load_run_config,
    normalization_path,
    parse_env_kwargs,
    resolve_config,
)
from agents.envs import make_env
from agents.episodes import zero_policy
from agents.evaluate_policy import evaluate_policy, load_normalization, model_policy

ENV_ID = "hqp_env/TransportMiscalibrated-v0"
TINY = {
    "timesteps": 256,
    "n_envs": 1,
    "eval_freq": 128,
    "eval_episodes": 1,
    "checkpoint_freq": 128,
    "final_eval_episodes": 1,
    "warmup_steps": 128,
    "n_steps": 64,
    "batch_size": 32,
    "n_epochs": 2,
}
SHORT = {"time_limit": 1.0}


@pytest.fixture(scope="module")
def normalised_hyperparams(tmp_path_factory):
    """The tracked file with VecNormalize switched on for the task (the toolkit's full path)."""
    table = yaml.safe_load(HYPERPARAMS_PATH.read_text())
    table[ENV_ID] = {
        **table[ENV_ID],
        "normalize": {"norm_obs": True, "norm_reward": False, "epsilon": 0.01},
    }
    path = tmp_path_factory.mktemp("hyperparams") / "ppo.yml"
    path.write_text(yaml.safe_dump(table))
    return path


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory, normalised_hyperparams):
    out = tmp_path_factory.mktemp("tiny")
    config = resolve_config(
        ENV_ID, "residual", {**TINY, "out": str(out)}, SHORT, path=normalised_hyperparams
    )
    return config, train_ppo.train(config)


def test_the_yaml_gives_the_settings_and_the_command_line_wins():
    settings = hyperparameters(ENV_ID, "residual")
    for key in ("n_steps", "batch_size", "learning_rate", "n_envs", "n_timesteps", "normalize"):
        assert key in settings
    config = resolve_config(ENV_ID, "residual", {"learning_rate": 1e-3, "seed": 3})
    assert config.ppo["learning_rate"] == 1e-3 and config.seed == 3
    assert config.ppo["n_steps"] == settings["n_steps"]
    assert config.timesteps == settings["n_timesteps"]
    assert config.env_kwargs["action_scale"] == [0.2, 0.7]
    assert config.normalize is None  # the plant tasks train without VecNormalize
    direct = resolve_config(ENV_ID, "direct")
    assert "action_scale" not in direct.env_kwargs  # the direct entry replaces env_kwargs
    assert direct.zero_head is False
    assert (
        direct.ppo["policy_kwargs"]["log_std_init"] != config.ppo["policy_kwargs"]["log_std_init"]
    )
    other = resolve_config("hqp_env/Transport-v0", "residual")
    assert other.timesteps == hyperparameters("hqp_env/Transport-v0", "residual")["n_timesteps"]
    assert "action_scale" not in other.env_kwargs  # the default entry


def test_normalize_true_in_the_yaml_means_vecnormalize_defaults(tmp_path):
    table = yaml.safe_load(HYPERPARAMS_PATH.read_text())
    table[ENV_ID]["normalize"] = True
    path = tmp_path / "ppo.yml"
    path.write_text(yaml.safe_dump(table))
    assert resolve_config(ENV_ID, "residual", path=path).normalize == {}


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        ({"wobble": 1}, "neither a run setting nor a PPO one"),
        ({"batch_size": 4096, "n_steps": 64, "n_envs": 1}, "batch_size"),
        ({"timesteps": 0}, "timesteps must be an integer >= 1"),
        ({"seed": 4999, "n_envs": 2}, "validation seeds"),
    ],
)
def test_bad_settings_are_refused_with_a_message(overrides, message):
    with pytest.raises(ValueError, match=message):
        resolve_config(ENV_ID, "residual", overrides)


def test_tiny_run_leaves_every_artifact(tiny_run):
    config, run = tiny_run
    out = Path(config.out)
    assert run.model_path == out / "model.zip"
    for name in ("vecnormalize.pkl", "config.json", "evaluations.npz", "best_model.zip"):
        assert (out / name).is_file(), name
    assert (out / "best_vecnormalize.pkl").is_file()
    assert sorted(p.name for p in (out / "checkpoints").iterdir()) == [
        "rl_model_128_steps.zip",
        "rl_model_256_steps.zip",
        "rl_model_vecnormalize_128_steps.pkl",
        "rl_model_vecnormalize_256_steps.pkl",
    ]
    assert list(out.glob("events.out.tfevents.*"))  # tensorboard
    record = json.loads((out / "config.json").read_text())
    assert record["gym_make"]["id"] == ENV_ID and record["privileged"] is False
    assert record["seeds"] == {"training": [0], "validation": VALIDATION_SEED, "test": TEST_SEED}
    assert record["ppo"]["n_steps"] == 64
    assert load_run_config(run.model_path) == config
    evaluations = np.load(out / "evaluations.npz")
    assert evaluations["timesteps"].tolist() == [128, 256]
    assert evaluations["pin_forces"].shape == (2, 1)
    assert np.all(evaluations["pin_forces"] > 1.0)  # the miscalibrated team pulls on its pins
    evaluation = json.loads((out / "evaluation.json").read_text())
    for name in ("policy", "hqp", "oracle"):
        for key in ("success_rate", "mean_time_to_goal", "mean_pin_force", "max_pin_force"):
            assert key in evaluation[name]
        assert "cost_sum" in evaluation[name]


def test_the_warmup_trains_the_critic_only(tmp_path, normalised_hyperparams):
    settings = {**TINY, "timesteps": 128, "warmup_steps": 1000, "eval_freq": 0}
    settings.update(checkpoint_freq=0, final_eval_episodes=0, out=str(tmp_path))
    config = resolve_config(ENV_ID, "residual", settings, SHORT, path=normalised_hyperparams)
    run = train_ppo.train(config)
    trained = PPO.load(run.model_path, device="cpu")
    initial = PPO(
        "MlpPolicy",
        make_env(ENV_ID, **config.environment_kwargs),
        device="cpu",
        **config.ppo_kwargs,
    )  # the same seed: the same initial weights
    # the actor is where it started: its hidden layers, the zeroed head and the log-std
    for name, parameter in initial.policy.mlp_extractor.policy_net.named_parameters():
        trained_parameter = trained.policy.mlp_extractor.policy_net.get_parameter(name)
        torch.testing.assert_close(trained_parameter, parameter)
    assert torch.count_nonzero(trained.policy.action_net.weight) == 0
    assert torch.count_nonzero(trained.policy.action_net.bias) == 0
    torch.testing.assert_close(trained.policy.log_std, initial.policy.log_std)
    # the critic learned
    assert not torch.equal(trained.policy.value_net.weight, initial.policy.value_net.weight)
    assert all(p.requires_grad for p in actor_parameters(trained))


def test_resume_continues_from_a_checkpoint_with_its_statistics(tiny_run, tmp_path):
    config, _ = tiny_run
    checkpoint = Path(config.out) / "checkpoints" / "rl_model_128_steps.zip"
    resumed = TrainConfig(**{**config.to_json(), "out": str(tmp_path), "final_eval_episodes": 0})
    run = train_ppo.train(resumed, resume=checkpoint)
    model = PPO.load(run.model_path, device="cpu")
    assert model.num_timesteps == 256
    assert np.load(tmp_path / "evaluations.npz")["timesteps"].tolist() == [256]
    with pytest.raises(FileNotFoundError, match="statistics"):
        lonely = tmp_path / "lonely" / "rl_model_128_steps.zip"
        lonely.parent.mkdir()
        lonely.write_bytes(checkpoint.read_bytes())
        train_ppo.train(resumed, resume=lonely)


def test_normalization_paths_follow_the_model_names():
    assert normalization_path("a/model.zip") == Path("a/vecnormalize.pkl")
    assert normalization_path("a/best_model.zip") == Path("a/best_vecnormalize.pkl")
    assert normalization_path("a/rl_model_40_steps.zip") == Path(
        "a/rl_model_vecnormalize_40_steps.pkl"
    )


def test_saved_statistics_are_restored_and_change_the_actions(tiny_run, tmp_path):
    """Save → load with statistics far from identity gives the same actions; without them,
    other actions."""
    config, run = tiny_run
    env = make_env(ENV_ID, **config.environment_kwargs)
    statistics = load_normalization(Path(config.out) / "vecnormalize.pkl", env)
    statistics.obs_rms.mean = np.linspace(-3, 3, env.observation_space.shape[0])
    statistics.obs_rms.var = np.linspace(0.1, 9, env.observation_space.shape[0])
    path = tmp_path / "vecnormalize.pkl"
    statistics.save(str(path))
    model = PPO.load(run.model_path, device="cpu")
    with torch.no_grad():  # a head that reacts to its input
        model.policy.action_net.weight.normal_(0, 0.5)
    restored = load_normalization(path, env)
    np.testing.assert_array_equal(restored.obs_rms.mean, statistics.obs_rms.mean)
    assert restored.training is False and restored.norm_reward is False
    observation, _ = env.reset(seed=3)
    with_statistics = model_policy(model, restored)(observation)
    np.testing.assert_array_equal(with_statistics, model_policy(model, statistics)(observation))
    assert not np.allclose(with_statistics, model_policy(model, None)(observation))
    with path.open("rb") as handle:
        assert isinstance(pickle.load(handle), VecNormalize)


def test_the_zero_step_residual_policy_gives_the_hqp_actions(tmp_path, normalised_hyperparams):
    config = resolve_config(
        ENV_ID,
        "residual",
        {**TINY, "timesteps": 1, "eval_freq": 0, "checkpoint_freq": 0, "out": str(tmp_path)},
        SHORT,
        path=normalised_hyperparams,
    )
    config = TrainConfig(**{**config.to_json(), "final_eval_episodes": 2})
    run = train_ppo.train(config)
    model = PPO.load(run.model_path, device="cpu")
    env = make_env(ENV_ID, **config.environment_kwargs)
    statistics = load_normalization(tmp_path / "vecnormalize.pkl", env)
    observation, _ = env.reset(seed=0)
    np.testing.assert_array_equal(model_policy(model, statistics)(observation), 0.0)
    evaluation = run.evaluation
    assert evaluation.policy_episodes == evaluation.hqp_episodes  # the HQP, bit for bit
    assert evaluation.oracle.mean_pin_force < evaluation.hqp.mean_pin_force


def test_evaluation_refuses_an_env_of_other_spaces(tiny_run):
    _, run = tiny_run
    model = PPO.load(run.model_path, device="cpu")
    with pytest.raises(ValueError, match="history and privileged"):
        evaluate_policy(model, ENV_ID, {"action_mode": "residual", "history": 1}, episodes=1)


def test_evaluation_cli_runs_end_to_end(tiny_run, tmp_path, capsys):
    _, run = tiny_run
    out = tmp_path / "eval.json"
    code = evaluate_cli.main(
        ["--model", str(run.model_path), "--episodes", "2", "--seed", "100000", "--out", str(out)]
    )
    assert code == 0
    result = json.loads(out.read_text())
    assert result["seed"] == 100000 and result["env_kwargs"]["time_limit"] == 1.0
    assert [e["seed"] for e in result["hqp_episodes"]] == [100000, 100001]
    assert [e["seed"] for e in result["policy_episodes"]] == [100000, 100001]
    assert result["oracle"]["mean_pin_force"] < result["hqp"]["mean_pin_force"]
    assert "radius oracle" in capsys.readouterr().out


def test_evaluation_cli_needs_the_statistics_of_a_normalised_model(tiny_run, tmp_path, capsys):
    config, run = tiny_run
    lonely = tmp_path / "model.zip"
    lonely.write_bytes(run.model_path.read_bytes())
    (tmp_path / "config.json").write_text((Path(config.out) / "config.json").read_text())
    with pytest.raises(SystemExit) as exit_info:
        evaluate_cli.main(["--model", str(lonely)])
    assert exit_info.value.code == 2
    assert "vecnormalize.pkl is missing" in capsys.readouterr().err


def test_zero_policy_plays_zeros():
    env = make_env(ENV_ID)
    action = zero_policy(env)(None)
    assert action.shape == (8,) and not action.any()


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
        (["--action-mode", "hover"], "action mode must be one of residual, gain_residual, direct"),
        (["--timesteps", "-5"], "timesteps must be an integer >= 1, got -5"),
        (["--env-kwarg", "time_limit"], "--env-kwarg takes key=value"),
        (["--env-kwarg", "time_limit=[1,"], "is not a YAML value"),
        (["--env-kwarg", "wobble=1"], "unknown environment keyword 'wobble'"),
        (["--env-kwarg", "time_limit=-1"], "time_limit must be finite and > 0"),
        (["--env-kwarg", "action_mode=direct"], "has its own option"),
        (["--scenario", "sim2", "--env-kwarg", "scenario=sim1"], "given both"),
        (["--env-id", "hqp_env/Nothing-v0"], "Nothing"),
        (["--n-steps", "16", "--batch-size", "64", "--n-envs", "1"], "batch_size (64) must be"),
        (["--resume", "nowhere.zip"], "no checkpoint nowhere.zip"),
    ],
)
def test_bad_training_arguments_exit_2_with_a_message(arguments, message, tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_info:
        train_ppo.main([*arguments, "--out", str(tmp_path / "run")])
    assert exit_info.value.code == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "run").exists()


def test_a_run_without_normalisation_saves_and_evaluates_without_statistics(tmp_path, capsys):
    settings = {**TINY, "timesteps": 128, "eval_freq": 64, "checkpoint_freq": 0}
    settings.update(final_eval_episodes=0, out=str(tmp_path))
    config = resolve_config(ENV_ID, "residual", settings, SHORT)  # the tracked file's settings
    assert config.normalize is None
    run = train_ppo.train(config)
    assert run.model_path.is_file() and not (tmp_path / "vecnormalize.pkl").exists()
    assert np.load(tmp_path / "evaluations.npz")["pin_forces"].shape == (2, 1)
    out = tmp_path / "eval.json"
    assert (
        evaluate_cli.main(["--model", str(run.model_path), "--episodes", "1", "--out", str(out)])
        == 0
    )
    assert json.loads(out.read_text())["policy"]["episodes"] == 1
