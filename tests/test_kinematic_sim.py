"""The kinematic simulator integrates the unicycle exactly and senses discs exactly."""

import numpy as np
import pytest

from hqp_env.sim.kinematic_sim import KinematicSimulator, disc_proximity


def test_exact_integration_matches_a_fine_euler_integration():
    rng = np.random.default_rng(0)
    poses = rng.uniform(-1.0, 1.0, (5, 3))
    commands = rng.uniform(-1.0, 1.0, (5, 2))
    commands[0, 1] = 0.0  # straight-line branch
    simulator = KinematicSimulator(poses, dt=0.3)
    exact = simulator.step(commands)
    fine = poses.copy()
    substeps = 30000
    h = 0.3 / substeps
    for _ in range(substeps):
        fine = fine + h * np.column_stack(
            (
                commands[:, 0] * np.cos(fine[:, 2]),
                commands[:, 0] * np.sin(fine[:, 2]),
                commands[:, 1],
            )
        )
    np.testing.assert_allclose(exact, fine, atol=1e-5)
    assert simulator.time == pytest.approx(0.3)


def test_disc_readings_agree_with_brute_force_boundary_sampling():
    rng = np.random.default_rng(1)
    centers, radii = np.array([[0.0, 0.0], [2.0, 1.0]]), np.array([1.0, 0.5])
    queries = np.vstack((rng.uniform(-2.0, 3.0, (20, 2)), [[0.1, -0.2], [2.1, 1.1]]))
    readings = disc_proximity(queries, centers, radii, sensor_range=1.5, with_owners=True)
    angles = np.linspace(0.0, 2.0 * np.pi, 200001)
    circle = np.column_stack((np.cos(angles), np.sin(angles)))
    seen = set()
    for k in range(len(readings)):
        q, disc = (
            readings.owners[k],
            int(np.argmin(np.linalg.norm(readings.points[k] - centers, axis=1))),
        )
        boundary = centers[disc] + radii[disc] * circle
        gaps = np.linalg.norm(boundary - queries[q], axis=1)
        inside = np.linalg.norm(queries[q] - centers[disc]) < radii[disc]
        np.testing.assert_allclose(readings.points[k], boundary[np.argmin(gaps)], atol=1e-4)
        assert readings.distances[k] == pytest.approx((-1 if inside else 1) * gaps.min(), abs=1e-8)
        assert np.linalg.norm(readings.normals[k]) == pytest.approx(1.0)
        seen.add((int(q), disc))
    for q in range(queries.shape[0]):
        for disc in range(2):
            in_range = np.linalg.norm(queries[q] - centers[disc]) - radii[disc] <= 1.5
            assert ((q, disc) in seen) == in_range
