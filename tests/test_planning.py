"""The global planner: waypoints that keep the team's clearance, checked by brute force."""

import itertools
import math

import numpy as np
import pymunk
import pytest

from hqp_env.common.unicycle import offset_points
from hqp_env.control.tasks import NavigationTask
from hqp_env.planning import plan_waypoints, team_clearance
from hqp_env.planning.geometry import convex_parts, segment_clearance
from hqp_env.scenarios import BUILTIN_NAMES, builtin_scenario, random_scenario
from hqp_env.scenarios.geometry import ObstacleMap, passing_clearance
from hqp_env.sim.mission import run_mission
from hqp_env.world.obstacles import Box, Circle, Compound, Polygon, build_shapes

SAMPLE_SPACING = 0.02  # [m] between the points checked along a path segment


def _start_centroid(scenario):
    points = offset_points(scenario.robots, scenario.params.offset_length)
    return NavigationTask(scenario.heading_weights, scenario.shape).formation_pose(points)[:2]


def _paths(scenario, waypoints):
    """Each leg's polyline: its start, its waypoints, its goal."""
    starts = np.vstack((_start_centroid(scenario), scenario.goals[:-1, :2]))
    return [
        np.vstack((start, points, goal[:2]))
        for start, points, goal in zip(starts, waypoints, scenario.goals, strict=True)
    ]


def _obstacle_distances(obstacles, points):
    """Signed distance [m] of each point to the nearest obstacle, by pymunk's point query."""
    space = pymunk.Space(threaded=False)
    shapes = [
        shape for obstacle in obstacles for shape in build_shapes(obstacle, space.static_body)
    ]
    space.add(*shapes)
    return np.array(
        [min(shape.point_query(tuple(point)).distance for shape in shapes) for point in points]
    )


def _assert_clear(scenario, waypoints, clearance):
    """Every path segment keeps ``clearance`` from every obstacle (samples and segment query)."""
    obstacles = ObstacleMap(scenario.obstacles)
    for path in _paths(scenario, waypoints):
        samples = []
        for start, end in itertools.pairwise(path):
            assert obstacles.near_segment(start, end, clearance - 1e-6) == []
            count = max(2, math.ceil(np.linalg.norm(end - start) / SAMPLE_SPACING) + 1)
            samples.append(start + np.linspace(0.0, 1.0, count)[:, None] * (end - start))
        if scenario.obstacles:
            assert _obstacle_distances(scenario.obstacles, np.vstack(samples)).min() >= (
                clearance - 1e-9
            )


def _with_obstacle_across(seed):
    """A random scenario with a box across the middle of its straight path."""
    scenario = random_scenario(seed, goal_distance=(12.0, 15.0))
    middle = 0.5 * (_start_centroid(scenario) + scenario.goals[0, :2])
    blocker = Box(tuple(middle), (1.0, 0.6), 0.7 * seed)
    return scenario.with_changes(obstacles=(*scenario.obstacles, blocker))


def _square_team(goals, obstacles):
    """The 2 m square of sim1 (payload mounted) with other goals and obstacles."""
    return builtin_scenario("sim1").with_changes(goals=goals, obstacles=tuple(obstacles))


@pytest.mark.parametrize("name", BUILTIN_NAMES)
def test_built_in_waypoints_keep_the_team_clearance(name):
    scenario = builtin_scenario(name)
    waypoints = plan_waypoints(scenario)
    assert len(waypoints) == scenario.goals.shape[0]
    assert all(points.ndim == 2 and points.shape[1] == 2 for points in waypoints)
    _assert_clear(scenario, waypoints, team_clearance(scenario))


@pytest.mark.parametrize("seed", range(0, 40, 4))
def test_random_waypoints_keep_the_team_clearance_around_an_obstacle_across_the_path(seed):
    scenario = _with_obstacle_across(seed)
    (waypoints,) = plan_waypoints(scenario)
    assert waypoints.shape[0] >= 1, "the box across the path must be passed round"
    _assert_clear(scenario, [waypoints], team_clearance(scenario))


@pytest.mark.parametrize("seed", range(1, 40, 4))
def test_random_scenarios_keep_their_straight_corridor(seed):
    scenario = random_scenario(seed)
    waypoints = plan_waypoints(scenario)
    assert [points.shape for points in waypoints] == [(0, 2)]


def test_the_clearance_is_the_passing_clearance_unless_the_team_rows_keep_more():
    scenario = builtin_scenario("sim2")
    passing = passing_clearance(scenario.shape, scenario.payload.margin, 0.8)
    assert team_clearance(scenario) == pytest.approx(passing)
    wider = scenario.with_changes(
        controller={"team_safety_distance": passing + 0.5}, sensor_range=passing + 1.5
    )
    assert team_clearance(wider) == pytest.approx(passing + 0.5)


@pytest.mark.parametrize("name", ["sim1", "sim2", "experiment"])
def test_straight_free_legs_give_no_waypoints(name):
    scenario = builtin_scenario(name)
    assert [points.shape for points in plan_waypoints(scenario)] == [(0, 2)] * len(scenario.goals)


def test_an_obstacle_is_passed_round_exactly_when_it_comes_within_the_clearance():
    clearance = team_clearance(builtin_scenario("sim1"))
    radius = 0.5

    def waypoints_with_circle_off_the_path_by(distance):
        circle = Circle((5.0, -(radius + distance)), radius)  # path: (0, 0) to (10, 0)
        return plan_waypoints(_square_team([[10.0, 0.0, 0.0]], [circle]))[0]

    assert waypoints_with_circle_off_the_path_by(clearance + 0.01).shape == (0, 2)
    beside = waypoints_with_circle_off_the_path_by(clearance - 0.01)
    assert beside.shape[0] >= 1
    assert beside[:, 1].min() > 0.0, "the path bends away from the circle"


@pytest.mark.parametrize("arc_step", [math.pi / 8, math.pi / 32])
def test_the_path_round_a_disc_is_between_the_exact_shortest_and_its_circumscribed_bound(
    arc_step,
):
    scenario = _square_team([[12.0, 0.0, 0.0]], [Circle((6.0, 0.0), 0.5)])
    start = _start_centroid(scenario)
    np.testing.assert_allclose(start, [0.0, 0.0], atol=1e-12)  # the disc is halfway
    half = 6.0
    (waypoints,) = plan_waypoints(scenario, arc_step=arc_step)
    path = np.vstack((start, waypoints, [12.0, 0.0]))
    length = float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())

    def shortest_round(rho):
        # Tangent, arc, tangent round a disc of radius rho centred between the ends.
        return 2.0 * math.sqrt(half**2 - rho**2) + rho * (math.pi - 2.0 * math.acos(rho / half))

    rho = 0.5 + team_clearance(scenario)
    assert shortest_round(rho) <= length <= shortest_round(rho / math.cos(0.5 * arc_step))
    _assert_clear(scenario, [waypoints], team_clearance(scenario))


def test_a_goal_walled_in_raises_naming_the_leg():
    room = Compound(
        (
            Box((12.0, 4.0), (8.4, 0.4)),
            Box((12.0, -4.0), (8.4, 0.4)),
            Box((8.0, 0.0), (0.4, 8.4)),
            Box((16.0, 0.0), (0.4, 8.4)),
        )
    )
    scenario = _square_team([[3.0, 0.0, 0.0], [12.0, 0.0, 0.0]], [room])
    with pytest.raises(ValueError, match=r"leg 1 \(to goals\[1\]\).*no path.*wall the goal off"):
        plan_waypoints(scenario)
    # The first leg, outside the room, is free.
    assert plan_waypoints(scenario.with_changes(goals=[[3.0, 0.0, 0.0]]))[0].shape == (0, 2)


def test_a_gap_narrower_than_the_team_is_not_taken():
    clearance = team_clearance(builtin_scenario("sim1"))
    gap = 2.0 * clearance - 0.2  # room for the centroid between the pillars, not for the team
    pillars = [Circle((6.0, 0.5 * gap + 0.5), 0.5), Circle((6.0, -0.5 * gap - 0.5), 0.5)]
    scenario = _square_team([[12.0, 0.0, 0.0]], pillars)
    (waypoints,) = plan_waypoints(scenario)
    assert np.abs(waypoints[:, 1]).max() > 0.5 * gap + 1.0 + clearance - 0.01, "goes round"
    _assert_clear(scenario, [waypoints], clearance)
    apart = [
        Circle((6.0, y + math.copysign(0.15, y)), 0.5) for y in (0.5 * gap + 0.5, -0.5 * gap - 0.5)
    ]
    wide = _square_team([[12.0, 0.0, 0.0]], apart)
    assert plan_waypoints(wide)[0].shape == (0, 2)


def test_a_goal_closer_than_the_clearance_to_an_obstacle_raises():
    triangle = Polygon(((12.0, 3.0), (13.0, 3.0), (12.5, 4.0)))  # 2 m from the goal
    scenario = _square_team([[12.0, 1.0, 0.0]], [triangle])
    with pytest.raises(ValueError, match=r"leg 0.*goal \[12.0, 1.0\] is 2.000 m from obstacles"):
        plan_waypoints(scenario)
    assert plan_waypoints(scenario, clearance=1.9)[0].shape == (0, 2)


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"clearance": 0.0}, "clearance must be a finite distance > 0"),
        ({"clearance": math.nan}, "clearance must be a finite distance > 0"),
        ({"arc_step": 0.0}, r"arc_step must be an angle in \(0, π/2\]"),
        ({"arc_step": 2.0}, r"arc_step must be an angle in \(0, π/2\]"),
    ],
)
def test_bad_options_raise(options, message):
    with pytest.raises(ValueError, match=message):
        plan_waypoints(builtin_scenario("u_trap"), **options)


def test_u_trap_with_the_planner_reaches_its_goal_without_collision():
    scenario = builtin_scenario("u_trap")
    waypoints = plan_waypoints(scenario)
    log = run_mission(scenario, waypoints=waypoints)
    assert log.reached_all_goals, f"goal reached at {log.goal_times}"
    assert log.collision_steps == 0
    assert not log.fallbacks.any()
    centroids = offset_points(log.poses.reshape(-1, 3), 0.2).reshape(*log.poses.shape[:2], 2)
    centroids = centroids.mean(axis=1)
    (u,) = scenario.obstacles
    u_top = max(part.vertices()[:, 1].max() for part in u.parts)
    assert np.abs(centroids[:, 1]).max() > u_top + 2.0, "the team went round the U"
    # The controller's team rows keep the centroid at the planned clearance (to 1 cm).
    assert _obstacle_distances(scenario.obstacles, centroids).min() > (
        team_clearance(scenario) - 0.01
    )


def test_the_planner_takes_a_random_team_round_a_box_across_its_path():
    scenario = _with_obstacle_across(0)
    log = run_mission(scenario, waypoints=plan_waypoints(scenario))
    assert log.reached_all_goals, f"goal reached at {log.goal_times}"
    assert log.collision_steps == 0
    assert not log.fallbacks.any()


@pytest.mark.parametrize("clockwise", [False, True])
def test_a_polygon_across_the_path_is_passed_round_in_either_vertex_order(clockwise):
    angles = np.linspace(0.0, 2.0 * math.pi, 6, endpoint=False) + 0.2
    hexagon = np.column_stack((6.0 + 0.8 * np.cos(angles), 0.3 + 0.8 * np.sin(angles)))
    vertices = hexagon[::-1] if clockwise else hexagon
    scenario = _square_team([[12.0, 0.0, 0.0]], [Polygon(tuple(map(tuple, vertices)))])
    (waypoints,) = plan_waypoints(scenario)
    assert waypoints.shape[0] >= 1
    _assert_clear(scenario, [waypoints], team_clearance(scenario))


@pytest.mark.parametrize(
    "obstacle",
    [
        Circle((0.5, -0.2), 0.7),
        Box((0.3, 0.1), (1.6, 0.8), 0.6),
        Polygon(((-0.5, -0.6), (1.0, -0.4), (0.6, 0.9), (-0.4, 0.5))),
        Polygon(((-0.4, 0.5), (0.6, 0.9), (1.0, -0.4), (-0.5, -0.6))),  # clockwise
    ],
)
def test_segment_clearance_matches_sampled_point_queries(obstacle):
    (part,) = convex_parts([obstacle])
    rng = np.random.default_rng(3)
    inside = part.core.mean(axis=0)
    starts = np.vstack((inside, inside, rng.uniform(-3.0, 3.0, (38, 2))))
    # A point deep inside, a segment leaving from it, 10 points, 28 segments.
    ends = np.vstack((inside, [3.0, 3.0], starts[2:12], rng.uniform(-3.0, 3.0, (28, 2))))
    got = segment_clearance(starts, ends, part)
    for start, end, clearance in zip(starts, ends, got, strict=True):
        samples = start + np.linspace(0.0, 1.0, 1001)[:, None] * (end - start)
        distances = _obstacle_distances([obstacle], samples)
        if distances.min() <= 0.0:  # the segment meets the obstacle
            inside_core = part.radius == 0 and distances.min() < 0
            assert clearance <= 0.0 and (not inside_core or clearance == 0.0)
        else:
            spacing = np.linalg.norm(end - start) / 1000
            assert distances.min() - 0.5 * spacing - 1e-9 <= clearance <= distances.min() + 1e-9
