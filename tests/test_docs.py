"""The README's example and the docstring examples run and do what they say."""

import doctest
import re
from pathlib import Path

import numpy as np

import hqp_env.hqp.solver

README = Path(__file__).resolve().parents[1] / "README.md"


def readme_examples():
    return re.findall(r"```python\n(.*?)```", README.read_text(), re.S)


def run_example(code):
    namespace: dict = {}
    exec(compile(code, str(README), "exec"), namespace)
    return namespace


def test_readme_kinematic_example_carries_the_square_to_its_goal():
    namespace = run_example(readme_examples()[0])
    log = namespace["log"]
    assert np.abs(log.navigation_errors[-1]).max() < 1e-3
    assert log.clearances.min() > namespace["controller"].params.individual_safety_distance - 1e-3


def test_readme_mission_example_goes_there_and_back(capsys):
    log = run_example(readme_examples()[1])["log"]
    assert log.reached_all_goals and log.goals.shape[0] == 2
    assert log.collision_steps == 0
    assert str(log.collision_steps) in capsys.readouterr().out


def test_docstring_examples():
    failures, tried = doctest.testmod(hqp_env.hqp.solver)
    assert tried > 0 and failures == 0


def test_readme_rl_example_runs_the_hqp_policy_to_the_goal(capsys):
    namespace = run_example(readme_examples()[2])
    assert namespace["info"]["is_success"]
    assert namespace["info"]["cost"] == 0
    assert set(namespace["observations"]) == {f"robot_{i}" for i in range(4)}
    assert capsys.readouterr().out.split()[0] == "True"
