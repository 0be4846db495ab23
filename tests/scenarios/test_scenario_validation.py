"""Every bad input raises ValueError with a message naming the key and the fix."""

import math
import pickle

import numpy as np
import pytest

from hqp_env.common.params import ControllerParams
from hqp_env.scenarios import Noise, Scenario
from hqp_env.scenarios.geometry import passing_clearance
from hqp_env.world import Circle, Disturbances, PayloadSpec


def _set(key, value):
    def change(data):
        data[key] = value

    return change


def _obstacle(item):
    return _set("obstacles", [item])


def _robot(index, pose):
    def change(data):
        data["robots"][index] = pose

    return change


def _delete(key):
    def change(data):
        del data[key]

    return change


BAD = {
    "unknown top-level key": (
        _set("colour", "red"),
        r"unknown key 'colour' in the scenario; allowed keys: robots, shape, heading_weights",
    ),
    "top level not a mapping": (None, r"the scenario must be a mapping with keys among robots"),
    "missing required key": (_delete("goals"), r"missing the required key 'goals'"),
    "null required key": (_set("shape", None), r"shape is empty \(null\); it is required"),
    "unknown payload key": (
        _set("payload", {"mas": 3.0}),
        r"unknown key 'mas' in payload; allowed keys: mass, margin, contact_friction",
    ),
    "unknown noise key": (
        _set("noise", {"position": 0.1}),
        r"unknown key 'position' in noise; allowed keys: position_std, heading_std",
    ),
    "unknown obstacle parameter": (
        _obstacle({"circle": {"centre": [5, 5], "radius": 1.0}}),
        r"unknown key 'centre' in obstacles\[0\]\.circle; allowed keys: center, radius",
    ),
    "unknown obstacle kind": (
        _obstacle({"cirle": {"center": [5, 5], "radius": 1.0}}),
        r"obstacles\[0\]: unknown obstacle kind 'cirle'; use one of circle, box, polygon",
    ),
    "obstacle with two kinds": (
        _obstacle({"circle": {}, "box": {}}),
        r"obstacles\[0\] must be a mapping with exactly one key",
    ),
    "missing obstacle parameter": (
        _obstacle({"circle": {"center": [5, 5]}}),
        r"obstacles\[0\]\.circle is missing the required key 'radius'",
    ),
    "obstacles not a list": (_set("obstacles", {"circle": {}}), r"obstacles must be a list"),
    "nested compound": (
        _obstacle({"compound": [{"u_shape": {"center": [5, 5]}}]}),
        r"compound\[0\]: unknown obstacle kind 'u_shape'.*parts must be convex",
    ),
    "non-positive radius": (
        _obstacle({"circle": {"center": [5, 5], "radius": 0.0}}),
        r"obstacles\[0\]\.circle: Circle radius must be finite and > 0",
    ),
    "non-positive box size": (
        _obstacle({"box": {"center": [5, 5], "size": [1.0, -1.0]}}),
        r"obstacles\[0\]\.box: Box size must be \(length, width\) > 0",
    ),
    "non-convex polygon": (
        _obstacle({"polygon": {"vertices": [[5, 5], [7, 5], [6, 5.5], [7, 6], [5, 6]]}}),
        r"obstacles\[0\]\.polygon: .*not convex",
    ),
    "too thick U": (
        _obstacle({"u_shape": {"center": [5, 5], "width": 2.0, "depth": 2.0, "thickness": 1.5}}),
        r"obstacles\[0\]\.u_shape: U thickness must satisfy",
    ),
    "wrong robot row length": (
        _set("robots", [[0, 0], [2, 0], [0, 2], [2, 2]]),
        r"robots must have shape \(n, 3\), rows \[x, y, theta\].*got shape \(4, 2\)",
    ),
    "ragged robots": (_robot(1, [0.8, -1.0]), r"robots must have shape .*rows differ in length"),
    "non-finite robot": (_robot(1, [0.8, math.nan, 0.0]), r"robots must be finite"),
    "text for a number": (_robot(1, ["a", -1.0, 0.0]), r"robots\[1\]\[0\] must be a number"),
    "yaml exponent as text": (
        _set("noise", {"position_std": "1e-3"}),
        r"noise\.position_std must be a number, got str '1e-3'; .*write 1\.0e-3",
    ),
    "single goal not nested": (
        _set("goals", [10.0, 0.0, 0.0]),
        r"goals must have shape \(k, 3\), .*write one goal as \[\[x, y, psi\]\]",
    ),
    "shape count mismatch": (
        _set("shape", [[1.0, 1.0], [1.0, -1.0], [-1.0, 0.0]]),
        r"shape has 3 entries but robots has 4 rows; give one shape entry per robot",
    ),
    "weight count mismatch": (
        _set("heading_weights", [0.5, 0.5, 0.0]),
        r"heading_weights has 3 entries but robots has 4 rows",
    ),
    "coincident shape points": (
        _set("shape", [[1.0, 1.0], [1.0, 1.0], [-1.0, -1.0], [-1.0, 1.0]]),
        r"shape: shape points 0 and 1 coincide",
    ),
    "collinear shape": (
        _set("shape", [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0]]),
        r"shape: .*collinear",
    ),
    "weights all 1/n": (
        _set("heading_weights", [0.25, 0.25, 0.25, 0.25]),
        r"heading_weights: .*all 1/n",
    ),
    "weights not summing to 1": (
        _set("heading_weights", [0.5, 0.6, 0.0, 0.0]),
        r"heading_weights: heading_weights must sum to 1",
    ),
    "overlapping robots": (
        _robot(3, [0.0, 1.2, 0.3]),
        r"robots 0 and 3 overlap: their 0.99 x 0.57 m footprints",
    ),
    "start inside obstacle": (
        _obstacle({"circle": {"center": [-1.2, -1.0], "radius": 0.2}}),
        r"robot 2's footprint at \[-1\.2, -1\.0, 0\.0\] meets obstacles\[0\].*move the robot",
    ),
    "start footprint overlapping a box": (
        _obstacle({"box": {"center": [1.45, 1.0], "size": [0.4, 0.4]}}),
        r"robot 0's footprint .* meets obstacles\[0\]",
    ),
    "goal inside obstacle": (
        _obstacle({"box": {"center": [11.0, -1.0], "size": [0.5, 0.5]}}),
        r"goals\[0\] \[10\.0, 0\.0, 0\.0\] puts the team's footprint inside obstacles\[0\] "
        r"Box.*overlap depths: the payload plate 0\.550 m, robot 1's body 1\.001 m",
    ),
    "negative noise": (
        _set("noise", {"position_std": -0.1}),
        r"noise: Noise\.position_std must be finite and >= 0 \[m\]",
    ),
    "non-positive time limit": (
        _set("time_limit", 0.0),
        r"time_limit must be finite and > 0 \[s\], got 0.0; null derives one",
    ),
    "non-positive sensor range": (
        _set("sensor_range", -1.0),
        r"sensor_range must be finite and > 0 \[m\]",
    ),
    "unknown controller key": (
        _set("controller", {"position_gian": 0.5}),
        r"unknown key 'position_gian' in controller; allowed keys: offset_length, wheel_radius",
    ),
    "invalid controller value": (
        _set("controller", {"offset_length": 0.0}),
        r"controller: offset_length must be > 0",
    ),
    "controller null where a number is needed": (
        _set("controller", {"offset_length": None}),
        r"controller\.offset_length must be a number, got NoneType",
    ),
    "non-positive payload mass": (
        _set("payload", {"mass": 0.0}),
        r"payload: PayloadSpec\.mass must be finite and > 0",
    ),
    "disturbance list of the wrong length": (
        _set("disturbances", {"actuator_lag": [0.1, 0.1, 0.1]}),
        r"disturbances: actuator_lag has 3 entries for 4 robots",
    ),
    "negative disturbance": (
        _set("disturbances", {"actuator_lag": -0.1}),
        r"disturbances: actuator_lag values must be finite and >= 0",
    ),
    "payload_mounted not a bool": (
        _set("payload_mounted", "yes"),
        r"payload_mounted must be true or false",
    ),
    "payload mounted off the shape": (
        lambda data: data.update(payload_mounted=True, robots=[[0.9, 1, 0], *data["robots"][1:]]),
        r"payload_mounted is true but the start offset points are not in the desired shape",
    ),
    "negative seed": (_set("seed", -1), r"seed must be an integer >= 0"),
    "fractional seed": (_set("seed", 1.5), r"seed must be an integer >= 0"),
    "empty name": (_set("name", ""), r"name must be a non-empty string"),
}


@pytest.mark.parametrize(("change", "message"), BAD.values(), ids=BAD.keys())
def test_bad_input_names_the_key_and_the_fix(valid_data, change, message):
    data = None if change is None else valid_data
    if change is not None:
        change(data)
    with pytest.raises(ValueError, match=message):
        Scenario.from_dict(data)


def test_the_base_of_the_bad_cases_is_valid(valid_data):
    scenario = Scenario.from_dict(valid_data)
    assert scenario.n == 4
    assert scenario.obstacles == (Circle((5.0, 5.0), 0.5),)


def test_null_optional_keys_take_their_defaults(valid_data):
    valid_data.update(obstacles=None, payload=None, time_limit=None, seed=None, name=None)
    scenario = Scenario.from_dict(valid_data, name="given")
    assert scenario.obstacles == ()
    assert scenario.payload == PayloadSpec()
    assert scenario.time_limit is None
    assert scenario.seed == 0
    assert scenario.name == "given"


def test_python_construction_is_checked_like_a_file(valid_data):
    data = {key: valid_data[key] for key in ("robots", "shape", "heading_weights", "goals")}
    with pytest.raises(ValueError, match=r"obstacles\[1\] must be a Circle, Box, Polygon or"):
        Scenario(**data, obstacles=(Circle((5.0, 5.0), 0.5), "wall"))
    with pytest.raises(ValueError, match=r"payload must be a PayloadSpec"):
        Scenario(**data, payload={"mass": 2.0})
    with pytest.raises(ValueError, match=r"noise must be a Noise"):
        Scenario(**data, noise=0.1)
    with pytest.raises(ValueError, match=r"disturbances: traction_scale has 2 entries"):
        Scenario(**data, disturbances=Disturbances(traction_scale=(1.0, 0.5)))
    with pytest.raises(ValueError, match=r"robots 0 and 1 overlap"):
        Scenario(**{**data, "robots": np.array([[0, 0, 0], [0.5, 0.2, 1.0], [0, 3, 0], [3, 3, 0]])})
    with pytest.raises(ValueError, match=r"controller must be a mapping"):
        Scenario(**data, controller=[("position_gain", 1.0)])


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"position_std": -0.01}, r"position_std must be finite and >= 0 \[m\]"),
        ({"heading_std": math.inf}, r"heading_std must be finite and >= 0 \[rad\]"),
        ({"position_std": "0.1"}, r"position_std must be a number"),
        ({"heading_std": True}, r"heading_std must be a number"),
    ],
)
def test_bad_noise(kwargs, message):
    with pytest.raises(ValueError, match=message):
        Noise(**kwargs)


def test_arrays_are_read_only_float_copies(valid_data):
    robots = np.array(valid_data["robots"], dtype=np.float32)
    scenario = Scenario.from_dict({**valid_data, "robots": robots})
    robots[0, 0] = 100.0
    assert scenario.robots.dtype == float and scenario.robots[0, 0] == np.float32(0.8)
    for name in ("robots", "shape", "heading_weights", "goals"):
        with pytest.raises(ValueError, match="read-only"):
            getattr(scenario, name)[0] = 1.0


def test_controller_overrides_are_read_only_and_give_the_params(valid_data):
    overrides = {"position_gain": 0.7, "team_safety_distance": None}
    scenario = Scenario.from_dict({**valid_data, "controller": overrides})
    overrides["position_gain"] = 2.0
    assert dict(scenario.controller) == {"position_gain": 0.7, "team_safety_distance": None}
    clearance = passing_clearance(
        scenario.shape, scenario.payload.margin, ControllerParams().individual_safety_distance
    )
    assert scenario.params == ControllerParams(position_gain=0.7, team_safety_distance=clearance)
    with pytest.raises(TypeError):
        scenario.controller["heading_gain"] = 1.0  # type: ignore[index]
    default = Scenario.from_dict(valid_data).params
    assert default == ControllerParams(team_safety_distance=clearance)
    explicit = Scenario.from_dict({**valid_data, "controller": {"team_safety_distance": 2.5}})
    assert explicit.params.team_safety_distance == 2.5


def test_obstacles_must_be_sensed_before_the_team_safety_distance(valid_data):
    assert valid_data["obstacles"], "the check applies to scenarios with obstacles"
    too_close = {**valid_data, "controller": {"team_safety_distance": 3.0}, "sensor_range": 3.0}
    with pytest.raises(ValueError, match=r"sensor_range \(3.0 m\) must exceed the team safety"):
        Scenario.from_dict(too_close)
    assert Scenario.from_dict({**too_close, "sensor_range": 4.0}).sensor_range == 4.0


def test_with_changes_revalidates(valid_data):
    scenario = Scenario.from_dict(valid_data)
    noisy = scenario.with_changes(noise=Noise(position_std=0.034))
    assert noisy.noise.position_std == 0.034 and noisy != scenario
    assert noisy.with_changes(noise=Noise()) == scenario
    with pytest.raises(ValueError, match=r"time_limit must be finite and > 0 \[s\]"):
        scenario.with_changes(time_limit=-5.0)
    with pytest.raises(ValueError, match=r"goals\[0\] .* inside obstacles\[0\]"):
        scenario.with_changes(goals=[[6.0, 6.0, 0.0]])
    with pytest.raises(ValueError, match=r"unknown Scenario field 'colour'; fields: robots"):
        scenario.with_changes(colour="red")


def test_equality_compares_arrays_and_fields(valid_data):
    scenario = Scenario.from_dict(valid_data)
    assert scenario == Scenario.from_dict(valid_data)
    assert scenario != scenario.with_changes(goals=[[10.0, 0.0, 0.1]])
    assert scenario != scenario.with_changes(seed=1)
    assert scenario != scenario.with_changes(controller={"position_gain": 0.5})
    assert scenario != "custom"


def test_scenarios_pickle(valid_data):
    scenario = Scenario.from_dict({**valid_data, "controller": {"heading_gain": 0.4}})
    assert pickle.loads(pickle.dumps(scenario)) == scenario
