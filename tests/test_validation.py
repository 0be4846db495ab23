"""Bad input raises a ValueError that names the value and the fix."""

import numpy as np
import pytest

from hqp_env import ControllerParams, TransportController
from hqp_env.control.tasks import (
    FormationTask,
    NavigationTask,
    Proximity,
    individual_avoidance,
    team_avoidance,
)
from hqp_env.sim.kinematic_sim import KinematicSimulator

SQUARE = [[1.0, 1.0], [1.0, -1.0], [-1.0, -1.0], [-1.0, 1.0]]
FRONT = [0.5, 0.5, 0.0, 0.0]


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"offset_length": 0.0}, r"offset_length must be > 0, got 0.0 \(the controlled point"),
        ({"offset_length": -0.2}, "offset_length must be > 0"),
        ({"wheel_speed_min": 3.0, "wheel_speed_max": 2.0}, "greater than wheel_speed_max.*swap"),
        ({"wheel_speed_min": 1.0}, "must contain 0"),
        ({"wheel_radius": float("nan")}, "wheel_radius must be a finite number"),
        ({"formation_gain": -1.0}, "formation_gain must be > 0"),
        ({"reform_threshold": 0.01}, "reform_threshold .* must exceed carry_threshold"),
        ({"team_safety_distance": 0.0}, "team_safety_distance must be > 0 or None"),
    ],
)
def test_bad_parameters(kwargs, match):
    with pytest.raises(ValueError, match=match):
        ControllerParams(**kwargs)


@pytest.mark.parametrize(
    ("weights", "match"),
    [
        ([0.5, 0.5, 0.5, 0.0], "must sum to 1, got sum 1.5.*divide them by their sum"),
        ([0.25, 0.25, 0.25, 0.25], "all 1/n.*heading is undefined"),
        ([0.5, 0.5, 0.0], "one weight per shape point"),
        ([0.5, 0.0, 0.5, 0.0], "heading point coincides with the centroid"),
    ],
)
def test_bad_heading_weights(weights, match):
    with pytest.raises(ValueError, match=match):
        NavigationTask(weights, SQUARE)


@pytest.mark.parametrize(
    ("shape", "edges", "match"),
    [
        ([[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]], "complete", r"shape points 0 and 2 coincide"),
        ([[0.0, 0.0]], "complete", "n >= 2"),
        ([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]], "complete", "collinear shape"),
        ([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]], "minimal", "collinear with all earlier points"),
        (SQUARE, [[0, 1], [1, 2]], "fixes only"),
        (SQUARE, [[0, 4]], "among 0..3"),
        (SQUARE, "ring", "'complete', 'minimal' or index pairs"),
        ([[0.0, np.inf], [1.0, 0.0]], "complete", "non-finite"),
    ],
)
def test_bad_shapes_and_edges(shape, edges, match):
    with pytest.raises(ValueError, match=match):
        FormationTask(shape, edges)


def test_shape_and_robot_counts_that_differ():
    controller = TransportController(SQUARE, FRONT)
    with pytest.raises(ValueError, match=r"poses must have shape \(4, 3\) for the 4 robots"):
        controller.step(np.zeros((3, 3)), [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="one weight per shape point"):
        TransportController(SQUARE, [0.5, 0.5, 0.0])


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_non_finite_poses_and_goals(bad):
    controller = TransportController(SQUARE, FRONT)
    poses = np.zeros((4, 3))
    poses[:, :2] = SQUARE
    poses[2, 1] = bad
    with pytest.raises(ValueError, match=r"poses\[2\] is not finite"):
        controller.step(poses, [0.0, 0.0, 0.0])
    poses[2, 1] = -1.0
    with pytest.raises(ValueError, match="goal is not finite"):
        controller.step(poses, [0.0, bad, 0.0])
    with pytest.raises(ValueError, match=r"goal must be a formation pose \(x, y, psi\)"):
        controller.step(poses, [0.0, 0.0])


def test_malformed_readings_and_simulator_input():
    with pytest.raises(ValueError, match="points and normals of shape"):
        Proximity(np.zeros((2, 2)), np.zeros(3), np.zeros((3, 2)))
    with pytest.raises(ValueError, match="NaN or infinite"):
        Proximity(np.zeros((1, 2)), np.array([np.nan]), np.zeros((1, 2)))
    with pytest.raises(ValueError, match="one radius per centre"):
        KinematicSimulator(np.zeros((2, 3)), [[0.0, 0.0]], [1.0, 2.0])
    with pytest.raises(ValueError, match="radii must be > 0"):
        KinematicSimulator(np.zeros((2, 3)), [[0.0, 0.0]], [0.0])
    with pytest.raises(ValueError, match="finite"):
        KinematicSimulator([[0.0, np.nan, 0.0]])


@pytest.mark.parametrize("owners", [[-1], [4], [0.5]])
def test_individual_readings_must_name_existing_robots(owners):
    readings = Proximity(np.zeros((1, 2)), np.ones(1), np.array([[1.0, 0.0]]), np.array(owners))
    with pytest.raises(ValueError, match=r"owners must be robot indices in 0..3"):
        individual_avoidance(4, readings, 1.0, 0.5)


def test_team_readings_with_owners_are_rejected():
    readings = Proximity(
        np.zeros((1, 2)), np.ones(1), np.array([[1.0, 0.0]]), np.zeros(1, dtype=np.intp)
    )
    with pytest.raises(ValueError, match="pass them as `individual`"):
        team_avoidance(4, readings, 1.0, 0.5)
