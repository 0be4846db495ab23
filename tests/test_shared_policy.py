"""The shared policy over the parallel env: the VecEnv adapter (time limits, seeding, team
reward), the team env of the evaluation, and a tiny agents.train_shared run, resumed and
evaluated."""

import json

import gymnasium as gym
import numpy as np
import pytest
import torch
from stable_baselines3 import PPO

from agents import evaluate_policy as evaluate_cli
from agents import train_shared
from agents.config import SHARED_HYPERPARAMS_PATH, load_run_config, resolve_config
from agents.envs import make_env, make_parallel_env
from agents.episodes import run_episode, zero_policy
from agents.evaluate_policy import load_policy, policy_env
from agents.shared_vec_env import SharedPolicyVecEnv
from agents.team_env import TeamEnv

ENV_ID = "hqp_env/TransportMiscalibrated-v0"
ROBOTS = 4
SHORT = {"time_limit": 0.5}  # 10 control periods


def adapter(copies=1, **kwargs):
    return SharedPolicyVecEnv(
        [lambda: make_parallel_env(ENV_ID, **{**SHORT, **kwargs}) for _ in range(copies)]
    )


def zeros(venv):
    return np.zeros((venv.num_envs, 2), np.float32)


def test_every_robot_of_every_copy_is_one_slot_with_the_team_reward():
    venv = adapter(copies=2)
    assert venv.num_envs == 2 * ROBOTS
    venv.seed(7)
    observations = venv.reset()
    assert observations.shape == (2 * ROBOTS, venv.observation_space.shape[0])
    _, venv_rewards, _, _ = venv.step(zeros(venv))
    for copy in range(2):
        reference = make_parallel_env(ENV_ID, **SHORT)
        expected, _ = reference.reset(seed=7 + copy)  # copy c starts from seed + c
        slots = slice(copy * ROBOTS, (copy + 1) * ROBOTS)
        np.testing.assert_array_equal(
            observations[slots], np.stack([expected[agent] for agent in reference.agents])
        )
        _, rewards, *_ = reference.step(dict.fromkeys(reference.agents, np.zeros(2)))
        np.testing.assert_allclose(venv_rewards[slots], rewards["robot_0"], rtol=1e-6)


def test_a_timeout_is_a_truncation_with_the_terminal_observation():
    venv = adapter()
    venv.seed(0)
    first = venv.reset()
    for _ in range(9):
        _, _, dones, infos = venv.step(zeros(venv))
        assert not dones.any() and "TimeLimit.truncated" not in infos[0]
    observations, _, dones, infos = venv.step(zeros(venv))
    assert dones.all()
    for slot, info in enumerate(infos):
        assert info["TimeLimit.truncated"] is True  # PPO bootstraps the cut-off state
        assert info["terminal_observation"].shape == first[slot].shape
        assert not np.array_equal(info["terminal_observation"], observations[slot])  # reset


class EndingEnv:
    """A two-robot stand-in for the parallel env whose episodes end by a true termination
    (the goal reached) after two steps."""

    render_mode = None

    def __init__(self):
        self.possible_agents = ["robot_0", "robot_1"]
        self.steps = 0

    def observation_space(self, agent):
        return gym.spaces.Box(-1.0, 1.0, (3,), np.float32)

    def action_space(self, agent):
        return gym.spaces.Box(-1.0, 1.0, (2,), np.float32)

    def reset(self, seed=None, options=None):
        self.steps = 0
        return self._observations(), {agent: {} for agent in self.possible_agents}

    def step(self, actions):
        self.steps += 1
        ended = dict.fromkeys(self.possible_agents, self.steps == 2)
        untimed = dict.fromkeys(self.possible_agents, False)
        rewards = dict.fromkeys(self.possible_agents, 1.0)
        infos = {agent: {} for agent in self.possible_agents}
        return self._observations(), rewards, ended, untimed, infos

    def _observations(self):
        return {agent: np.full(3, self.steps / 10, np.float32) for agent in self.possible_agents}


def test_a_true_end_is_not_a_truncation():
    venv = SharedPolicyVecEnv([EndingEnv])
    venv.reset()
    venv.step(zeros(venv))
    observations, _, dones, infos = venv.step(zeros(venv))
    assert dones.all()
    assert [info["TimeLimit.truncated"] for info in infos] == [False, False]
    np.testing.assert_array_equal(infos[0]["terminal_observation"], np.full(3, 0.2, np.float32))
    np.testing.assert_array_equal(observations, 0.0)  # the copy was reset


def test_another_seed_gives_other_episodes():
    def first_observations(seed):
        venv = adapter()
        venv.seed(seed)
        return venv.reset()

    np.testing.assert_array_equal(first_observations(1), first_observations(1))
    assert not np.array_equal(first_observations(1), first_observations(2))


def test_the_adapter_renders_one_frame_per_copy():
    venv = adapter(copies=2, render_mode="rgb_array", render_width=320, render_height=240)
    venv.reset()
    frames = venv.get_images()
    assert len(frames) == 2 and frames[0].shape == (240, 320, 3)


def test_ppo_seeds_the_adapter_and_its_runs_repeat():
    """PPO(..., seed=k) calls env.seed(k), which SuperSuit's VecEnv lacks; here it works."""

    def first_rollout():
        venv = adapter()
        model = PPO("MlpPolicy", venv, n_steps=16, batch_size=16, seed=3, device="cpu")
        model.learn(16)
        return model.rollout_buffer.observations.copy()

    np.testing.assert_array_equal(first_rollout(), first_rollout())


def test_the_team_env_meets_the_centralised_envs_episodes():
    """Same seed, same scenario and plant: the HQP alone on the parallel env (as a team) plays
    the centralised env's episode, the reference of every shared-policy evaluation."""
    team = policy_env(ENV_ID, {"action_mode": "residual", **SHORT}, "shared")
    assert isinstance(team, TeamEnv) and team.action_space.shape == (2 * ROBOTS,)
    centralised = make_env(ENV_ID, action_mode="residual", **SHORT)
    assert run_episode(team, zero_policy(team), 5) == run_episode(
        centralised, zero_policy(centralised), 5
    )


@pytest.fixture(scope="module")
def shared_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("shared")
    arguments = [
        *("--timesteps", "40", "--n-steps", "10", "--batch-size", "40", "--n-epochs", "2"),
        *("--eval-freq", "20", "--eval-episodes", "1", "--checkpoint-freq", "20"),
        *("--warmup-steps", "8", "--final-eval-episodes", "1", "--seed", "2"),
        *("--env-kwarg", "time_limit=0.5", "--out", str(out)),
    ]
    assert train_shared.main(arguments) == 0
    return out, arguments


def test_a_tiny_shared_run_counts_team_steps_and_leaves_every_artifact(shared_run):
    out, _ = shared_run
    model = PPO.load(out / "model.zip", device="cpu")
    assert model.num_timesteps == 40 * ROBOTS  # SB3 counts one step per robot
    assert model.observation_space == make_parallel_env(ENV_ID).observation_space("robot_0")
    config = load_run_config(out / "model.zip")
    assert config.agent == "shared" and config.timesteps == 40
    record = json.loads((out / "config.json").read_text())
    assert record["agent"] == "shared" and record["privileged"] is False
    assert record["pettingzoo_parallel_make"]["id"] == ENV_ID
    assert record["settings"]["ppo"]["n_steps"] == 10
    evaluations = np.load(out / "evaluations.npz")
    assert evaluations["timesteps"].tolist() == [20, 40]  # team steps
    assert evaluations["pin_forces"].shape == (2, 1)  # one team episode each
    assert evaluations["results"].shape == (2, ROBOTS)  # every robot's copy of it
    assert {p.name for p in (out / "checkpoints").iterdir()} == {
        f"rl_model_{20 * ROBOTS}_steps.zip",  # SB3's count in the names
        f"rl_model_{40 * ROBOTS}_steps.zip",
    }
    assert (out / "best_model.zip").is_file() and list(out.glob("events.out.tfevents.*"))
    evaluation = json.loads((out / "evaluation.json").read_text())
    for name in ("policy", "hqp", "oracle"):
        for key in ("success_rate", "mean_time_to_goal", "mean_pin_force", "max_pin_force"):
            assert key in evaluation[name]


def test_a_shared_run_resumes_from_its_checkpoint(shared_run, tmp_path):
    out, arguments = shared_run
    checkpoint = out / "checkpoints" / f"rl_model_{20 * ROBOTS}_steps.zip"
    resumed = [*arguments[: arguments.index("--out")], "--out", str(tmp_path)]
    assert train_shared.main([*resumed, "--resume", str(checkpoint)]) == 0
    assert PPO.load(tmp_path / "model.zip", device="cpu").num_timesteps == 40 * ROBOTS
    assert np.load(tmp_path / "evaluations.npz")["timesteps"].tolist() == [40]


def test_the_loaded_shared_policy_acts_for_each_robot_on_its_own_row(shared_run):
    out, _ = shared_run
    model = PPO.load(out / "model.zip", device="cpu")
    with torch.no_grad():  # a head that reacts to its input
        model.policy.action_net.weight.normal_(0, 0.5)
    (out / "reacting").mkdir()
    model.save(out / "reacting" / "model.zip")
    (out / "reacting" / "config.json").write_text((out / "config.json").read_text())
    team = policy_env(ENV_ID, load_run_config(out / "model.zip").environment_kwargs, "shared")
    observations, _ = team.reset(seed=4)
    action = load_policy(out / "reacting" / "model.zip", team)(observations)
    assert action.shape == (2 * ROBOTS,)
    for robot in range(ROBOTS):
        alone = model.predict(observations[robot], deterministic=True)[0]
        np.testing.assert_allclose(action[2 * robot : 2 * robot + 2], alone, atol=1e-5)


def test_the_evaluation_cli_knows_a_shared_model(shared_run, tmp_path, capsys):
    out, _ = shared_run
    target = tmp_path / "eval.json"
    code = evaluate_cli.main(
        ["--model", str(out / "model.zip"), "--episodes", "2", "--out", str(target)]
    )
    assert code == 0
    result = json.loads(target.read_text())
    assert [e["seed"] for e in result["policy_episodes"]] == [100000, 100001]
    assert result["oracle"]["mean_pin_force"] < result["hqp"]["mean_pin_force"]


def test_the_shared_hyperparameters_count_a_rollout_per_robot():
    config = resolve_config(ENV_ID, "residual", {"agent": "shared"}, path=SHARED_HYPERPARAMS_PATH)
    assert config.agent == "shared" and config.env_kwargs["action_scale"] == [0.2, 0.7]
    assert config.ppo["n_steps"] * ROBOTS == 2048


def test_a_centralised_checkpoint_is_not_resumed_as_a_shared_one(tmp_path, capsys):
    centralised = PPO("MlpPolicy", make_env(ENV_ID, **SHORT), device="cpu")
    centralised.save(tmp_path / "centralised.zip")
    with pytest.raises(SystemExit) as exit_info:
        train_shared.main(
            ["--resume", str(tmp_path / "centralised.zip"), "--out", str(tmp_path / "run")]
        )
    assert exit_info.value.code == 2
    assert "resume it with the trainer, id and keywords" in capsys.readouterr().err
    assert not (tmp_path / "run").exists()  # nothing written, no config.json replaced


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        (["--env-id", "hqp_env/Nothing-v0"], "no parallel env 'hqp_env/Nothing-v0'"),
        (["--env-kwarg", "wobble=1"], "unknown environment keyword 'wobble'"),
    ],
)
def test_bad_shared_arguments_exit_2_with_a_message(arguments, message, tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_info:
        train_shared.main([*arguments, "--out", str(tmp_path / "run")])
    assert exit_info.value.code == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "run").exists()


def test_an_adapter_needs_envs_of_one_team():
    with pytest.raises(ValueError, match="at least one env"):
        SharedPolicyVecEnv([])
    with pytest.raises(ValueError, match="same robots"):
        SharedPolicyVecEnv(
            [
                lambda: make_parallel_env(ENV_ID),
                lambda: make_parallel_env(ENV_ID, n_robots=3),
            ]
        )
