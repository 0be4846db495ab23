"""Chipmunk's C functions, called directly, for the world's per-substep and per-period work.

pymunk's properties wrap every C call in Python: ``body.velocity`` costs about 0.65 µs, of
which the C call ``cpBodyGetVelocity`` is 0.25 µs, ``body.force = f`` 0.35 µs against
0.26 µs, ``space.step`` 0.95 µs around a 0.3 µs call. Before each of the 10 substeps of a
control period the world reads three values of every robot and writes three
(:mod:`hqp_env.world.robots`), then reads every body for the readout and queries the
obstacles for sensing: through the properties that overhead was half of a world step. The
names below are the very C functions the properties call, so the results are bit-identical;
they take the C handles of the space, bodies, shapes and constraints (:func:`handle`).

The handles (``Space._space``, ``Body._body``, ``Shape._shape``, ``Constraint._constraint``)
and the cffi library are pymunk internals, stable since pymunk 6;
tests/world/test_world_chipmunk.py checks every function here against pymunk's public API, so
an upgrade that changes them fails there first.
"""

from __future__ import annotations

from typing import Any

import pymunk
from pymunk._chipmunk_cffi import ffi, lib

__all__ = [
    "body_angle",
    "body_angular_velocity",
    "body_position",
    "body_velocity",
    "constraint_impulse",
    "handle",
    "new_point_query_info",
    "set_body_angle",
    "set_body_force",
    "set_body_torque",
    "shape_point_query",
    "space_step",
]

#: ``body_angle(h) -> float`` [rad], as ``Body.angle``.
body_angle = lib.cpBodyGetAngle
#: ``body_angular_velocity(h) -> float`` [rad/s], as ``Body.angular_velocity``.
body_angular_velocity = lib.cpBodyGetAngularVelocity
#: ``body_position(h) -> cpVect`` (fields x, y) [m], as ``Body.position``.
body_position = lib.cpBodyGetPosition
#: ``body_velocity(h) -> cpVect`` (fields x, y) [m/s], as ``Body.velocity``.
body_velocity = lib.cpBodyGetVelocity
#: ``set_body_angle(h, angle)`` [rad], as ``Body.angle = angle``.
set_body_angle = lib.cpBodySetAngle
#: ``set_body_force(h, (fx, fy))`` [N], as ``Body.force = (fx, fy)``.
set_body_force = lib.cpBodySetForce
#: ``set_body_torque(h, torque)`` [N m], as ``Body.torque = torque``.
set_body_torque = lib.cpBodySetTorque
#: ``constraint_impulse(h) -> float`` [N s], as ``Constraint.impulse``.
constraint_impulse = lib.cpConstraintGetImpulse
#: ``shape_point_query(h, (x, y), info) -> distance`` [m], as ``Shape.point_query``: fills
#: ``info`` (from :func:`new_point_query_info`) with the closest point ``info.point`` and the
#: distance's gradient ``info.gradient``.
shape_point_query = lib.cpShapePointQuery
#: ``space_step(h, dt)``: the C step of ``Space.step(dt)`` without pymunk's bookkeeping around
#: it (a first-step mass check, and the additions, removals and post-step callbacks queued
#: during the step): valid for a space whose bodies have a mass and whose callbacks do not
#: change it, as the world's.
space_step = lib.cpSpaceStep


def handle(item: pymunk.Space | pymunk.Body | pymunk.Shape | pymunk.Constraint) -> Any:
    """The C handle of a pymunk space, body, shape or constraint, for the functions above."""
    if isinstance(item, pymunk.Space):
        return item._space
    if isinstance(item, pymunk.Body):
        return item._body
    if isinstance(item, pymunk.Shape):
        return item._shape
    if isinstance(item, pymunk.Constraint):
        return item._constraint
    raise TypeError(
        f"expected a pymunk Space, Body, Shape or Constraint, got {type(item).__name__}"
    )


def new_point_query_info() -> Any:
    """A ``cpPointQueryInfo`` for :func:`shape_point_query` to fill (reusable)."""
    return ffi.new("cpPointQueryInfo *")
