"""Chipmunk's C functions, called directly, for the world's per-substep and per-period work.

pymunk's properties wrap every C call in Python: ``body.velocity`` costs about 0.65 µs, of
which the C call ``cpBodyGetVelocity`` is 0.25 µs, ``body.force = f`` 0.35 µs against
0.26 µs, ``space.step`` 0.95 µs around a 0.3 µs call. The names below are the very C
functions the properties call, so the results are bit-identical; they take the C handles of
the space, bodies and constraints (:func:`handle`), or in compiled code their
addresses (:func:`address`).

Before each of the 10 substeps of a control period the world reads the angle, angular
velocity and velocity of every robot and writes its force, torque and control body's angle
(:mod:`hqp_env.world.substeps`). :class:`BodyBatch` reads or writes the fields of every body
of the space in one call, through the C iterators of ``pymunk.batch``, which call the same
getters and setters as the properties.

The substeps and the state readout run in compiled code (numba), which calls the library
through :data:`compiled_space_step`, :data:`compiled_each_body`,
:data:`compiled_body_set_angle` and :data:`compiled_constraint_impulse`: they name its
exported ``cpSpaceStep``, ``cpSpaceEachBody``, ``cpBodySetAngle`` and
``cpConstraintGetImpulse``, which numba's linker resolves by symbol
when it loads the code, from its cache as well (an address baked into cached code would be
another process's).

The handles (``Space._space``, ``Body._body``, ``Constraint._constraint``),
the cffi library and ``pymunk.batch``'s C iterators are pymunk internals (the handles stable
since pymunk 6; the batch fields and layouts used here are pymunk 7.4's);
tests/world/test_world_chipmunk.py checks everything here against pymunk's public API. A pymunk
whose internals differ runs the world on the public-API path instead
(:func:`hqp_env.world.drive_paths.compiled_path_error` says why).
"""

from __future__ import annotations

from typing import Any

import numba
import numpy as np
import pymunk
import pymunk._chipmunk
from llvmlite import binding
from numba import types
from pymunk._chipmunk_cffi import ffi, lib
from pymunk.batch import BodyFields, get_body_layout

__all__ = [
    "BodyBatch",
    "address",
    "compiled_body_set_angle",
    "compiled_constraint_impulse",
    "compiled_each_body",
    "compiled_space_step",
    "handle",
]

if numba.config.DISABLE_JIT:  # the kernels run as Python (to debug them): the same C calls

    def compiled_space_step(space: int, dt: float) -> None:
        """``cpSpaceStep`` of the space at address ``space``, through cffi."""
        lib.cpSpaceStep(ffi.cast("cpSpace *", int(space)), dt)

    def compiled_each_body(space: int, iterator: int, data: int) -> None:
        """``cpSpaceEachBody`` with the iterator function at ``iterator``, through cffi."""
        function = ffi.cast("cpSpaceBodyIteratorFunc", int(iterator))
        lib.cpSpaceEachBody(
            ffi.cast("cpSpace *", int(space)), function, ffi.cast("void *", int(data))
        )

    def compiled_body_set_angle(body: int, angle: float) -> None:
        """``cpBodySetAngle`` of the body at address ``body``, through cffi."""
        lib.cpBodySetAngle(ffi.cast("cpBody *", int(body)), angle)

    def compiled_constraint_impulse(constraint: int) -> float:
        """``cpConstraintGetImpulse`` of the constraint at that address, through cffi."""
        return lib.cpConstraintGetImpulse(ffi.cast("cpConstraint *", int(constraint)))

else:
    # The library's symbols, for numba's linker (its own, in-process: pymunk has loaded it).
    # substeps.py and drive_state.py compile these signatures into their cached code: after
    # changing one, delete those modules' numba cache (__pycache__/*.nbi, *.nbc).
    binding.load_library_permanently(pymunk._chipmunk.__file__)
    #: In compiled code, ``compiled_space_step(space, dt)``: the C step of ``Space.step(dt)`` of
    #: the space at address ``space``, without pymunk's bookkeeping around it (a first-step mass
    #: check, and the additions, removals and post-step callbacks queued during the step): valid
    #: for a space whose bodies have a mass and whose callbacks do not change it, as the world's.
    compiled_space_step = types.ExternalFunction(
        "cpSpaceStep", types.void(types.intp, types.float64)
    )
    #: In compiled code, ``compiled_each_body(space, iterator, data)``: ``cpSpaceEachBody``, the
    #: C function at address ``iterator`` called with every body of the space and ``data``.
    compiled_each_body = types.ExternalFunction(
        "cpSpaceEachBody", types.void(types.intp, types.intp, types.intp)
    )
    #: In compiled code, ``compiled_body_set_angle(body, angle)``: ``Body.angle = angle`` [rad]
    #: for the body at address ``body``.
    compiled_body_set_angle = types.ExternalFunction(
        "cpBodySetAngle", types.void(types.intp, types.float64)
    )
    #: In compiled code, ``compiled_constraint_impulse(constraint) -> float`` [N s]:
    #: ``Constraint.impulse`` of the constraint at that address.
    compiled_constraint_impulse = types.ExternalFunction(
        "cpConstraintGetImpulse", types.float64(types.intp)
    )

_each_body = lib.cpSpaceEachBody
_get_fields = ffi.addressof(lib, "pmSpaceBodyGetIteratorFuncBatched")
_set_fields = ffi.addressof(lib, "pmSpaceBodySetIteratorFuncBatched")
_FLOAT_BYTES = ffi.sizeof("cpFloat")


def handle(item: pymunk.Space | pymunk.Body | pymunk.Constraint) -> Any:
    """The C handle of a pymunk space, body or constraint, for the functions above."""
    if isinstance(item, pymunk.Space):
        return item._space
    if isinstance(item, pymunk.Body):
        return item._body
    if isinstance(item, pymunk.Constraint):
        return item._constraint
    raise TypeError(f"expected a pymunk Space, Body or Constraint, got {type(item).__name__}")


def address(pointer: Any) -> int:
    """The address of a C handle or other cffi pointer, as an integer for compiled code."""
    return int(ffi.cast("intptr_t", pointer))


class BodyBatch:
    """Fields of every body of a space, read and written back in one C call each.

    :meth:`read` fills one record of floats per body, in the space's iteration order (the
    order the bodies were added while none is removed, the space's static body included once
    ``Space.static_body`` has been asked for), with the selected fields in pymunk.batch's
    packing order (``pymunk.batch.get_body_layout``): angle, position, velocity, angular
    velocity, force, torque, vectors as x then y; ANGLE | VELOCITY | ANGULAR_VELOCITY, for
    one, gives (θ, ẋ, ẏ, θ̇) per body. The setter iterator (``addresses[3]``) sets the same fields
    of every body from the records, edited or not: a field left as read is set to its own value,
    which changes nothing but wakes the body (the world's space never lets bodies sleep).

    These are ``pymunk.batch``'s C iterators, which call ``cpBodyGetAngle``,
    ``cpBodySetForce``... as pymunk's properties do; ``pymunk.batch.get_space_bodies`` costs
    1.9 µs around this 0.55 µs call for 9 bodies, in its own Python.

    Compiled code reads as :meth:`read` does, and writes, with :data:`compiled_each_body`, the
    :attr:`addresses` and the :attr:`count` field, in the array the last :meth:`read` returned:
    valid while no body is added, as the records then stay where they are.

    Args:
        space: the space whose bodies to read and write (bodies may be added between reads;
            a removal moves the last body into the gap).
        fields: the fields of a record (not ``BODY_ID``).
    """

    def __init__(self, space: pymunk.Space, fields: BodyFields) -> None:
        self.stride = get_body_layout(fields).float_stride
        """Floats per record."""
        self._space = space  # keeps the C space behind the handle alive
        self._handle = handle(space)
        self._floats = ffi.gc(lib.pmFloatArrayNew(0), lib.pmFloatArrayFree)
        self._ids = ffi.gc(lib.pmIntArrayNew(0), lib.pmIntArrayFree)
        self._fields = self._iteration(fields)
        self.addresses = np.array(
            [address(pointer) for pointer in (self._handle, self._fields, _get_fields, _set_fields)]
        )
        """The space's, the iteration data's and the getter's and setter's addresses, int64
        (4,): ``compiled_each_body(addresses[0], addresses[2], addresses[1])`` reads,
        ``compiled_each_body(addresses[0], addresses[3], addresses[1])`` writes."""
        self.count = np.frombuffer(ffi.buffer(self._floats, ffi.sizeof("int")), np.intc)
        """The C array's ``num`` field, int32 (1,), a view: the floats read, and where the
        setter starts taking them; set it to 0 before every read and write."""
        self._records = np.empty(0)
        self._num = self._max = 0  # the array's length and capacity the records are for

    def _iteration(self, fields: BodyFields) -> Any:
        data = ffi.new("pmBatchedData *")
        data.fields = fields.value
        data.floatArray = self._floats
        data.intArray = self._ids
        return data

    def read(self) -> np.ndarray:
        """Every body's record, as a writable view of doubles valid until the next read.

        The view's length is the number of bodies times :attr:`stride`; the record of a body
        starts at :meth:`offset`.
        """
        floats = self._floats
        floats.num = 0
        _each_body(self._handle, _get_fields, self._fields)
        # The iterator appends and reallocates the array as it grows, which changes its
        # capacity: a new view only then, or when the number of bodies changes.
        if floats.num != self._num or floats.max != self._max:
            self._num, self._max = floats.num, floats.max
            self._records = np.frombuffer(ffi.buffer(floats.arr, floats.num * _FLOAT_BYTES))
        return self._records

    def offset(self, body: pymunk.Body) -> int:
        """Where the body's record starts in the view :meth:`read` returns (as of now).

        Raises:
            ValueError: if the body is not in the space.
        """
        ids = self._ids
        ids.num = 0
        _each_body(self._handle, _get_fields, self._iteration(BodyFields.BODY_ID))
        order = ffi.unpack(ids.arr, ids.num)
        if body.id not in order:
            raise ValueError(f"{body} is not in the space")
        return order.index(body.id) * self.stride
