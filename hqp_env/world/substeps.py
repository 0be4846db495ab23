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

Every body of the space is read and written with ``pymunk.batch``'s iterators
(:class:`~hqp_env.world.chipmunk.BodyBatch`) and the space stepped with ``cpSpaceStep``, all
from here (:data:`~hqp_env.world.chipmunk.compiled_each_body`,
:data:`~hqp_env.world.chipmunk.compiled_space_step`): the same C calls, in the same order and
with the same IEEE arithmetic as the Python loop this replaces, so the same bits.
"""

from __future__ import annotations

import math

import numba

from hqp_env.world.chipmunk import compiled_each_body, compiled_space_step

__all__ = ["run_substeps"]

_SIGNATURE = numba.int64(
    numba.float64[::1],
    numba.intc[::1],
    numba.int64[::1],
    numba.int64[:, ::1],
    numba.float64[::1],
    numba.float64[:, :, ::1],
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
def run_substeps(records, count, addresses, slots, limits, rims, constants, substeps):
    """Run ``substeps`` physics substeps of the wheel drive; return how many ran.

    Args:
        records: every body's record (θ, ẋ, ẏ, θ̇, f_x, f_y, τ), as read just before the call
            (:meth:`~hqp_env.world.chipmunk.BodyBatch.read`), float64.
        count: the batch's ``num`` field (:attr:`~hqp_env.world.chipmunk.BodyBatch.count`).
        addresses: the batch's space, iteration data, getter and setter addresses.
        slots: per robot, the offsets of its record and of its control body's record, (n, 2).
        limits: per robot, F_max / 2 [N], (n,).
        rims: rim speeds (s_l, s_r) [m/s] per substep and robot, (substeps, n, 2), or
            (1, n, 2) for the same speeds in every substep.
        constants: (k [N s/m], b / 2 [m], h [s]).
        substeps: how many substeps to run.

    Returns:
        ``substeps``, or the substep at which the space no longer had ``len(records)`` floats
        of records (a body added or removed by a callback): nothing more is read then.
    """
    space, data, getter, setter = addresses[0], addresses[1], addresses[2], addresses[3]
    stiffness, half_track, substep = constants[0], constants[1], constants[2]
    last_row = rims.shape[0] - 1
    for step in range(substeps):
        if step > 0:
            count[0] = 0
            compiled_each_body(space, getter, data)
            if count[0] != records.size:
                return step
        speeds = rims[min(step, last_row)]
        for robot in range(slots.shape[0]):
            at = slots[robot, 0]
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
            records[at + 4] = total * c
            records[at + 5] = total * s
            records[at + 6] = (force_right - force_left) * half_track
            records[slots[robot, 1]] = heading
        count[0] = 0
        compiled_each_body(space, setter, data)
        compiled_space_step(space, substep)
    return substeps
