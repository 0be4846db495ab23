r"""The robots' state, the payload's pose and the pin forces, read in one compiled call.

For every robot, from its record (θ, x, y, ẋ, ẏ, θ̇) and its wheels' rim speeds (s_l, s_r)
[m/s], one row of :data:`ROW` floats:

.. math:: \big(x,\ y,\ \theta,\ \dot x,\ \dot y,\ \dot\theta,\
          \dot y \cos\theta - \dot x \sin\theta,\
          s_l - v_f + \dot\theta b/2,\ s_r - v_f - \dot\theta b/2\big),
          \qquad v_f = \dot x \cos\theta + \dot y \sin\theta,

the pose, the velocity, the lateral slip [m/s] and the wheels' longitudinal slips [m/s]
(:class:`~hqp_env.world.robots.DriveState`); then the carried body's pose (x, y, ψ) from its
record, and every pin's force |impulse| / h [N] over the last substep h, from
``cpConstraintGetImpulse``. The records are read with ``pymunk.batch``'s getter
(:class:`~hqp_env.world.chipmunk.BodyBatch`) from here.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from pymunk.batch import BodyFields

from hqp_env.world.chipmunk import compiled_constraint_impulse, compiled_each_body
from hqp_env.world.drive_layout import ROW

__all__ = ["STATE_FIELDS", "read_drive_state"]

#: The fields of the records read, (θ, x, y, ẋ, ẏ, θ̇) in pymunk.batch's packing order.
STATE_FIELDS = (
    BodyFields.ANGLE | BodyFields.POSITION | BodyFields.VELOCITY | BodyFields.ANGULAR_VELOCITY
)


_SIGNATURE = numba.float64[::1](
    numba.float64[::1],
    numba.intc[::1],
    numba.int64[::1],
    numba.int64[::1],
    numba.int64,
    numba.int64[::1],
    numba.float64[:, ::1],
    numba.float64,
    numba.float64,
)


@numba.njit(_SIGNATURE, cache=True)
def read_drive_state(records, count, addresses, bodies, carried, pins, rims, half_track, substep):
    """Read every body's record and return the robots' rows, the carried pose, the pin forces.

    Args:
        records: the batch's array of records (θ, x, y, ẋ, ẏ, θ̇) as of its last read, float64.
        count: the batch's ``num`` field (:attr:`~hqp_env.world.chipmunk.BodyBatch.count`).
        addresses: the batch's space, iteration data, getter and setter addresses.
        bodies: per robot, the offset of its record, (n,).
        carried: the offset of the carried body's record, or -1 for none.
        pins: the addresses of the pins' constraints, (m,).
        rims: the wheels' rim speeds (s_l, s_r) [m/s] per robot, (n, 2).
        half_track: b / 2 [m].
        substep: h [s].

    Returns:
        n rows of :data:`ROW`, then (x, y, ψ) of the carried body if any, then m pin forces,
        flat; empty if the space's bodies no longer fill ``records`` (then read and lay them
        out again, and call again).
    """
    count[0] = 0
    compiled_each_body(addresses[0], addresses[2], addresses[1])
    if count[0] != records.size:
        return np.empty(0)
    robots = bodies.size
    tail = robots * ROW
    table = np.empty(tail + (3 if carried >= 0 else 0) + pins.size)
    for robot in range(robots):
        at = bodies[robot]
        theta = records[at]
        vx = records[at + 3]
        vy = records[at + 4]
        rate = records[at + 5]
        c = math.cos(theta)
        s = math.sin(theta)
        forward = vx * c + vy * s
        turn = rate * half_track
        row = table[robot * ROW : (robot + 1) * ROW]
        row[0] = records[at + 1]
        row[1] = records[at + 2]
        row[2] = theta
        row[3] = vx
        row[4] = vy
        row[5] = rate
        row[6] = vy * c - vx * s
        row[7] = rims[robot, 0] - forward + turn
        row[8] = rims[robot, 1] - forward - turn
    if carried >= 0:
        table[tail] = records[carried + 1]
        table[tail + 1] = records[carried + 2]
        table[tail + 2] = records[carried]
        tail += 3
    for pin in range(pins.size):
        table[tail + pin] = compiled_constraint_impulse(pins[pin]) / substep
    return table
