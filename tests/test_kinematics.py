"""Offset-point and wheel kinematics against finite differences and the paper's matrices."""

import numpy as np
import pytest

from hqp_env.common.unicycle import offset_points, unicycle_from_wheel_speeds, wheel_speeds
from hqp_env.control.kinematics import (
    OffsetKinematics,
    offset_jacobian_blocks,
    stacked_offset_jacobian,
)
from hqp_env.control.tasks import wheel_limit_constraints


@pytest.mark.parametrize("n", [1, 2, 5, 8])
def test_offset_point_velocity_is_b_theta_u(n):
    rng = np.random.default_rng(n)
    poses = rng.uniform(-3.0, 3.0, (n, 3))
    commands = rng.uniform(-1.0, 1.0, (n, 2))
    l, eps = 0.3, 1e-6

    def advance(sign):
        # Unicycle rates (ẋ, ẏ, θ̇) = (v cos θ, v sin θ, ω) over a short time.
        rates = np.column_stack(
            (
                commands[:, 0] * np.cos(poses[:, 2]),
                commands[:, 0] * np.sin(poses[:, 2]),
                commands[:, 1],
            )
        )
        return offset_points(poses + sign * eps * rates, l)

    numeric = (advance(1.0) - advance(-1.0)) / (2.0 * eps)
    analytic = np.einsum("nij,nj->ni", offset_jacobian_blocks(poses[:, 2], l), commands)
    np.testing.assert_allclose(analytic, numeric, atol=1e-8)
    jx = stacked_offset_jacobian(poses[:, 2], l)
    np.testing.assert_allclose(jx @ commands.ravel(), numeric.ravel(), atol=1e-8)
    fast_points, fast_jx = OffsetKinematics(n, l).evaluate(poses)
    np.testing.assert_allclose(fast_jx @ commands.ravel(), numeric.ravel(), atol=1e-8)
    np.testing.assert_array_equal(fast_points, offset_points(poses, l))  # the same arithmetic


def test_stacked_jacobian_is_block_diagonal_with_determinant_l_per_robot():
    theta = np.array([0.1, -2.0, 3.0])
    jx = stacked_offset_jacobian(theta, 0.4)
    blocks = offset_jacobian_blocks(theta, 0.4)
    for i in range(3):
        for j in range(3):
            block = jx[2 * i : 2 * i + 2, 2 * j : 2 * j + 2]
            if i == j:
                np.testing.assert_allclose(block, blocks[i], atol=1e-15)
                assert np.linalg.det(block) == pytest.approx(0.4)
            else:
                assert not block.any()


def test_wheel_speeds_follow_eq_21_and_invert():
    r, b = 0.1651, 0.5708
    commands = np.array([[1.0, 0.0], [0.0, 1.0], [0.5, -2.0]])
    wheels = wheel_speeds(commands, r, b)
    np.testing.assert_allclose(wheels[0], [1.0 / r, 1.0 / r])
    np.testing.assert_allclose(wheels[1], [-0.5 * b / r, 0.5 * b / r])
    np.testing.assert_allclose(unicycle_from_wheel_speeds(wheels, r, b), commands, atol=1e-12)


def test_wheel_limit_rows_are_the_papers_g_and_bound_both_wheels():
    r, b = 0.2, 0.6
    G, h = wheel_limit_constraints(2, r, b, -3.0, 5.0)
    block = np.array([[1, -0.3], [1, 0.3], [-1, 0.3], [-1, -0.3]]) / r
    np.testing.assert_allclose(G[:4, :2], block)
    np.testing.assert_allclose(G[4:, 2:], block)
    assert not G[:4, 2:].any() and not G[4:, :2].any()
    np.testing.assert_allclose(h, [5, 5, 3, 3, 5, 5, 3, 3])
    rng = np.random.default_rng(0)
    for u in rng.uniform(-3, 3, (200, 4)):
        wheels = wheel_speeds(u.reshape(2, 2), r, b)
        inside = bool(np.all((wheels >= -3.0) & (wheels <= 5.0)))
        assert inside == bool(np.all(G @ u <= h))


def test_offset_points_and_jx_are_the_formulas_for_any_layout_of_poses():
    rng = np.random.default_rng(9)
    table = rng.uniform(-5.0, 5.0, (6, 5))
    poses = table[:, 1:4]  # a strided view, as the world's readouts may be
    l = 0.25
    c, s = np.cos(poses[:, 2]), np.sin(poses[:, 2])
    explicit = np.column_stack((poses[:, 0] + l * c, poses[:, 1] + l * s))
    np.testing.assert_array_equal(offset_points(poses, l), explicit)
    frozen = np.array(poses)
    frozen.setflags(write=False)
    points, jx = OffsetKinematics(6, l).evaluate(frozen)
    np.testing.assert_array_equal(points, explicit)
    blocks = offset_jacobian_blocks(poses[:, 2], l)
    expected = np.zeros((12, 12))
    for i, block in enumerate(blocks):
        expected[2 * i : 2 * i + 2, 2 * i : 2 * i + 2] = block
    np.testing.assert_array_equal(jx, expected)
    np.testing.assert_array_equal(offset_points(np.zeros((2, 3), dtype=int), 1), [[1, 0], [1, 0]])
    with pytest.raises(ValueError, match=r"poses must have shape \(n, 3\)"):
        offset_points(np.zeros((3, 2)), l)
