"""The direct Chipmunk calls of hqp_env.world.chipmunk agree exactly with pymunk's public API."""

import math

import numba
import pymunk
import pytest

from hqp_env.world.drive_paths import compiled_path_error

NO_COMPILED_PATH = compiled_path_error()
if NO_COMPILED_PATH is not None:  # another pymunk than 7.4: its public path alone runs
    pytest.skip(f"no compiled path: {NO_COMPILED_PATH}", allow_module_level=True)

from pymunk.batch import BodyFields, get_body_layout  # noqa: E402

from hqp_env.world import chipmunk  # noqa: E402
from hqp_env.world.drive_state import STATE_FIELDS  # noqa: E402
from hqp_env.world.substeps import LOAD_FIELDS, RECORD_FIELDS  # noqa: E402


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


@numba.njit
def compiled_steps(space: int, dt: float, steps: int) -> None:
    for _ in range(steps):
        chipmunk.compiled_space_step(space, dt)


@numba.njit
def compiled_impulse(constraint: int) -> float:
    return chipmunk.compiled_constraint_impulse(constraint)


def test_compiled_constraint_impulse_is_the_properties():
    _, _, pin, _ = moving_pair()
    assert compiled_impulse(chipmunk.address(chipmunk.handle(pin))) == pin.impulse != 0.0


def test_compiled_space_step_gives_the_same_state_as_space_step():
    ours, body, _, _ = moving_pair()
    theirs, reference, _, _ = moving_pair()
    compiled_steps(chipmunk.address(chipmunk.handle(ours)), 0.01, 20)
    for _ in range(20):
        theirs.step(0.01)
    assert tuple(body.position) == tuple(reference.position)
    assert tuple(body.velocity) == tuple(reference.velocity)
    assert body.angle == reference.angle and math.isfinite(body.angle)


def test_handle_names_what_it_accepts():
    with pytest.raises(TypeError, match="pymunk Space, Body or Constraint"):
        chipmunk.handle(object())


def body_state(body: pymunk.Body) -> tuple[float, ...]:
    """(θ, x, y, ẋ, ẏ, θ̇, f_x, f_y, τ) of a body, through pymunk's properties."""
    return (
        body.angle,
        *body.position,
        *body.velocity,
        body.angular_velocity,
        *body.force,
        body.torque,
    )


def all_bodies(space: pymunk.Space) -> list[pymunk.Body]:
    return [*space.bodies, space.static_body]


def with_kinematic(space: pymunk.Space, body: pymunk.Body) -> pymunk.Body:
    """Add a turned kinematic body pivoted to the body; return it."""
    kinematic = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
    kinematic.position, kinematic.angle = (0.2, 0.1), 0.3
    space.add(kinematic, pymunk.PivotJoint(kinematic, body, (0.2, 0.1)))
    return kinematic


def test_body_batch_reads_every_body_as_the_properties_in_its_order():
    space, body, _, _ = moving_pair()  # two dynamic bodies and the static body (its obstacle)
    with_kinematic(space, body)
    batch = chipmunk.BodyBatch(space, STATE_FIELDS)
    records = batch.read()
    bodies = all_bodies(space)
    assert batch.stride == 6 and len(records) == 6 * len(bodies) == 24
    for body in bodies:
        at = batch.offset(body)
        assert tuple(records[at : at + 6]) == body_state(body)[:6]
    assert sorted(batch.offset(body) for body in bodies) == [0, 6, 12, 18]


def test_body_batch_follows_bodies_added_later():
    space = pymunk.Space()
    first = pymunk.Body(1.0, 1.0)
    first.angle = 0.5
    space.add(first)
    batch = chipmunk.BodyBatch(space, BodyFields.ANGLE)
    assert batch.read().tolist() == [0.5]
    second = pymunk.Body(2.0, 1.0)
    second.angle = -1.5
    space.add(second, pymunk.Circle(space.static_body, 1.0))  # the static body joins too
    assert sorted(batch.read().tolist()) == [-1.5, 0.0, 0.5]
    assert batch.read()[batch.offset(second)] == -1.5
    many = [pymunk.Body(1.0, 1.0) for _ in range(60)]  # the C array grows, moving in memory
    for k, body in enumerate(many):
        body.angle = 0.01 * k
    space.add(*many)
    records = batch.read()
    assert [records[batch.offset(body)] for body in [first, second, *many]] == [
        0.5,
        -1.5,
        *(0.01 * k for k in range(60)),
    ]
    with pytest.raises(ValueError, match="not in the space"):
        batch.offset(pymunk.Body(1.0, 1.0))


def test_body_records_pack_the_fields_in_the_order_the_world_reads_them():
    # hqp_env.world.substeps and drive_state index the records in pymunk.batch's documented
    # packing order; a load is the last three floats of a record read.
    assert get_body_layout(RECORD_FIELDS).fields == {
        BodyFields.ANGLE: (0, 1),
        BodyFields.VELOCITY: (1, 2),
        BodyFields.ANGULAR_VELOCITY: (3, 1),
        BodyFields.FORCE: (4, 2),
        BodyFields.TORQUE: (6, 1),
    }
    assert get_body_layout(LOAD_FIELDS).fields == {
        BodyFields.FORCE: (0, 2),
        BodyFields.TORQUE: (2, 1),
    }
    assert list(get_body_layout(STATE_FIELDS).fields.values()) == [(0, 1), (1, 2), (3, 2), (5, 1)]
