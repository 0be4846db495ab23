"""YAML and JSON files: round trips, plain data, the format's details and file errors."""

import json

import numpy as np
import pytest
import yaml

from hqp_env.scenarios import (
    BUILTIN_NAMES,
    Noise,
    Scenario,
    builtin_scenario,
    load_scenario,
    random_scenario,
    save_scenario,
)
from hqp_env.world import Box, Compound, Disturbances, PayloadSpec, Polygon

SCENARIOS = [*BUILTIN_NAMES, "random-3", "random-11"]


def _scenario(name: str) -> Scenario:
    if name.startswith("random-"):
        return random_scenario(int(name.split("-")[1]))
    return builtin_scenario(name)


def _assert_same(a: Scenario, b: Scenario) -> None:
    for key in ("robots", "shape", "heading_weights", "goals"):
        np.testing.assert_array_equal(getattr(a, key), getattr(b, key))
    for key in a.to_dict():
        if key not in ("robots", "shape", "heading_weights", "goals"):
            assert getattr(a, key) == getattr(b, key), key
    assert a == b


@pytest.mark.parametrize("suffix", [".yaml", ".yml", ".json"])
@pytest.mark.parametrize("name", SCENARIOS)
def test_round_trip(tmp_path, name, suffix):
    scenario = _scenario(name)
    path = tmp_path / f"scenario{suffix}"
    save_scenario(scenario, path)
    _assert_same(load_scenario(path), scenario)


def test_round_trip_of_every_option(tmp_path, valid_data):
    scenario = Scenario.from_dict(valid_data).with_changes(
        obstacles=(
            Polygon(((5.0, 5.0), (6.0, 5.0), (5.5, 6.0))),
            Compound((Box((-5.0, 5.0), (1.0, 2.0), 0.3), Polygon(((-6, 6), (-5, 6), (-5, 7))))),
        ),
        payload=PayloadSpec(mass=12.5, margin=0.2),
        noise=Noise(position_std=0.01, heading_std=0.002),
        disturbances=Disturbances(actuator_lag=(0.0, 0.1, 0.2, 0.3), traction_scale=0.8),
        time_limit=123.4,
        controller={"position_gain": 0.3, "team_safety_distance": None},
        sensor_range=2.5,
        seed=7,
        name="everything",
    )
    for suffix in (".yaml", ".json"):
        path = tmp_path / f"all{suffix}"
        save_scenario(scenario, path)
        _assert_same(load_scenario(path), scenario)


@pytest.mark.parametrize("name", SCENARIOS)
def test_to_dict_is_plain_data(name):
    data = _scenario(name).to_dict()

    def check(value):
        if isinstance(value, dict):
            assert all(isinstance(key, str) for key in value)
            for item in value.values():
                check(item)
        elif isinstance(value, list):
            for item in value:
                check(item)
        else:
            assert value is None or type(value) in (bool, int, float, str), type(value)

    check(data)
    assert Scenario.from_dict(json.loads(json.dumps(data))) == _scenario(name)
    assert Scenario.from_dict(yaml.safe_load(yaml.safe_dump(data))) == _scenario(name)


def test_u_shape_is_saved_as_its_compound(tmp_path):
    scenario = builtin_scenario("u_trap")
    (item,) = scenario.to_dict()["obstacles"]
    assert list(item) == ["compound"] and [list(part) for part in item["compound"]] == [["box"]] * 3
    path = tmp_path / "u.yaml"
    save_scenario(scenario, path)
    assert load_scenario(path).obstacles == scenario.obstacles


def test_a_hand_written_yaml_file(tmp_path):
    path = tmp_path / "mission.yml"
    path.write_text(
        """
robots: [[0.8, 1, 0], [0.8, -1, 0], [-1.2, -1, 0], [-1.2, 1, 0]]
shape: [[1, 1], [1, -1], [-1, -1], [-1, 1]]
heading_weights: [0.5, 0.5, 0, 0]
goals: [[8, 0, 1.5707963267948966]]
obstacles:
  - box: {center: [4, 4], size: [1, 2]}
  - u_shape: {center: [4, -5], width: 3, depth: 2, thickness: 0.3}
disturbances: {wheel_radius_ratio: [1.0, 1.02, 0.98, 1.0]}
time_limit: 90.0
"""
    )
    scenario = load_scenario(path)
    assert scenario.name == "mission"  # the file's stem when it has no name
    assert scenario.obstacles[0] == Box((4.0, 4.0), (1.0, 2.0), 0.0)
    assert scenario.obstacles[1] == Compound.u_shape((4.0, -5.0), 3.0, 2.0, 0.3)
    assert scenario.disturbances.wheel_radius_ratio == (1.0, 1.02, 0.98, 1.0)
    assert scenario.duration == 90.0


@pytest.mark.parametrize("suffix", [".txt", ".yaml.bak", ""])
def test_bad_suffix(tmp_path, suffix):
    path = tmp_path / f"scenario{suffix}"
    with pytest.raises(ValueError, match=r"name it \.yaml, \.yml, \.json to choose YAML or JSON"):
        save_scenario(builtin_scenario("sim1"), path)
    path.write_text("robots: []")
    with pytest.raises(ValueError, match=r"has the suffix"):
        load_scenario(path)


def test_file_errors_name_the_file(tmp_path):
    with pytest.raises(ValueError, match=r"does not exist"):
        load_scenario(tmp_path / "missing.yaml")
    broken = tmp_path / "broken.json"
    broken.write_text("{robots: ")
    with pytest.raises(ValueError, match=r"broken\.json is not valid JSON"):
        load_scenario(broken)
    bad = tmp_path / "bad.yaml"
    data = builtin_scenario("sim1").to_dict()
    data["payload"] = {"mass": 1.0, "colour": "red"}
    bad.write_text(yaml.safe_dump(data))
    with pytest.raises(ValueError, match=r"bad\.yaml: unknown key 'colour' in payload"):
        load_scenario(bad)
    with pytest.raises(ValueError, match=r"save_scenario needs a Scenario, got dict"):
        save_scenario({"robots": []}, tmp_path / "x.yaml")
