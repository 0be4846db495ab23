"""Obstacle readings from World.sense against brute-force geometry, and localisation noise."""

import math

import numpy as np
import pymunk
import pytest

from hqp_env.common.unicycle import offset_points
from hqp_env.world import Box, Circle, Compound, Polygon, World
from hqp_env.world.obstacles import build_shapes

OBSTACLES = (
    Circle((0.0, 4.0), 0.8),
    Box((4.0, 4.0), (2.0, 0.8), 0.6),
    Polygon(((-4.0, -1.0), (-2.5, -1.5), (-1.5, 0.0), (-2.5, 1.2), (-4.2, 0.5))),
    Compound.u_shape((3.0, -3.0), width=3.0, depth=2.0, thickness=0.4, angle=0.3),
)
U_INDEX = 3


def u_point(x: float, y: float) -> tuple[float, float]:
    """A point given in the U's own frame (centre (3, -3), yaw 0.3, opening towards +x)."""
    c, s = math.cos(0.3), math.sin(0.3)
    return 3.0 + c * x - s * y, -3.0 + s * x + c * y


# Points inside the obstacles: the circle, the rotated box, the polygon, a U arm, the U base
# and a corner where an arm overlaps the base (inside two parts).
INSIDE = [
    (0.3, 4.2),
    (4.5, 4.5),
    (-3.0, 0.0),
    u_point(0.5, 1.25),
    u_point(-0.85, 0.2),
    u_point(-0.8, -1.3),
]


def corners_of(part) -> np.ndarray:
    return part.vertices() if isinstance(part, Box) else np.array(part.vertices)


def convex_distance(p: np.ndarray, part) -> tuple[float, np.ndarray]:
    """Signed distance and closest boundary point of a circle or convex polygon."""
    if isinstance(part, Circle):
        centre = np.array(part.center)
        offset = p - centre
        length = np.hypot(*offset)
        return length - part.radius, centre + offset * part.radius / length
    corners = corners_of(part)
    turn = np.sign(
        np.sum(
            corners[:, 0] * np.roll(corners[:, 1], -1) - np.roll(corners[:, 0], -1) * corners[:, 1]
        )
    )
    nearest, closest, inside = math.inf, None, True
    for a, b in zip(corners, np.roll(corners, -1, axis=0), strict=True):
        edge = b - a
        t = np.clip(np.dot(p - a, edge) / np.dot(edge, edge), 0.0, 1.0)
        q = a + t * edge
        if np.hypot(*(p - q)) < nearest:
            nearest, closest = np.hypot(*(p - q)), q
        inside &= turn * (edge[0] * (p - a)[1] - edge[1] * (p - a)[0]) > 0
    return (-nearest if inside else nearest), closest


def brute_force(p: np.ndarray, obstacle) -> tuple[float, np.ndarray]:
    """The documented semantics: a compound's reading is that of its closest part."""
    parts = obstacle.parts if isinstance(obstacle, Compound) else (obstacle,)
    return min((convex_distance(p, part) for part in parts), key=lambda item: item[0])


def union_boundary_samples(compound: Compound, spacing: float = 1e-3) -> np.ndarray:
    """Dense samples of a compound's outer boundary: part edges not inside another part."""
    samples = []
    for part in compound.parts:
        corners = corners_of(part)
        for a, b in zip(corners, np.roll(corners, -1, axis=0), strict=True):
            t = np.linspace(0.0, 1.0, int(np.hypot(*(b - a)) / spacing) + 1)[:, None]
            samples.append(a + t * (b - a))
    samples = np.vstack(samples)
    keep = np.ones(len(samples), dtype=bool)
    for part in compound.parts:
        corners = corners_of(part)  # counter-clockwise
        edges = np.roll(corners, -1, axis=0) - corners
        rel = samples[:, None, :] - corners[None]
        cross = edges[None, :, 0] * rel[..., 1] - edges[None, :, 1] * rel[..., 0]
        keep &= ~np.all(cross > 1e-9, axis=1)
    return samples[keep]


@pytest.fixture(scope="module")
def sensed():
    """A world whose robots' offset points are the query points, sensed with infinite range."""
    xs, ys = np.meshgrid(np.linspace(-5.5, 6.5, 13), np.linspace(-5.5, 6.0, 12))
    targets = np.vstack((np.column_stack((xs.ravel(), ys.ravel())), INSIDE))
    poses = np.column_stack((targets[:, 0] - 0.2, targets[:, 1], np.zeros(len(targets))))
    world = World(poses, obstacles=OBSTACLES)
    return world, offset_points(poses, world.params.offset_length), world.sense(math.inf)


def test_every_robot_gets_one_reading_per_obstacle(sensed):
    world, _, readings = sensed
    owners = readings.individual.owners
    np.testing.assert_array_equal(owners, np.repeat(np.arange(world.n), len(OBSTACLES)))
    assert len(readings.team) == len(OBSTACLES)
    assert readings.team.owners is None


def test_readings_match_brute_force_geometry(sensed):
    _, points, readings = sensed
    reading = readings.individual
    for k, owner in enumerate(reading.owners):
        distance, closest = brute_force(points[owner], OBSTACLES[k % len(OBSTACLES)])
        assert reading.distances[k] == pytest.approx(distance, abs=1e-9)
        np.testing.assert_allclose(reading.points[k], closest, atol=1e-9)
        normal = reading.normals[k]
        assert np.hypot(*normal) == pytest.approx(1.0, abs=1e-12)
        np.testing.assert_allclose(points[owner] - distance * normal, closest, atol=1e-9)
    inside = reading.distances < 0
    assert np.count_nonzero(inside) > len(INSIDE)
    for kind in range(len(OBSTACLES)):  # every obstacle kind is queried from inside too
        assert np.any(inside[kind :: len(OBSTACLES)])
    last = reading.distances[-len(INSIDE) * len(OBSTACLES) :]
    assert np.all(last.reshape(len(INSIDE), len(OBSTACLES)).min(axis=1) < 0)


def test_compound_distance_outside_is_the_distance_to_the_union(sensed):
    _, points, readings = sensed
    reading = readings.individual
    rows = np.flatnonzero(
        (np.arange(len(reading)) % len(OBSTACLES) == U_INDEX) & (reading.distances > 0)
    )
    assert len(rows) > 100
    spacing = 2.5e-4
    boundary = union_boundary_samples(OBSTACLES[U_INDEX], spacing)
    for k in rows:
        sampled = np.min(np.hypot(*(boundary - points[reading.owners[k]]).T))
        # Sampling can only overestimate, by at most spacing² / (8 d) + rounding.
        assert sampled >= reading.distances[k] - 1e-12
        assert sampled - reading.distances[k] <= spacing**2 / (8 * reading.distances[k]) + 1e-9


def test_team_reading_is_taken_at_the_centroid(sensed):
    _, points, readings = sensed
    centroid = points.mean(axis=0)
    for k, obstacle in enumerate(OBSTACLES):
        distance, closest = brute_force(centroid, obstacle)
        assert readings.team.distances[k] == pytest.approx(distance, abs=1e-9)
        np.testing.assert_allclose(readings.team.points[k], closest, atol=1e-9)


def test_sensor_range_keeps_only_closer_obstacles(sensed):
    world, points, _ = sensed
    reading = world.sense(1.0).individual
    expected = [
        (i, distance)
        for i in range(world.n)
        for distance in (brute_force(points[i], obstacle)[0] for obstacle in OBSTACLES)
        if distance < 1.0
    ]
    assert 20 < len(expected) < world.n * len(OBSTACLES) / 2
    owners, distances = zip(*expected, strict=True)
    np.testing.assert_array_equal(reading.owners, owners)
    np.testing.assert_allclose(reading.distances, distances, atol=1e-9)


def test_sensing_from_given_poses_uses_their_offset_points():
    world = World([(0.0, 0.0, 0.0)], obstacles=(Circle((3.0, 0.0), 0.5),))
    assert world.sense(10.0).individual.distances[0] == pytest.approx(3.0 - 0.2 - 0.5)
    turned = world.sense(10.0, poses=[(0.5, 0.0, math.pi)]).individual
    assert turned.distances[0] == pytest.approx(3.0 - 0.3 - 0.5)
    assert world.sense(1.0).individual.owners.shape == (0,)
    assert len(World([(0.0, 0.0, 0.0)]).sense(math.inf).team) == 0


def test_sensing_from_observed_poses_uses_them():
    """The poses observed_poses returns are sensed from as given, not the true ones."""
    world = World([(0.0, 0.0, 0.0), (0.0, 1.0, 0.0)], obstacles=(Circle((3.0, 0.0), 0.5),))
    observed = world.observed_poses(np.random.default_rng(4), position_std=0.3)
    from_observed = world.sense(10.0, poses=observed).individual
    np.testing.assert_array_equal(
        from_observed.distances, world.sense(10.0, poses=observed.copy()).individual.distances
    )
    assert not np.array_equal(from_observed.distances, world.sense(10.0).individual.distances)
    with pytest.raises(ValueError, match="assignment destination is read-only"):
        observed[0, 0] = 1.0
    with pytest.raises(ValueError, match="cannot set WRITEABLE flag"):
        observed.setflags(write=True)


def test_localisation_noise_is_seeded_and_has_the_requested_spread(square_poses):
    world = World(square_poses)
    first = world.observed_poses(np.random.default_rng(5), 0.034, 0.02)
    again = world.observed_poses(np.random.default_rng(5), 0.034, 0.02)
    other = world.observed_poses(np.random.default_rng(6), 0.034, 0.02)
    np.testing.assert_array_equal(first, again)
    assert not np.array_equal(first, other)
    rng = np.random.default_rng(0)
    errors = np.array([world.observed_poses(rng, 0.034, 0.02) - square_poses for _ in range(2000)])
    np.testing.assert_allclose(errors.reshape(-1, 3).std(axis=0), (0.034, 0.034, 0.02), rtol=0.05)
    np.testing.assert_array_equal(world.observed_poses(rng), square_poses)
    np.testing.assert_array_equal(world.readout.poses, square_poses)


def placed_parts() -> list[list[pymunk.Shape]]:
    """Every obstacle's shapes, placed in a space of their own."""
    space = pymunk.Space()
    parts = [build_shapes(obstacle, space.static_body) for obstacle in OBSTACLES]
    space.add(*(shape for shapes in parts for shape in shapes))  # places the shapes
    return parts


def queried_readings(parts, points, sensor_range: float) -> np.ndarray:
    """Rows (owner, d_o, p_o, n_o) from pymunk's Shape.point_query of every part, shape (m, 6)."""
    expected = []
    for i, point in enumerate(points):
        for shapes in parts:
            infos = [shape.point_query(point) for shape in shapes]
            info = min(infos, key=lambda item: item.distance)  # the first of equals
            if info.distance < sensor_range:
                expected.append((i, info.distance, *info.point, *info.gradient))
    return np.array(expected).reshape(-1, 6)


def assert_readings_equal(reading, table: np.ndarray) -> None:
    assert len(reading) == len(table)
    np.testing.assert_array_equal(reading.owners, table[:, 0])
    np.testing.assert_array_equal(reading.distances, table[:, 1])
    np.testing.assert_array_equal(reading.points, table[:, 2:4])
    np.testing.assert_array_equal(reading.normals, table[:, 4:6])


def test_readings_are_exactly_those_of_pymunks_shape_point_query():
    """Bit for bit pymunk's Shape.point_query of each obstacle's closest part (first on a tie)."""
    parts = placed_parts()
    rng = np.random.default_rng(3)
    poses = np.column_stack((rng.uniform(-6.0, 7.0, (40, 2)), rng.uniform(-np.pi, np.pi, 40)))
    world = World(poses, obstacles=OBSTACLES)
    points = offset_points(poses, world.params.offset_length).tolist()
    for sensor_range in (0.5, 2.0, math.inf):
        expected = queried_readings(parts, points, sensor_range)
        assert len(expected) > 0
        assert_readings_equal(world.sense(sensor_range).individual, expected)


def test_bounding_box_test_never_changes_a_reading():
    """Points at about the sensor range from a part, where the box test is tightest."""
    parts = placed_parts()
    shapes = [shape for obstacle in parts for shape in obstacle]
    rng = np.random.default_rng(11)
    for sensor_range in (*rng.uniform(0.01, 4.0, 12), 1e-9, 2.0, math.inf):
        points = rng.uniform(-7.0, 8.0, (60, 2))
        if math.isfinite(sensor_range):
            # Move some points along the distance gradient of a random part to a distance of
            # sensor_range from it, give or take a few ulp.
            for k in range(0, 60, 2):
                info = shapes[rng.integers(len(shapes))].point_query(tuple(points[k]))
                step = sensor_range - info.distance + rng.choice((-1e-15, 0.0, 1e-15))
                points[k] += step * np.array(info.gradient)
        world = World(
            np.column_stack((points[:, 0] - 0.2, points[:, 1], np.zeros(60))), obstacles=OBSTACLES
        )
        sensed_points = offset_points(world.readout.poses, 0.2).tolist()
        reading = world.sense(sensor_range).individual
        assert_readings_equal(reading, queried_readings(parts, sensed_points, sensor_range))


def test_points_on_or_next_to_an_edge_read_the_edge_normal():
    """Where (p - p_o) / d_o is inaccurate (|d_o| <= 1e-5 m) the normal is the edge's own."""
    poses = np.array([[0.3, 0.25, 0.0], [0.3, -0.6, 0.0], [-0.6, 0.5, 0.0]])
    x, y = offset_points(poses, 0.2).T.tolist()
    right = x[0]  # the first point lies on the right edge, the second 1e-7 m inside it
    square = Polygon(((right - 2.0, -1.0), (right, -1.0), (right, 1.0), (right - 2.0, 1.0)))
    poses[1, 0] -= 1e-7
    # The third is 0.5 m inside, below the top edge: the normal points to its closest point.
    reading = World(poses, obstacles=(square,)).sense(1.0).individual
    np.testing.assert_allclose(reading.distances, [0.0, -1e-7, -0.5], atol=1e-12)
    np.testing.assert_array_equal(reading.normals[:2], [[1.0, 0.0], [1.0, 0.0]])
    np.testing.assert_allclose(reading.points[0], (right, y[0]), atol=1e-15)
    np.testing.assert_allclose(reading.normals[2], (0.0, 1.0), atol=1e-15)


def test_the_readout_arrays_cannot_be_made_writable_again():
    """World.sense trusts the readout's poses: nothing may write into them."""
    world = World([(0.0, 0.0, 0.0), (0.0, 1.0, 0.0)])
    readout = world.step(np.zeros((2, 2)))
    for array in (readout.poses, readout.velocities, readout.lateral_slip, readout.wheel_slip):
        with pytest.raises(ValueError, match="cannot set WRITEABLE flag"):
            array.setflags(write=True)
