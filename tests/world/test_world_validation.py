"""Bad inputs raise ValueError with a message that names the value and the fix."""

import math

import numpy as np
import pytest

from hqp_env.world import (
    Box,
    Circle,
    Compound,
    Disturbances,
    PayloadSpec,
    Polygon,
    RobotSpec,
    World,
)


@pytest.fixture
def world(square_poses):
    return World(square_poses)


@pytest.mark.parametrize(
    ("commands", "message"),
    [
        (np.zeros((3, 2)), r"shape \(4, 2\).*got shape \(3, 2\)"),
        (np.zeros(8), r"shape \(4, 2\).*got shape \(8,\)"),
        (np.zeros((4, 3)), r"shape \(4, 2\)"),
        ([[0.1, 0.0], [math.nan, 0.0], [0.0, 0.0], [0.0, math.inf]], r"finite; robots \[1, 3\]"),
    ],
)
def test_bad_commands(world, commands, message):
    with pytest.raises(ValueError, match=message):
        world.step(commands)
    assert world.time == 0.0


@pytest.mark.parametrize(
    ("poses", "message"),
    [
        (np.zeros((4, 2)), r"shape \(n, 3\).*got shape \(4, 2\)"),
        (np.zeros((0, 3)), r"n >= 1"),
        ([[0.0, math.nan, 0.0]], r"finite; rows \[0\]"),
    ],
)
def test_bad_poses(poses, message):
    with pytest.raises(ValueError, match=message):
        World(poses)


def test_bad_sensing_poses_and_range(world):
    with pytest.raises(ValueError, match=r"one row per robot, shape \(4, 3\)"):
        world.sense(1.0, poses=np.zeros((2, 3)))
    for sensor_range in (0.0, -1.0, math.nan, -math.inf):
        with pytest.raises(ValueError, match=r"sensor_range must be finite or math.inf and > 0"):
            world.sense(sensor_range)
    for sensor_range in (True, "1.0", None):
        with pytest.raises(ValueError, match=r"sensor_range must be a number \[m\]"):
            world.sense(sensor_range)


@pytest.mark.parametrize(
    ("build", "message"),
    [
        (lambda: Circle((0.0, 0.0), 0.0), r"Circle radius must be finite and > 0 \[m\]"),
        (lambda: Circle((0.0, 0.0), -1.0), "Circle radius"),
        (lambda: Circle((0.0, math.nan), 1.0), "Circle center must be two finite numbers"),
        (lambda: Box((0.0, 0.0), (1.0, 0.0)), r"Box size must be \(length, width\) > 0"),
        (lambda: Box((0.0, 0.0), (1.0, 1.0, 1.0)), "Box size must be two finite numbers"),
        (lambda: Box((0.0, 0.0), (1.0, 1.0), math.inf), "Box angle must be a finite"),
        (lambda: Polygon(((0.0, 0.0), (1.0, 0.0))), "at least 3 vertices"),
        (
            lambda: Polygon(((0, 0), (2, 0), (1, 0.5), (2, 2), (0, 2))),
            "not convex.*Compound of convex parts",
        ),
        (lambda: Polygon(((0, 0), (1, 0), (2, 0), (1, 1))), r"vertex 1 \(1.0, 0.0\) is collinear"),
        (lambda: Polygon(((0, 0), (1, 0), (1, 0), (0, 1))), "vertex 1 is repeated"),
        (
            lambda: Polygon([(math.cos(t), math.sin(t)) for t in np.arange(5) * 4 * math.pi / 5]),
            "crosses itself",
        ),
        (lambda: Compound(()), "at least one part"),
        (
            lambda: Compound((Compound((Circle((0, 0), 1.0),)),)),
            "part 0 must be a Circle, Box or Polygon, got Compound",
        ),
        (lambda: Compound.u_shape((0, 0), 1.0, 1.0, 0.6), "U thickness must satisfy"),
    ],
)
def test_bad_obstacles(build, message):
    with pytest.raises(ValueError, match=message):
        build()


def test_non_obstacle_in_the_world_is_refused(square_poses):
    with pytest.raises(ValueError, match="obstacles must be Circle, Box, Polygon or Compound"):
        World(square_poses, obstacles=[(0.0, 0.0, 1.0)])


def test_polygon_accepts_either_orientation_and_arrays():
    clockwise = Polygon(np.array([(0.0, 0.0), (0.0, 1.0), (1.0, 1.0), (1.0, 0.0)]))
    assert clockwise.vertices == ((0.0, 0.0), (0.0, 1.0), (1.0, 1.0), (1.0, 0.0))


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"actuator_lag": -0.1}, "actuator_lag values must be finite and >= 0"),
        ({"wheel_radius_ratio": 0.0}, "wheel_radius_ratio values must be finite and > 0"),
        ({"traction_scale": (1.0, math.nan)}, "traction_scale values must be finite and > 0"),
        ({"traction_scale": [[1.0]]}, "a number or a flat sequence"),
    ],
)
def test_bad_disturbances(kwargs, message):
    with pytest.raises(ValueError, match=message):
        Disturbances(**kwargs)


def test_disturbances_must_have_one_entry_per_robot(square_poses):
    with pytest.raises(ValueError, match="actuator_lag has 3 entries for 4 robots"):
        World(square_poses, disturbances=Disturbances(actuator_lag=(0.1, 0.1, 0.1)))


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"dt": 0.0}, r"dt must be finite and > 0 \[s\], got 0.0; give the control period"),
        ({"dt": math.nan}, r"dt must be finite and > 0 \[s\]"),
        ({"dt": True}, r"dt must be a number \[s\], got True"),
        ({"substeps": 0}, "substeps must be an integer >= 1"),
        ({"substeps": 2.5}, "substeps must be an integer >= 1"),
        ({"iterations": True}, "iterations must be an integer >= 1"),
        ({"collision_slop": -1e-3}, "collision_slop must be finite and >= 0"),
    ],
)
def test_bad_world_settings(square_poses, kwargs, message):
    with pytest.raises(ValueError, match=message):
        World(square_poses, **kwargs)


@pytest.mark.parametrize(
    ("build", "message"),
    [
        (lambda: RobotSpec(mass=0.0), "RobotSpec.mass must be finite and > 0"),
        (lambda: RobotSpec(traction_limit=math.inf), "RobotSpec.traction_limit"),
        (lambda: RobotSpec(contact_friction=-0.1), "contact_friction must be finite and >= 0"),
        (lambda: PayloadSpec(margin=0.0), "PayloadSpec.margin must be finite and > 0"),
        (lambda: PayloadSpec(mass=-20.0), "PayloadSpec.mass"),
        (lambda: PayloadSpec(mass=True), "PayloadSpec.mass must be a number, got True"),
        (lambda: RobotSpec(width="0.57"), "RobotSpec.width must be a number, got '0.57'"),
    ],
)
def test_bad_specs(build, message):
    with pytest.raises(ValueError, match=message):
        build()


def test_bad_noise_arguments(world):
    with pytest.raises(ValueError, match=r"numpy Generator.*default_rng"):
        world.observed_poses(42, 0.1)
    with pytest.raises(ValueError, match="position_std must be finite and >= 0"):
        world.observed_poses(np.random.default_rng(0), -0.1)
    with pytest.raises(ValueError, match="heading_std must be finite and >= 0"):
        world.observed_poses(np.random.default_rng(0), 0.1, math.nan)
