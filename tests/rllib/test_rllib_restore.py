"""Zero-residual start, and checkpoint → restore (Algorithm and RLModule) gives the same actions."""

import numpy as np
import pytest

pytest.importorskip(
    "ray", reason="needs the rllib extra: install with make rllib; run by make test-rllib"
)

import torch
from ray.rllib.algorithms.algorithm import Algorithm
from ray.rllib.core.columns import Columns

from agents.rllib_config import PPOSettings, RllibConfig, write_run_config
from agents.rllib_module import MODULE_ID
from agents.rllib_policy import load_rllib_policy
from agents.rllib_setup import ppo_config, register_transport_env
from agents.train_rllib import versions


def module_actions(module, observations):
    """The deterministic actions of an RLModule (the Gaussian's mean), unclipped."""
    with torch.no_grad():
        out = module.forward_inference({Columns.OBS: torch.from_numpy(observations)})
        inputs = out[Columns.ACTION_DIST_INPUTS]
        distribution = module.get_inference_action_dist_cls().from_logits(inputs)
        return distribution.to_deterministic().sample().numpy(), inputs.numpy()


def test_new_module_is_the_hqp_and_restores_to_the_same_actions(
    ray_session, tmp_path, observations
):
    # One remote env runner: the env is built and the module synced in another process.
    config = RllibConfig(
        env_kwargs={"time_limit": 3},
        seed=5,
        num_env_runners=1,
        out=str(tmp_path),
        ppo=PPOSettings(train_batch_size=64, minibatch_size=32, num_epochs=1),
    )
    obs = observations(config.env_id, config.environment_kwargs)
    register_transport_env()
    algo = ppo_config(config).build_algo()
    try:
        start, inputs = module_actions(algo.get_module(MODULE_ID), obs)
        np.testing.assert_array_equal(start, 0.0)  # exactly the HQP's command
        np.testing.assert_allclose(inputs[:, 2:], -2.0)  # the initial log-std
        algo.train()
        trained, _ = module_actions(algo.get_module(MODULE_ID), obs)
        checkpoint = tmp_path / "checkpoint"
        algo.save_to_path(str(checkpoint))
        write_run_config(config.record(versions()), checkpoint)
    finally:
        algo.stop()
    assert np.abs(trained).max() > 0  # one update moved the policy off the HQP
    restored = Algorithm.from_checkpoint(str(checkpoint))
    try:
        again, _ = module_actions(restored.get_module(MODULE_ID), obs)
    finally:
        restored.stop()
    np.testing.assert_allclose(again, trained, rtol=0, atol=1e-6)
    policy = load_rllib_policy(checkpoint)
    assert policy.env_id == config.env_id
    assert policy.env_kwargs == {"action_mode": "residual", "time_limit": 3}
    np.testing.assert_allclose(policy.act(obs), np.clip(trained, -1, 1), rtol=0, atol=1e-6)


def test_loaded_policy_acts_on_the_team(trained, observations):
    run, _ = trained
    policy = load_rllib_policy(run.checkpoint)
    obs = observations(policy.env_id, policy.env_kwargs, seeds=(100_000,))
    actions = policy.act(obs)
    assert actions.shape == (4, 2) and actions.dtype == np.float32
    assert np.all(np.abs(actions) <= 1.0)
    np.testing.assert_array_equal(policy.act(obs), actions)  # deterministic
    with pytest.raises(ValueError, match="shape"):
        policy.act(obs[:, :-1])
    with pytest.raises(ValueError, match="finite"):
        policy.act(np.full_like(obs, np.nan))
