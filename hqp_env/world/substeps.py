r"""The control period's physics substeps in one compiled call: wheel forces, grooves, steps.

Before each substep h of the period, for every robot with heading θ, velocity (ẋ, ẏ) and
yaw rate θ̇ at the substep's start (:mod:`hqp_env.world.robots` gives the model):

.. math:: \hat\theta = \theta + \dot\theta h, \qquad
          v_f = \dot x \cos\hat\theta + \dot y \sin\hat\theta, \\
          F_l = \operatorname{clamp}\big(k (s_l - v_f + \dot\theta b/2), \pm F_{\max}/2\big),
          \qquad
          F_r = \operatorname{clamp}\big(k (s_r - v_f - \dot\theta b/2), \pm F_{\max}/2\big),

and the robot gets the force (F_l + F_r)(cos θ̂, sin θ̂) [N], the torque (F_r - F_l) b/2 [N m]
and its control body the angle θ̂ [rad]; then the space steps by h. The wheel forces are
held over the substep (explicit), with the rim speeds (s_l, s_r) [m/s] of the wheel model.

Every body's (θ, ẋ, ẏ, θ̇, f_x, f_y, τ) is read with ``pymunk.batch``'s getter and every
body's (f_x, f_y, τ) written back with its setter (the robots' new, the other bodies' as
read), the control bodies' angles set with ``cpBodySetAngle`` and the space stepped with
``cpSpaceStep``, all from here (:mod:`hqp_env.world.chipmunk`). These are the C calls the
properties make, with the same IEEE arithmetic as the Python law this replaces: the same
bits. (Writing back only forces and torques spares the setters of the other fields, which
with their own values changed nothing: 0.18 µs instead of 0.5 µs for 10 bodies.)
"""

from __future__ import annotations

import math

import numba
from pymunk.batch import BodyFields

from hqp_env.world.chipmunk import (
    compiled_body_set_angle,
    compiled_each_body,
    compiled_space_step,
)

__all__ = ["LOAD_FIELDS", "RECORD_FIELDS", "run_substeps"]

#: The fields of the records read before a substep, (θ, ẋ, ẏ, θ̇, f_x, f_y, τ) in
#: pymunk.batch's packing order, and of those written back, (f_x, f_y, τ).
RECORD_FIELDS = (
    BodyFields.ANGLE
    | BodyFields.VELOCITY
    | BodyFields.ANGULAR_VELOCITY
    | BodyFields.FORCE
    | BodyFields.TORQUE
)
LOAD_FIELDS = BodyFields.FORCE | BodyFields.TORQUE
_RECORD = 7  # floats per record read, the last _LOAD of which a load
_LOAD = 3  # floats per load written

_SIGNATURE = numba.int64(
    numba.float64[::1],
    numba.intc[::1],
    numba.int64[::1],
    numba.float64[::1],
    numba.intc[::1],
    numba.int64[::1],
    numba.int64[::1],
    numba.int64[::1],
    numba.float64[::1],
    numba.types.Array(numba.float64, 3, "C", readonly=True),
    numba.float64[::1],
    numba.int64,
)


@numba.njit(cache=True)
def _clamp(force, limit):
    """The force clamped to [-limit, limit] (a NaN stays NaN)."""
    if force > limit:
        return limit
    if force < -limit:
        return -limit
    return force


@numba.njit(_SIGNATURE, cache=True)
def run_substeps(
    records,
    count,
    addresses,
    loads,
    loads_count,
    loads_addresses,
    robots,
    controls,
    limits,
    rims,
    constants,
    substeps,
):
    """Run ``substeps`` physics substeps of the wheel drive; return how many ran.

    Args:
        records: the reading batch's array of records (θ, ẋ, ẏ, θ̇, f_x, f_y, τ) as of its
            last :meth:`~hqp_env.world.chipmunk.BodyBatch.read`, float64.
        count: that batch's ``num`` field (:attr:`~hqp_env.world.chipmunk.BodyBatch.count`).
        addresses: that batch's space, iteration data, getter and setter addresses.
        loads: the writing batch's array of records (f_x, f_y, τ), as long for as many bodies.
        loads_count: that batch's ``num`` field.
        loads_addresses: that batch's addresses.
        robots: per robot, the index of its body in the space's iteration order, (n,).
        controls: per robot, the address of its control body, (n,).
        limits: per robot, F_max / 2 [N], (n,).
        rims: rim speeds (s_l, s_r) [m/s] per substep and robot, (substeps, n, 2), or
            (1, n, 2) for the same speeds in every substep.
        constants: (k [N s/m], b / 2 [m], h [s]).
        substeps: how many substeps to run.

    Returns:
        ``substeps``, or the substep at whose start the space's bodies no longer filled
        ``records`` (then nothing more is read or written): 0 when bodies were added since
        the last read (read and lay them out again, and call again). Bodies cannot change
        during the loop: Chipmunk aborts when a callback adds or removes one while it steps.
    """
    stiffness, half_track, substep = constants[0], constants[1], constants[2]
    bodies = loads.size // _LOAD
    last_row = rims.shape[0] - 1
    for step in range(substeps):
        count[0] = 0
        compiled_each_body(addresses[0], addresses[2], addresses[1])
        if count[0] != records.size or records.size != bodies * _RECORD:
            return step
        for body in range(bodies):  # every body's load as read, then the robots' new ones
            for field in range(_LOAD):
                loads[body * _LOAD + field] = records[body * _RECORD + _RECORD - _LOAD + field]
        speeds = rims[min(step, last_row)]
        for robot in range(robots.size):
            at = robots[robot] * _RECORD
            limit = limits[robot]
            rate = records[at + 3]
            heading = records[at] + rate * substep
            c = math.cos(heading)
            s = math.sin(heading)
            forward = records[at + 1] * c + records[at + 2] * s
            turn = rate * half_track
            force_left = _clamp(stiffness * (speeds[robot, 0] - forward + turn), limit)
            force_right = _clamp(stiffness * (speeds[robot, 1] - forward - turn), limit)
            total = force_left + force_right
            load = robots[robot] * _LOAD
            loads[load] = total * c
            loads[load + 1] = total * s
            loads[load + 2] = (force_right - force_left) * half_track
            compiled_body_set_angle(controls[robot], heading)
        loads_count[0] = 0
        compiled_each_body(loads_addresses[0], loads_addresses[3], loads_addresses[1])
        compiled_space_step(addresses[0], substep)
    return substeps
