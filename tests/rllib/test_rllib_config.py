"""agents.rllib_config: the settings' checks and the checkpoint's config.json."""

import json

import pytest

pytest.importorskip(
    "ray", reason="needs the rllib extra: install with make rllib; run by make test-rllib"
)

from agents.rllib_config import (
    PPOSettings,
    RllibConfig,
    read_checkpoint_config,
    write_run_config,
)
from agents.rllib_policy import load_rllib_policy


@pytest.mark.parametrize(
    ("values", "message"),
    [
        ({"lr": 0}, "lr must be"),
        ({"gamma": 0}, "gamma must be"),
        ({"lambda_": -0.1}, "lambda_"),
        ({"num_epochs": 0}, "num_epochs"),
        ({"train_batch_size": 2.5}, "train_batch_size"),
        ({"minibatch_size": 4096}, "minibatch_size"),
        ({"hidden": ()}, "hidden"),
        ({"hidden": (128, 0)}, "hidden layer size"),
        ({"initial_log_std": float("nan")}, "initial_log_std"),
        ({"zero_head": 1}, "zero_head"),
    ],
)
def test_ppo_settings_reject_bad_values(values, message):
    with pytest.raises(ValueError, match=message):
        PPOSettings(**values)


def test_defaults_are_sb3s_not_rllibs():
    settings = PPOSettings()
    assert (settings.lr, settings.gamma, settings.lambda_, settings.num_epochs) == (
        3e-4,
        0.99,
        0.95,
        10,
    )
    assert settings.train_batch_size == 2048 and 64 <= settings.minibatch_size <= 256
    assert settings.hidden == (128, 128)


@pytest.mark.parametrize(
    ("mode", "zero_head", "log_std"),
    [("residual", True, -2.0), ("safe_residual", True, -2.0), ("direct", False, -0.5)],
)
def test_the_action_mode_sets_the_start_unless_given(mode, zero_head, log_std):
    ppo = RllibConfig(action_mode=mode).ppo
    assert (ppo.zero_head, ppo.initial_log_std) == (zero_head, log_std)
    given = RllibConfig(action_mode=mode, ppo=PPOSettings(initial_log_std=-1.0)).ppo
    assert (given.zero_head, given.initial_log_std) == (zero_head, -1.0)


def test_record_round_trips_and_converts_tuples():
    config = RllibConfig(env_kwargs={"time_limit": 3}, seed=2, timesteps=10)
    record = config.record({"ray": "x"})
    assert record["id_kwargs"]["wheel_radius_ratio"] == [1.1, 0.9, 1.05, 0.95]  # a tuple there
    json.dumps(record, allow_nan=False)  # strict JSON
    again = RllibConfig.from_record(record, out="elsewhere")
    assert again.env_kwargs == config.env_kwargs and again.ppo == config.ppo
    assert (again.seed, again.timesteps, again.out) == (2, 10, "elsewhere")
    with pytest.raises(ValueError, match="RLlib run"):
        RllibConfig.from_record({**record, "agent": "shared"})


def test_folders_that_are_not_checkpoints_are_named(tmp_path):
    with pytest.raises(FileNotFoundError, match="no checkpoint folder"):
        load_rllib_policy(tmp_path / "missing")
    with pytest.raises(FileNotFoundError, match=r"rllib_checkpoint\.json"):
        load_rllib_policy(tmp_path)
    (tmp_path / "rllib_checkpoint.json").write_text("{}")
    with pytest.raises(FileNotFoundError, match=r"config\.json"):
        read_checkpoint_config(tmp_path)
    write_run_config({"agent": "centralised"}, tmp_path)
    with pytest.raises(ValueError, match="not an RLlib run"):
        read_checkpoint_config(tmp_path)
    write_run_config(RllibConfig().record({}), tmp_path)
    with pytest.raises(FileNotFoundError, match="shared RLModule"):
        load_rllib_policy(tmp_path)


def test_the_command_line_takes_the_tuned_settings_of_the_id():
    """agents/hyperparams/ppo.yml's discount, λ and action scale for the id and mode; the
    options given win."""
    from agents.config import hyperparameters
    from agents.train_rllib import build_parser, config_from_args

    tuned = hyperparameters(RllibConfig.env_id, "residual")
    config = config_from_args(build_parser().parse_args([]))
    assert (config.ppo.gamma, config.ppo.lambda_) == (tuned["gamma"], tuned["gae_lambda"])
    assert config.env_kwargs["action_scale"] == tuned["env_kwargs"]["action_scale"]
    given = config_from_args(
        build_parser().parse_args(["--gamma", "0.97", "--env-kwarg", "action_scale=[0.1, 0.1]"])
    )
    assert given.ppo.gamma == 0.97 and given.env_kwargs["action_scale"] == [0.1, 0.1]
    direct = config_from_args(build_parser().parse_args(["--action-mode", "direct"]))
    assert "action_scale" not in direct.env_kwargs and direct.ppo.zero_head is False
