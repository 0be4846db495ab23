"""Impossible scenarios fail at load: no start or goal footprint may overlap an obstacle.

At a goal the team's footprint is the payload plate over the desired shape placed at the goal
pose, and around each offset point the disc that holds the robot's body at any heading; at
the start it is the robot bodies at their start poses and, if the payload starts mounted, the
plate the world mounts there. The square team of ``valid_data`` (conftest) has its plate
2.6 m square around the formation's centroid (offset points ±1 m, margin 0.3 m).
"""

import math
import re

import numpy as np
import pytest
import yaml

from hqp_env.common.unicycle import offset_points
from hqp_env.control.tasks import NavigationTask
from hqp_env.scenarios import Scenario, load_scenario, random_scenario
from hqp_env.scenarios.geometry import ObstacleMap, body_reach, placed_shape, plate_footprint
from hqp_env.sim.simulation import TransportSimulation
from hqp_env.world import Box, Circle, Compound, PayloadSpec, RobotSpec
from hqp_env.world.layers import Layer

REACH = body_reach(RobotSpec(), 0.2)


def _circle(center, radius) -> dict:
    return {"circle": {"center": list(center), "radius": radius}}


def _refusal(data: dict) -> str:
    with pytest.raises(ValueError) as error:
        Scenario.from_dict(data)
    return str(error.value)


def test_a_robot_body_reaches_0_751_m_from_its_offset_point_at_any_heading():
    robot = RobotSpec()
    farthest = 0.0
    for heading in np.linspace(-math.pi, math.pi, 37):
        centre = -0.2 * np.array([math.cos(heading), math.sin(heading)])  # offset point at 0
        corners = Box(tuple(centre), (robot.length, robot.width), heading).vertices()
        farthest = max(farthest, float(np.linalg.norm(corners, axis=1).max()))
    assert REACH == pytest.approx(farthest) == pytest.approx(0.7512, abs=1e-4)
    assert REACH < 0.8  # within the individual safety distance the controller keeps


def test_a_goal_whose_plate_covers_an_obstacle_is_refused(valid_data):
    # A post under the middle of the plate, 1.41 m from every offset point: the old check
    # (offset points inside obstacles) let it through.
    valid_data["obstacles"].append(_circle([10.0, 0.0], 0.3))
    assert ObstacleMap([Circle((10.0, 0.0), 0.3)]).containing((11.0, 1.0)) == []
    message = _refusal(valid_data)
    assert message.startswith("goals[0] [10.0, 0.0, 0.0] puts the team's footprint inside")
    assert "obstacles[1] Circle(center=(10.0, 0.0), radius=0.3)" in message
    # Depth: the radius plus the centre's depth below the plate's edge, 0.3 + 1.3 m.
    assert "overlap depths: the payload plate 1.600 m." in message
    assert "robot" not in message.split("overlap depths:")[1].split(".")[0]
    assert "Move the goal or the obstacle" in message


def test_a_goal_where_only_a_robot_body_meets_an_obstacle_is_refused(valid_data):
    # Behind robot 2 (offset point (9, -1)): 0.25 m clear of the plate, 0.55 m from the
    # offset point, so a body turned towards it reaches 0.751 - 0.55 = 0.201 m into it.
    valid_data["obstacles"].append(_circle([8.4, -1.0], 0.05))
    message = _refusal(valid_data)
    assert re.search(r"overlap depths: robot 2's body 0\.201 m\.", message), message
    assert "the payload plate 0." not in message
    # 0.05 m farther out, the body cannot reach it whatever its heading.
    valid_data["obstacles"][-1] = _circle([8.4 - (REACH - 0.55) - 0.05, -1.0], 0.05)
    assert Scenario.from_dict(valid_data).obstacles[-1].radius == 0.05


def test_the_plate_turns_with_the_goal_heading(valid_data):
    # A 4 m by 2 m rectangle: its plate is 4.6 m long and 2.6 m wide along the shape's x axis.
    rectangle = [[2.0, 1.0], [2.0, -1.0], [-2.0, -1.0], [-2.0, 1.0]]
    robots = [[x - 0.2, y, 0.0] for x, y in rectangle]
    data = {**valid_data, "shape": rectangle, "robots": robots}
    data["obstacles"] = [_circle([10.0, 2.0], 0.1)]
    assert Scenario.from_dict({**data, "goals": [[10.0, 0.0, 0.0]]}).goals.shape == (1, 3)
    turned = {**data, "goals": [[10.0, 0.0, math.pi / 2]]}
    message = _refusal(turned)  # the plate now reaches y = 2.3 m: 0.3 m past the centre + 0.1
    assert "overlap depths: the payload plate 0.400 m." in message
    assert "4.600 x 2.600 m at [10.000, 0.000], yaw 1.571 rad" in message


def test_every_goal_is_checked_and_named(valid_data):
    valid_data["goals"] = [[10.0, 0.0, 0.0], [10.0, 10.0, 0.5], [0.0, 10.0, 0.0]]
    valid_data["obstacles"] = [
        _circle([5.0, 5.0], 0.5),
        {"u_shape": {"center": [0.5, 11.0], "width": 3.0, "depth": 2.0, "thickness": 0.3}},
    ]
    message = _refusal(valid_data)
    assert message.startswith("goals[2] [0.0, 10.0, 0.0] puts the team's footprint inside ")
    assert "obstacles[1] Compound(parts=(Box(" in message
    # Robots 1 and 3 (offset points (1, 9) and (-1, 11)) are 0.5 m from an arm and the base,
    # robot 2 (-1, 9) is 0.707 m from the corner where they meet, robot 0 1.2 m from both.
    depths = dict(re.findall(r"(the payload plate|robot \d's body) ([0-9.]+) m", message))
    assert depths == {
        "the payload plate": "1.100",
        "robot 1's body": "0.251",
        "robot 2's body": f"{REACH - math.hypot(0.5, 0.5):.3f}",
        "robot 3's body": "0.251",
    }


def test_a_start_body_overlap_gives_its_depth(valid_data):
    # Robot 0's body spans x in [0.305, 1.295]: a box from x = 1.195 overlaps it by 0.1 m.
    valid_data["obstacles"] = [{"box": {"center": [1.395, 1.0], "size": [0.4, 0.4]}}]
    message = _refusal(valid_data)
    assert message.startswith("robot 0's footprint at [0.8, 1.0, 0.0] meets obstacles[0] Box(")
    assert "at the start: they overlap by 0.100 m; move the robot or the obstacle" in message
    valid_data["obstacles"] = [{"box": {"center": [1.505, 1.0], "size": [0.4, 0.4]}}]
    assert Scenario.from_dict(valid_data).n == 4  # 0.01 m clear


def test_a_plate_mounted_at_the_start_must_be_clear(valid_data):
    # A post in the middle of the square (the centroid of the offset points), clear of every
    # robot body: fine while the team forms around it, impossible with the plate mounted.
    valid_data["obstacles"] = [_circle([0.0, 0.0], 0.2)]
    assert not Scenario.from_dict(valid_data).payload_mounted
    message = _refusal({**valid_data, "payload_mounted": True})
    assert message.startswith("the payload plate mounted at the start (2.600 x 2.600 m at ")
    # 0.2 m of radius + 1.3 m from the centre to the plate's edge.
    assert (
        "meets obstacles[0] Circle(center=(0.0, 0.0), radius=0.2): they overlap by 1.500 m"
        in message
    )
    assert "or set payload_mounted to false" in message


def test_the_checked_plate_is_the_plate_the_world_mounts(valid_data):
    data = {**valid_data, "payload_mounted": True, "payload": {"margin": 0.45}}
    data["robots"] = [
        [x + 0.03 * i, y - 0.01 * i, 0.02 * i]
        for i, (x, y, _) in enumerate(
            [[0.8, 1.0, 0.0], [0.8, -1.0, 0.0], [-1.2, -1.0, 0.0], [-1.2, 1.0, 0.0]]
        )
    ]
    data["controller"] = {"carry_threshold": 0.2, "reform_threshold": 0.4}
    scenario = Scenario.from_dict(data)
    simulation = TransportSimulation(scenario)
    (plate,) = [s for s in simulation.world.space.shapes if s.collision_type == Layer.PAYLOAD]
    mounted = np.array([plate.body.local_to_world(v) for v in plate.get_vertices()])
    points = offset_points(scenario.robots, 0.2)
    start = NavigationTask(scenario.heading_weights, scenario.shape).formation_pose(points)
    checked = plate_footprint(
        placed_shape(scenario.shape, start), float(start[2]), 0.2, PayloadSpec(margin=0.45)
    )
    gaps = np.linalg.norm(mounted[:, None, :] - checked.vertices()[None, :, :], axis=2)
    assert mounted.shape == (4, 2) and gaps.min(axis=1).max() < 1e-9  # the same four corners
    assert gaps.min(axis=0).max() < 1e-9


def test_files_and_code_get_the_same_check(tmp_path, valid_data):
    valid_data["obstacles"].append(_circle([10.0, 0.0], 0.3))
    expected = _refusal(valid_data)
    path = tmp_path / "impossible.yaml"
    path.write_text(yaml.safe_dump(valid_data))
    with pytest.raises(ValueError) as from_file:
        load_scenario(path)
    assert str(from_file.value) == f"{path}: {expected}"
    arguments = {key: valid_data[key] for key in ("robots", "shape", "heading_weights", "goals")}
    obstacles = (Circle((5.0, 5.0), 0.5), Circle((10.0, 0.0), 0.3))
    with pytest.raises(ValueError) as in_code:
        Scenario(**arguments, obstacles=obstacles)
    assert str(in_code.value) == expected
    fine = Scenario(**arguments, obstacles=obstacles[:1])
    with pytest.raises(ValueError) as changed:
        fine.with_changes(obstacles=obstacles)
    assert str(changed.value) == expected


SEEDS = range(300)


@pytest.fixture(scope="module")
def random_scenarios() -> list[Scenario]:
    return [random_scenario(seed) for seed in SEEDS]  # each one has passed the check


def test_random_goal_footprints_keep_the_corridor_margin(random_scenarios):
    """The goal's footprint lies within the passing clearance c of the goal, and the obstacles
    keep c + corridor_margin / 2 (0.25 m) from the path: the footprint keeps 0.25 m."""
    for scenario in random_scenarios:
        obstacles = ObstacleMap(scenario.obstacles)
        (goal,) = scenario.goals
        points = placed_shape(scenario.shape, goal)
        for point in points:
            assert obstacles.disc_overlaps(point, REACH + 0.25) == {}, scenario.name
        plate = plate_footprint(points, goal[2], 0.2, scenario.payload)
        assert obstacles.overlaps(plate) == {}, scenario.name
        corners = plate.vertices()
        for start, end in zip(corners, np.roll(corners, -1, axis=0), strict=True):
            assert obstacles.near_segment(start, end, 0.25) == [], scenario.name


def test_random_scenarios_are_checked_like_any_other(random_scenarios):
    """A post dropped at the goal or under a start robot is caught, in every draw."""
    for scenario in random_scenarios:
        k = len(scenario.obstacles)
        goal = tuple(scenario.goals[0, :2].tolist())
        with pytest.raises(ValueError, match=rf"^goals\[0\] .* inside obstacles\[{k}\] "):
            scenario.with_changes(obstacles=(*scenario.obstacles, Circle(goal, 0.1)))
        robot = tuple(scenario.robots[0, :2].tolist())
        with pytest.raises(ValueError, match=rf"^robot 0's footprint .* meets obstacles\[{k}\] "):
            scenario.with_changes(obstacles=(*scenario.obstacles, Circle(robot, 0.1)))


def test_a_compound_overlap_is_its_deepest_part():
    u = Compound.u_shape((0.0, 0.0), width=3.0, depth=2.0, thickness=0.4)
    obstacles = ObstacleMap([Circle((10.0, 10.0), 1.0), u])
    # The base spans x in [-1.0, -0.6]: a box over it from x = -1.2 to -0.7 overlaps it by
    # 0.3 m (the box must move 0.3 m towards -x to clear it).
    assert obstacles.overlaps(Box((-0.95, 0.0), (0.5, 0.5))) == {1: pytest.approx(0.3)}
    assert obstacles.overlaps(Box((-1.5, 0.0), (0.5, 0.5))) == {}
    assert obstacles.disc_overlaps((-0.8, 0.0), 0.5) == {1: pytest.approx(0.7)}
    assert obstacles.disc_overlaps((10.0, 11.5), 0.75) == {0: pytest.approx(0.25)}
    # Touching counts, at depth 0 (pymunk reports shapes that share an edge).
    assert ObstacleMap([Box((0.0, 0.0), (1.0, 1.0))]).overlaps(Box((1.0, 0.0), (1.0, 1.0))) == {
        0: 0.0
    }
