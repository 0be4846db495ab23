"""The direct Chipmunk calls of hqp_env.world.chipmunk agree exactly with pymunk's public API."""

import math

import pymunk
import pytest

from hqp_env.world import chipmunk


def moving_pair() -> tuple[pymunk.Space, pymunk.Body, pymunk.PivotJoint, pymunk.Shape]:
    """Two boxes pinned together, pushed, spinning and stepped: no value is a round 0 or 1."""
    space = pymunk.Space(threaded=False)
    a, b = pymunk.Body(3.0, 0.7), pymunk.Body(2.0, 0.4)
    a.position, a.angle, a.velocity, a.angular_velocity = (0.3, -0.2), 0.4, (0.5, 0.1), 0.3
    b.position = (1.1, 0.25)
    shapes = [pymunk.Poly.create_box(body, (0.6, 0.3)) for body in (a, b)]
    pin = pymunk.PivotJoint(a, b, (0.45, 0.1))
    obstacle = pymunk.Circle(space.static_body, 0.5, (3.0, 1.0))
    space.add(a, b, *shapes, pin, obstacle)
    for _ in range(7):
        a.force, a.torque = (2.0, -1.0), 0.3
        space.step(0.01)
    return space, a, pin, obstacle


def test_body_getters_return_the_properties_values():
    _, body, _, _ = moving_pair()
    h = chipmunk.handle(body)
    position, velocity = chipmunk.body_position(h), chipmunk.body_velocity(h)
    assert (position.x, position.y) == tuple(body.position)
    assert (velocity.x, velocity.y) == tuple(body.velocity)
    assert chipmunk.body_angle(h) == body.angle
    assert chipmunk.body_angular_velocity(h) == body.angular_velocity
    assert body.angular_velocity != 0.0 and velocity.y != 0.0


def test_body_setters_act_as_the_properties():
    _, body, _, _ = moving_pair()
    h = chipmunk.handle(body)
    chipmunk.set_body_force(h, (1.25, -3.5))
    chipmunk.set_body_torque(h, 0.75)
    chipmunk.set_body_angle(h, 1.5)
    assert tuple(body.force) == (1.25, -3.5)
    assert body.torque == 0.75
    assert body.angle == 1.5


def test_constraint_impulse_is_the_properties():
    _, _, pin, _ = moving_pair()
    assert chipmunk.constraint_impulse(chipmunk.handle(pin)) == pin.impulse != 0.0


@pytest.mark.parametrize("point", [(2.0, 2.5), (3.1, 0.9), (-4.0, 7.0)])
def test_shape_point_query_matches_shape_point_query(point):
    _, _, _, obstacle = moving_pair()
    info = chipmunk.new_point_query_info()
    distance = chipmunk.shape_point_query(chipmunk.handle(obstacle), point, info)
    expected = obstacle.point_query(point)
    assert distance == expected.distance
    assert (info.point.x, info.point.y) == tuple(expected.point)
    assert (info.gradient.x, info.gradient.y) == tuple(expected.gradient)


def test_space_step_gives_the_same_state_as_space_step():
    ours, body, _, _ = moving_pair()
    theirs, reference, _, _ = moving_pair()
    for _ in range(20):
        chipmunk.space_step(chipmunk.handle(ours), 0.01)
        theirs.step(0.01)
    assert tuple(body.position) == tuple(reference.position)
    assert tuple(body.velocity) == tuple(reference.velocity)
    assert body.angle == reference.angle and math.isfinite(body.angle)


def test_handle_names_what_it_accepts():
    with pytest.raises(TypeError, match="pymunk Space, Body, Shape or Constraint"):
        chipmunk.handle(object())
