"""One Ray session and one tiny trained checkpoint, shared by the RLlib tests.

Nothing here imports ray at import time: without the rllib extra, each test module skips
itself (``pytest.importorskip``) before any fixture runs.
"""

import pytest

ENV_KWARGS = ["--env-kwarg", "time_limit=3"]  # 3 s episodes: 60 control periods
TINY_PPO = ["--train-batch-size", "64", "--minibatch-size", "32", "--num-epochs", "1"]


@pytest.fixture(scope="session")
def ray_session():
    """A local Ray for the whole session (``local_mode=True`` raises in ray 2.60)."""
    import ray

    ray.init(num_cpus=2, include_dashboard=False)
    yield
    ray.shutdown()


@pytest.fixture(scope="session")
def trained(ray_session, tmp_path_factory):
    """``(run, out)``: one training iteration through agents.train_rllib's command line."""
    from agents.train_rllib import run_command

    out = tmp_path_factory.mktemp("rllib") / "run"
    argv = ["--timesteps", "64", "--seed", "3", "--out", str(out), *ENV_KWARGS, *TINY_PPO]
    return run_command(argv), out


@pytest.fixture
def observations():
    """``observations(env_id, env_kwargs, seeds)``: the team's first observations, stacked.

    Returns an array of shape (len(seeds) * n, d): robot order within each reset.
    """
    import numpy as np
    import pettingzoo

    import hqp_env  # noqa: F401 (registers the ids)

    def make(env_id, env_kwargs, seeds=(100_000, 100_001)):
        env = pettingzoo.make("parallel", env_id, **env_kwargs)
        rows = []
        for seed in seeds:
            obs, _ = env.reset(seed=seed)
            rows.extend(obs[agent] for agent in env.possible_agents)
        env.close()
        return np.stack(rows).astype(np.float32)

    return make
