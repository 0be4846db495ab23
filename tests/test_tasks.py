"""Task Jacobians against finite differences on random states, n from 2 to 8."""

import numpy as np
import pytest

from hqp_env.control.tasks import (
    FormationTask,
    NavigationTask,
    Proximity,
    complete_edges,
    individual_avoidance,
    minimally_rigid_edges,
    team_avoidance,
    wrap_angle,
)
from hqp_env.sim.kinematic_sim import disc_proximity

EPS = 1e-6
SIZES = range(2, 9)


def random_shape(rng, n):
    return rng.uniform(-2.0, 2.0, (n, 2))


def numeric_jacobian(f, points):
    flat = points.ravel()
    columns = []
    for k in range(flat.size):
        step = np.zeros_like(flat)
        step[k] = EPS
        forward = f((flat + step).reshape(points.shape))
        backward = f((flat - step).reshape(points.shape))
        columns.append((forward - backward) / (2 * EPS))
    return np.column_stack(columns)


@pytest.mark.parametrize("n", SIZES)
@pytest.mark.parametrize("edges", ["complete", "minimal"])
def test_formation_jacobian_matches_finite_differences(n, edges):
    rng = np.random.default_rng(10 * n)
    task = FormationTask(random_shape(rng, n), edges)
    for _ in range(5):
        points = random_shape(rng, n)
        jacobian, error = task.evaluate(points)
        np.testing.assert_allclose(jacobian, numeric_jacobian(task.distances, points), atol=1e-7)
        explicit = [np.linalg.norm(points[j] - points[i]) for i, j in task.edges]
        np.testing.assert_allclose(task.distances(points), explicit, rtol=1e-14)
        desired = [np.linalg.norm(task.shape[j] - task.shape[i]) for i, j in task.edges]
        np.testing.assert_allclose(error, np.subtract(explicit, desired), atol=1e-14)


@pytest.mark.parametrize("n", SIZES)
def test_formation_error_is_zero_on_any_rigid_motion_of_the_shape(n):
    rng = np.random.default_rng(n)
    shape = random_shape(rng, n)
    task = FormationTask(shape)
    c, s = np.cos(1.1), np.sin(1.1)
    moved = shape @ np.array([[c, s], [-s, c]]) + np.array([4.0, -7.0])
    assert np.abs(task.evaluate(moved)[1]).max() < 1e-12


@pytest.mark.parametrize("n", SIZES)
def test_error_alone_is_exactly_the_error_of_evaluate(n):
    rng = np.random.default_rng(100 + n)
    shape = random_shape(rng, n)
    weights = np.zeros(n)
    weights[0] = 1.0
    formation, navigation = FormationTask(shape), NavigationTask(weights, shape)
    for _ in range(5):
        points = random_shape(rng, n)
        goal = rng.uniform(-4.0, 4.0, 3)
        np.testing.assert_array_equal(formation.error(points), formation.evaluate(points)[1])
        np.testing.assert_array_equal(
            navigation.error(points, goal), navigation.evaluate(points, goal)[1]
        )


def test_edge_sets_have_the_documented_sizes_and_are_rigid():
    rng = np.random.default_rng(3)
    for n in SIZES:
        shape = random_shape(rng, n)
        assert complete_edges(n).shape == (n * (n - 1) // 2, 2)
        assert minimally_rigid_edges(shape).shape == (2 * n - 3, 2)
        jacobian, _ = FormationTask(shape, "minimal").evaluate(shape)
        assert np.linalg.matrix_rank(jacobian) == 2 * n - 3
    assert complete_edges(4).tolist() == [[0, 1], [0, 2], [0, 3], [1, 2], [1, 3], [2, 3]]


def test_coincident_points_give_a_zero_row_not_a_nan():
    task = FormationTask([[0, 0], [1, 0], [0, 1]])
    jacobian, _ = task.evaluate(np.array([[0.0, 0.0], [0.0, 0.0], [0.0, 1.0]]))
    assert np.isfinite(jacobian).all()
    assert not jacobian[0].any()


@pytest.mark.parametrize("n", SIZES)
def test_navigation_jacobian_matches_finite_differences(n):
    rng = np.random.default_rng(100 + n)
    shape = random_shape(rng, n)
    weights = rng.dirichlet(np.ones(n))
    task = NavigationTask(weights, shape)
    goal = np.array([1.0, -2.0, 0.4])
    for _ in range(5):
        points = random_shape(rng, n)
        jacobian, error = task.evaluate(points, goal)
        pose = task.formation_pose(points)
        np.testing.assert_allclose(error[:2], pose[:2] - goal[:2])
        assert error[2] == pytest.approx(wrap_angle(pose[2] - goal[2]))

        def unwrapped_pose(p, ref=pose):
            q = task.formation_pose(p)
            return np.array([q[0], q[1], ref[2] + wrap_angle(q[2] - ref[2])])

        np.testing.assert_allclose(jacobian, numeric_jacobian(unwrapped_pose, points), atol=1e-6)


def test_formation_pose_of_the_desired_shape_is_its_centroid_with_zero_yaw():
    shape = np.array([[1.0, 1.0], [1.0, -1.0], [-1.0, -1.0], [-1.0, 1.0]])
    task = NavigationTask([0.5, 0.5, 0.0, 0.0], shape)
    np.testing.assert_allclose(task.formation_pose(shape), [0.0, 0.0, 0.0], atol=1e-12)
    c, s = np.cos(2.0), np.sin(2.0)
    turned = shape @ np.array([[c, s], [-s, c]]) + [3.0, 1.0]
    np.testing.assert_allclose(task.formation_pose(turned), [3.0, 1.0, 2.0], atol=1e-12)


def test_heading_error_is_wrapped_so_goals_across_pi_take_the_short_way():
    shape = np.array([[1.0, 1.0], [1.0, -1.0], [-1.0, -1.0], [-1.0, 1.0]])
    task = NavigationTask([0.5, 0.5, 0.0, 0.0], shape)
    c, s = np.cos(3.0), np.sin(3.0)
    points = shape @ np.array([[c, s], [-s, c]])
    _, error = task.evaluate(points, np.array([0.0, 0.0, -3.0]))
    assert error[2] == pytest.approx(6.0 - 2 * np.pi)
    assert wrap_angle(np.pi) == pytest.approx(np.pi)
    assert wrap_angle(-np.pi) == pytest.approx(np.pi)


def signed_disc_distance(points, center, radius):
    return np.linalg.norm(points - center, axis=1) - radius


@pytest.mark.parametrize("n", SIZES)
def test_individual_rows_are_minus_the_distance_gradient_inside_and_outside(n):
    rng = np.random.default_rng(200 + n)
    centers, radii = np.array([[0.0, 0.0], [3.0, 1.0]]), np.array([1.0, 0.7])
    points = rng.uniform(-2.0, 4.0, (n, 2))
    points[0] = [0.3, 0.2]  # inside the first disc
    readings = disc_proximity(points, centers, radii, np.inf, with_owners=True)
    C, d = individual_avoidance(n, readings, gain=2.0, safety_distance=0.5)
    assert C.shape == (2 * n, 2 * n)
    for row, bound, owner, k in zip(C, d, readings.owners, range(len(readings)), strict=True):
        disc = k % 2

        def distance(p, owner=owner, disc=disc):
            return signed_disc_distance(p[owner : owner + 1], centers[disc], radii[disc])

        gradient = numeric_jacobian(distance, points).ravel()
        np.testing.assert_allclose(row, -gradient, atol=1e-7)
        assert bound == pytest.approx(2.0 * (distance(points)[0] - 0.5))
    assert readings.distances[0] < 0


@pytest.mark.parametrize("n", SIZES)
def test_team_rows_are_minus_the_centroid_distance_gradient(n):
    rng = np.random.default_rng(300 + n)
    centers, radii = np.array([[1.0, 5.0], [-4.0, 0.0]]), np.array([1.5, 0.5])
    points = rng.uniform(-2.0, 2.0, (n, 2))
    readings = disc_proximity(points.mean(axis=0, keepdims=True), centers, radii, np.inf, False)
    C, d = team_avoidance(n, readings, gain=1.5, safety_distance=2.0)
    for k in range(len(readings)):

        def distance(p, k=k):
            return signed_disc_distance(p.mean(axis=0, keepdims=True), centers[k], radii[k])

        np.testing.assert_allclose(C[k], -numeric_jacobian(distance, points).ravel(), atol=1e-7)
        assert d[k] == pytest.approx(1.5 * (distance(points)[0] - 2.0))


def test_no_sensed_obstacle_gives_no_row():
    readings = disc_proximity(
        np.zeros((3, 2)), np.array([[10.0, 0.0]]), np.array([1.0]), 2.0, with_owners=True
    )
    assert len(readings) == 0
    C, d = individual_avoidance(3, readings, 1.0, 0.5)
    assert C.shape == (0, 6) and d.shape == (0,)


def test_the_errors_are_the_formulas_and_their_norm_comes_with_them():
    rng = np.random.default_rng(11)
    shape = random_shape(rng, 5)
    weights = rng.dirichlet(np.ones(5))
    formation, navigation = FormationTask(shape), NavigationTask(weights, shape)
    points, goal = random_shape(rng, 5), np.array([0.5, -1.0, 3.0])
    jacobian, error, norm = formation.evaluate_with_norm(points)
    np.testing.assert_array_equal(jacobian, formation.evaluate(points)[0])
    assert norm == pytest.approx(np.linalg.norm(error), rel=1e-15)
    w = weights - 1.0 / 5
    s = w @ points
    heading = wrap_angle(np.arctan2(s[1], s[0]) - navigation.reference_heading - goal[2])
    expected = [*(points.mean(axis=0) - goal[:2]), heading]
    np.testing.assert_allclose(navigation.error(points, goal), expected, rtol=0, atol=1e-14)
    pose = navigation.formation_pose(points)
    np.testing.assert_array_equal(pose, navigation.error(points, np.zeros(3)))
    with pytest.raises(ValueError, match=r"points must have shape \(5, 2\)"):
        formation.evaluate(points[:4])
    with pytest.raises(ValueError, match=r"points must have shape \(5, 2\)"):
        navigation.error(points, goal[:2])


def test_avoidance_rows_are_the_normals_in_the_owners_or_the_centroids_columns():
    readings = Proximity(
        [[0, 0], [1, 1], [2, 2]], [1, -0.5, 2], [[1, 0], [0, -1], [0.6, 0.8]],
        np.array([2, 0, 2], dtype=np.int32),
    )  # fmt: skip
    assert readings.normals.dtype == np.float64 and readings.distances.dtype == np.float64
    C, d = individual_avoidance(3, readings, gain=2.0, safety_distance=0.5)
    expected = np.zeros((3, 6))
    expected[0, 4:6], expected[1, 0:2], expected[2, 4:6] = [-1, 0], [0, 1], [-0.6, -0.8]
    np.testing.assert_array_equal(C, expected)
    np.testing.assert_array_equal(d, [1.0, -2.0, 3.0])
    team = Proximity(readings.points, readings.distances, readings.normals)
    C, d = team_avoidance(3, team, gain=1.0, safety_distance=1.0)
    np.testing.assert_allclose(C, np.tile(-readings.normals / 3, (1, 3)), rtol=1e-15)
    np.testing.assert_array_equal(d, [0.0, -1.5, 1.0])
