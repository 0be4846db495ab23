"""The pygame renderer: frames, projected geometry, error colours, the window, bad input."""

import math

import numpy as np
import pygame
import pytest

from hqp_env.rendering.palette import (
    ERROR_SCALE,
    FLOOR,
    GRID,
    OBSTACLE,
    PLATE,
    error_colors,
    robot_color,
)
from hqp_env.rendering.render import MIN_HEIGHT, MIN_WIDTH, TransportRenderer
from hqp_env.rendering.viewport import scenario_bounds
from hqp_env.scenarios import Scenario, builtin_scenario
from hqp_env.sim.simulation import TransportSimulation
from hqp_env.world import Box, Circle, Compound, Polygon, RobotSpec


@pytest.fixture(autouse=True)
def headless(monkeypatch):
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")


def triangle(**changes):
    """Three robots facing +x, robot 1 out of the shape (so the team starts in S1)."""
    data = dict(
        robots=[[0.8, 0.0, 0.0], [-1.4, 1.7, 0.0], [-1.2, -1.5, 0.0]],
        shape=[[1.0, 0.0], [-1.0, 1.5], [-1.0, -1.5]],
        heading_weights=[1.0, 0.0, 0.0],
        goals=[[6.0, 0.0, 0.0]],
    )
    data.update(changes)
    return Scenario(**data)


def mounted_square(**changes):
    """Four robots in a 3 m square, payload mounted, the goal far ahead."""
    side = 1.5
    square = [[side, side], [side, -side], [-side, -side], [-side, side]]
    data = dict(
        robots=[[x - 0.2, y, 0.0] for x, y in square],
        shape=square,
        heading_weights=[0.5, 0.5, 0.0, 0.0],
        goals=[[8.0, 0.0, 0.0]],
        payload_mounted=True,
    )
    data.update(changes)
    return Scenario(**data)


def pixel(frame, renderer, point):
    u, v = np.rint(renderer.viewport.to_pixels(np.asarray(point, dtype=float))).astype(int)
    return tuple(frame[v, u].tolist())


def window(frame, renderer, point, half=2):
    u, v = np.rint(renderer.viewport.to_pixels(np.asarray(point, dtype=float))).astype(int)
    return frame[v - half : v + half + 1, u - half : u + half + 1].reshape(-1, 3).astype(int)


def test_frame_has_the_documented_shape_and_type():
    scenario = builtin_scenario("sim2")
    simulation = TransportSimulation(scenario)
    for width, height in ((640, 480), (MIN_WIDTH, MIN_HEIGHT), (801, 333)):
        renderer = TransportRenderer(scenario, width=width, height=height)
        frame = renderer.draw(simulation)
        assert frame.shape == (height, width, 3)
        assert frame.dtype == np.uint8
        assert frame.flags.c_contiguous and frame.flags.writeable


def test_the_view_holds_the_whole_scenario_with_y_up():
    scenario = builtin_scenario("u_trap")
    renderer = TransportRenderer(scenario, width=500, height=400, margin=0.5)
    x_min, y_min, x_max, y_max = scenario_bounds(scenario, RobotSpec())
    corners = renderer.viewport.to_pixels(np.array([[x_min, y_min], [x_max, y_max]]))
    assert np.all(corners >= 0) and np.all(corners[:, 0] <= 500) and np.all(corners[:, 1] <= 400)
    assert corners[0, 1] > corners[1, 1], "a larger y is higher up on screen"
    pixels = np.array([[10.0, 20.0], [250.5, 399.0]])
    assert np.allclose(renderer.viewport.to_pixels(renderer.viewport.to_world(pixels)), pixels)


def test_robots_are_drawn_at_their_poses_and_the_frame_follows_them():
    scenario = triangle()
    simulation = TransportSimulation(scenario)
    renderer = TransportRenderer(scenario)
    before = renderer.draw(simulation)
    for _ in range(40):
        simulation.advance(np.tile([0.5, 0.2], (3, 1)))
    assert not simulation.world.payload_mounted
    after = renderer.draw(simulation)
    assert not np.array_equal(before, after)
    for frame, poses in ((before, scenario.robots), (after, simulation.world.readout.poses)):
        for index, (x, y, _) in enumerate(poses):
            assert pixel(frame, renderer, (x, y)) == robot_color(index)
    start = scenario.robots[0, :2]
    assert np.linalg.norm(simulation.world.readout.poses[0, :2] - start) > 0.8
    assert pixel(after, renderer, start) != robot_color(0), "robot 0 has left its start"


def test_obstacles_cover_their_projected_geometry():
    box = Box((3.0, 4.0), (2.0, 0.6), math.radians(30.0))
    obstacles = (
        Circle((-3.0, 4.0), 0.7),
        box,
        Polygon(((6.0, -4.0), (8.0, -4.0), (7.0, -2.5))),
        Compound.u_shape((-4.0, -4.0), 2.0, 1.5, 0.3),
    )
    renderer = TransportRenderer(triangle(obstacles=obstacles))
    frame = renderer.draw(TransportSimulation(triangle(obstacles=obstacles)))
    inside = [(-3.0, 4.0), (-3.0, 4.6), (7.0, -3.5)]
    c, s = math.cos(box.angle), math.sin(box.angle)
    rotation = np.array([[c, -s], [s, c]])
    inside.append(tuple(np.asarray(box.center) + rotation @ (0.85, 0.2)))
    inside += [part.center for part in obstacles[3].parts]
    for point in inside:
        assert pixel(frame, renderer, point) == OBSTACLE, point
    # Inside the box's axis-aligned bounding box but outside the rotated box.
    outside = box.vertices().max(axis=0) - 0.15
    local = rotation.T @ (outside - box.center)
    assert abs(local[0]) > 0.5 * box.size[0] or abs(local[1]) > 0.5 * box.size[1]
    assert pixel(frame, renderer, outside) != OBSTACLE
    assert pixel(frame, renderer, (-4.0, -4.0)) != OBSTACLE, "the U is open inside"


def two_robots(gap):
    """Two robots facing +x whose offset points are ``gap`` apart (desired: 2 m)."""
    half = 0.5 * gap
    return Scenario(
        robots=[[-0.2, half, 0.0], [-0.2, -half, 0.0]],
        shape=[[0.0, 1.0], [0.0, -1.0]],
        heading_weights=[1.0, 0.0],
        goals=[[6.0, 0.0, 0.0]],
    )


def test_edge_colour_shows_the_inter_distance_error():
    limit = 0.1
    shades = {}
    for gap in (2.0, 2.0 + 0.5 * limit, 3.0):
        scenario = two_robots(gap)
        renderer = TransportRenderer(scenario, error_limit=limit)
        frame = renderer.draw(TransportSimulation(scenario))
        colours = window(frame, renderer, (0.0, 0.0))  # around the edge's midpoint
        nearest = np.abs(colours[None] - ERROR_SCALE[:, None]).sum(axis=2).min(axis=1)
        shades[gap] = int(np.argmin(nearest))
        assert nearest.min() < 10, "the edge has the scale's colour"
    assert shades == {2.0: 0, 2.0 + 0.5 * limit: 1, 3.0: 2}, "green, yellow, red"


def test_error_colour_scale():
    colours = error_colors(np.array([0.0, 0.05, -0.1, 0.1, 3.0, 0.025]), 0.1)
    assert colours.dtype == np.uint8
    assert np.array_equal(colours[:5], ERROR_SCALE[[0, 1, 2, 2, 2]].astype(np.uint8))
    assert np.array_equal(colours[5], np.rint(ERROR_SCALE[:2].mean(axis=0)).astype(np.uint8))


def test_mounted_payload_plate_is_drawn_translucent():
    unmounted, mounted = mounted_square(payload_mounted=False), mounted_square()
    renderer = TransportRenderer(unmounted)
    free = renderer.draw(TransportSimulation(unmounted))
    carried = renderer.draw(TransportSimulation(mounted))
    assert renderer.viewport == TransportRenderer(mounted).viewport
    point = (0.8, 0.1)  # inside the plate, between the robots and the edges
    floor, plate = np.array(pixel(free, renderer, point)), np.array(pixel(carried, renderer, point))
    assert tuple(floor) in (FLOOR, GRID)
    low, high = np.minimum(floor, PLATE[:3]), np.maximum(floor, PLATE[:3])
    assert np.all(plate >= low) and np.all(plate <= high) and np.any(plate != floor)


def test_reset_clears_the_trails():
    scenario = triangle()
    simulation = TransportSimulation(scenario)
    renderer = TransportRenderer(scenario)
    for _ in range(60):  # 3 s at 0.5 m/s: the trails reach out from under the bodies
        renderer.draw(simulation)
        simulation.advance(np.tile([0.5, 0.0], (3, 1)))
    with_trails = renderer.draw(simulation)
    renderer.reset()
    without = renderer.draw(simulation)
    assert not np.array_equal(with_trails, without)
    assert np.array_equal(without, TransportRenderer(scenario).draw(simulation))


def test_a_new_scenario_refits_the_view():
    renderer = TransportRenderer(triangle())
    first = renderer.viewport
    renderer.draw(TransportSimulation(builtin_scenario("sim2")))
    assert renderer.viewport != first
    assert renderer.viewport == TransportRenderer(builtin_scenario("sim2")).viewport


def test_show_opens_a_window_under_the_dummy_driver_and_close_is_safe_twice():
    scenario = triangle()
    renderer = TransportRenderer(scenario, width=400, height=300)
    frame = renderer.draw(TransportSimulation(scenario))
    renderer.show(frame, 1000)
    renderer.show(frame, 1000.0)
    screen = pygame.display.get_surface()
    assert screen is not None and screen.get_size() == (400, 300)
    assert tuple(screen.get_at((200, 150)))[:3] == tuple(frame[150, 200])
    renderer.close()
    assert not pygame.display.get_init()
    renderer.close()
    TransportRenderer(scenario).close()


@pytest.mark.parametrize("value", [0, 100, 640.5, True, "640", None])
@pytest.mark.parametrize("name", ["width", "height"])
def test_bad_frame_size_is_a_clear_error(name, value):
    with pytest.raises(ValueError, match=f"{name} must be an integer number of pixels >="):
        TransportRenderer(triangle(), **{name: value})


@pytest.mark.parametrize(
    ("keywords", "message"),
    [
        ({"error_limit": 0.0}, "error_limit must be"),
        ({"error_limit": math.nan}, "error_limit must be"),
        ({"margin": -1.0}, "margin must be"),
        ({"trail_length": 1}, "trail_length must be"),
    ],
)
def test_bad_settings_are_clear_errors(keywords, message):
    with pytest.raises(ValueError, match=message):
        TransportRenderer(triangle(), **keywords)


def test_show_rejects_bad_frames_and_rates():
    renderer = TransportRenderer(triangle())
    with pytest.raises(ValueError, match=r"shape \(height, width, 3\) and dtype uint8"):
        renderer.show(np.zeros((480, 640, 3)), 30)
    with pytest.raises(ValueError, match="fps must be"):
        renderer.show(np.zeros((480, 640, 3), dtype=np.uint8), 0)
    renderer.close()


def test_draw_still_works_once_every_goal_is_reached():
    scenario = mounted_square(goals=[[0.0, 0.0, 0.0]])
    simulation = TransportSimulation(scenario)
    renderer = TransportRenderer(scenario)
    before = renderer.draw(simulation)
    simulation.advance()
    assert simulation.done
    after = renderer.draw(simulation)
    assert after.shape == before.shape
    assert not np.array_equal(before, after), "the target and the status are gone"


class WithoutStage:
    """A controller with only ``step`` and ``reset`` (what the simulation asks for)."""

    def __init__(self, inner):
        self._inner = inner

    def step(self, *args):
        return self._inner.step(*args)

    def reset(self, stage):
        self._inner.reset(stage)


@pytest.mark.parametrize("mounted", [False, True])
def test_a_controller_without_a_stage_shows_the_stage_of_the_payload(mounted):
    scenario = mounted_square(payload_mounted=mounted)
    frames = []
    for wrap in (False, True):
        simulation = TransportSimulation(scenario)
        if wrap:
            simulation.controller = WithoutStage(simulation.controller)
        frames.append(TransportRenderer(scenario).draw(simulation))
    assert np.array_equal(frames[0], frames[1])
