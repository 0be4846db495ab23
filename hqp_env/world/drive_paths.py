r"""Two ways to run the wheel drive's substeps and read its state: compiled, or pymunk's API.

:class:`~hqp_env.world.robots.WheelDrive` hands both jobs of a control period to a path:

- ``advance``: before each physics substep h, every robot's wheel forces from its state at
  the substep's start (the law of :mod:`hqp_env.world.substeps`), its control body turned to
  θ̂ = θ + θ̇ h, then the space stepped by h;
- ``state_table``: every robot's row (x, y, θ, ẋ, ẏ, θ̇, lateral slip, the wheels' slips) of
  :mod:`hqp_env.world.drive_state`, then the carried body's pose and the pins' forces.

:class:`CompiledPath` does both in one compiled call each, through Chipmunk's C functions
(:mod:`hqp_env.world.chipmunk`): the fast path, which relies on pymunk 7.4's internals.
:class:`PublicPath` does the same arithmetic in Python through pymunk's public properties
(``Body.angle``, ``Body.force``, ``Space.step``, ``Constraint.impulse``), which call the same
C functions: the same bits, several times slower. :func:`physics_path` chooses: the
environment variable ``HQP_ENV_PHYSICS`` (``compiled`` or ``public``) if set, else the
compiled path when this pymunk's internals are the ones it was written for, else the public
one.
"""

from __future__ import annotations

import functools
import math
import os
from typing import Literal, Protocol

import numpy as np
import pymunk

__all__ = [
    "PHYSICS_VARIABLE",
    "CompiledPath",
    "DrivePath",
    "PublicPath",
    "compiled_path_error",
    "physics_path",
]

PHYSICS_VARIABLE = "HQP_ENV_PHYSICS"
"""The environment variable that chooses the path: ``compiled`` or ``public``."""

try:  # the compiled path needs pymunk's internals (hqp_env.world.chipmunk)
    from hqp_env.world import chipmunk
    from hqp_env.world.drive_state import STATE_FIELDS, read_drive_state
    from hqp_env.world.substeps import LOAD_FIELDS, RECORD_FIELDS, run_substeps

    _IMPORT_ERROR = None
except (ImportError, AttributeError, OSError) as error:  # another pymunk: other internals
    _IMPORT_ERROR = f"{type(error).__name__}: {error}"

#: Floats per body the compiled kernels read and write, per batch of fields.
_STRIDES = {"substep": 7, "load": 3, "state": 6}


@functools.cache
def compiled_path_error() -> str | None:
    """Why the compiled path cannot run with this pymunk, or None when it can.

    Checks that the modules of the compiled path import, that pymunk's spaces and bodies
    have the C handles they use, and that ``pymunk.batch`` packs the floats per body the
    kernels read.
    """
    if _IMPORT_ERROR is not None:
        return _IMPORT_ERROR
    try:
        space = pymunk.Space()
        space.add(pymunk.Body(1.0, 1.0))
        chipmunk.handle(space)
        fields = {"substep": RECORD_FIELDS, "load": LOAD_FIELDS, "state": STATE_FIELDS}
        strides = {name: chipmunk.BodyBatch(space, value).stride for name, value in fields.items()}
    except (AttributeError, TypeError) as error:
        return f"{type(error).__name__}: {error}"
    if strides != _STRIDES:
        return f"pymunk.batch packs {strides} floats per body, the kernels read {_STRIDES}"
    return None


def physics_path() -> Literal["compiled", "public"]:
    """The path a new drive takes (module docstring).

    Raises:
        ValueError: for another value of ``HQP_ENV_PHYSICS``, or ``compiled`` asked for
            with a pymunk whose internals differ.
    """
    asked = os.environ.get(PHYSICS_VARIABLE, "")
    if asked not in ("", "compiled", "public"):
        raise ValueError(
            f"{PHYSICS_VARIABLE} must be 'compiled' or 'public' (or unset: compiled when "
            f"pymunk's internals allow it), got {asked!r}"
        )
    error = compiled_path_error() if asked != "public" else None
    if asked == "compiled" and error is not None:
        raise ValueError(
            f"{PHYSICS_VARIABLE}=compiled, but pymunk {pymunk.version} does not have the "
            f"internals the compiled path calls ({error}); unset it to use the public path"
        )
    return "compiled" if asked != "public" and error is None else "public"


class DrivePath(Protocol):
    """What both paths do.

    Each is built as ``Path(space, bodies, controls, limits, constants)``:

    - space: the space the bodies are in;
    - bodies: the robots' bodies;
    - controls: each robot's kinematic control body (its groove's);
    - limits: per robot, F_max / 2 [N], (n,);
    - constants: (k [N s/m], b / 2 [m], h [s]).
    """

    def carry(self, body: pymunk.Body, pins: list[pymunk.Constraint]) -> None:
        """Read the pose of ``body`` and the forces of ``pins`` with every state."""

    def advance(self, rim_speeds: np.ndarray, substeps: int) -> None:
        """Run ``substeps`` substeps with the rim speeds (s_l, s_r) [m/s], (k or 1, n, 2)."""

    def state_table(self, rim_speeds: np.ndarray) -> np.ndarray:
        """The robots' rows, the carried pose and the pin forces, flat (module docstring)."""


class PublicPath:
    """The drive's substeps and state through pymunk's public API (module docstring).

    Built as every :class:`DrivePath` is.
    """

    def __init__(
        self,
        space: pymunk.Space,
        bodies: list[pymunk.Body],
        controls: list[pymunk.Body],
        limits: np.ndarray,
        constants: np.ndarray,
    ) -> None:
        self._space = space
        self._robots = list(zip(bodies, controls, limits.tolist(), strict=True))
        self._bodies = bodies
        self._stiffness, self._half_track, self._substep = constants.tolist()
        self._carried: pymunk.Body | None = None
        self._pins: list[pymunk.Constraint] = []

    def carry(self, body: pymunk.Body, pins: list[pymunk.Constraint]) -> None:
        """Read the pose of ``body`` and the forces of ``pins`` with every state."""
        self._carried, self._pins = body, list(pins)

    def advance(self, rim_speeds: np.ndarray, substeps: int) -> None:
        """Run ``substeps`` substeps with the rim speeds (s_l, s_r) [m/s], (k or 1, n, 2)."""
        k, half, h = self._stiffness, self._half_track, self._substep
        rows = rim_speeds.tolist()
        for step in range(substeps):
            speeds = rows[min(step, len(rows) - 1)]
            for (body, control, limit), (left_rim, right_rim) in zip(
                self._robots, speeds, strict=True
            ):
                rate = body.angular_velocity
                heading = body.angle + rate * h
                c, s = math.cos(heading), math.sin(heading)
                vx, vy = body.velocity
                forward = vx * c + vy * s
                turn = rate * half
                left = _clamp(k * (left_rim - forward + turn), limit)
                right = _clamp(k * (right_rim - forward - turn), limit)
                total = left + right
                body.force = (total * c, total * s)
                body.torque = (right - left) * half
                control.angle = heading
            self._space.step(h)

    def state_table(self, rim_speeds: np.ndarray) -> np.ndarray:
        """The robots' rows, the carried pose and the pin forces, flat (module docstring)."""
        half = self._half_track
        values: list[float] = []
        for body, (left_rim, right_rim) in zip(self._bodies, rim_speeds.tolist(), strict=True):
            theta, rate = body.angle, body.angular_velocity
            x, y = body.position
            vx, vy = body.velocity
            c, s = math.cos(theta), math.sin(theta)
            forward = vx * c + vy * s
            turn = rate * half
            values += (x, y, theta, vx, vy, rate, vy * c - vx * s)
            values += (left_rim - forward + turn, right_rim - forward - turn)
        if self._carried is not None:
            x, y = self._carried.position
            values += (x, y, self._carried.angle)
        values += [pin.impulse / self._substep for pin in self._pins]
        return np.array(values)


def _clamp(force: float, limit: float) -> float:
    """The force clamped to [-limit, limit] (a NaN stays NaN), as the compiled law does."""
    if force > limit:
        return limit
    if force < -limit:
        return -limit
    return force


class CompiledPath:
    """The drive's substeps and state in one compiled call each (module docstring).

    Every body's records are read and written in one C call each
    (:class:`~hqp_env.world.chipmunk.BodyBatch`): read before each substep, (f, τ) written
    back after it, and the state read after the period. They are laid out at the first call
    and again whenever bodies come in (the payload, at mounting). Built as every
    :class:`DrivePath` is.
    """

    def __init__(
        self,
        space: pymunk.Space,
        bodies: list[pymunk.Body],
        controls: list[pymunk.Body],
        limits: np.ndarray,
        constants: np.ndarray,
    ) -> None:
        self._bodies = bodies
        self._controls = controls  # keeps the C bodies behind the addresses alive
        self._limits = limits
        self._constants = constants
        self._substep_records = chipmunk.BodyBatch(space, RECORD_FIELDS)
        self._substep_loads = chipmunk.BodyBatch(space, LOAD_FIELDS)
        self._state_records = chipmunk.BodyBatch(space, STATE_FIELDS)
        # The records the compiled calls read and write. Per robot: its body's index in the
        # space's order, int64 (n,); where its state record (θ, x, y, ẋ, ẏ, θ̇) starts, int64
        # (n,), and the carried body's. The control bodies' addresses, to set their angles.
        self._substep_view = self._loads_view = self._state_view = np.empty(0)
        self._robot_order = np.zeros(len(bodies), dtype=np.int64)
        self._control_addresses = np.array(
            [chipmunk.address(chipmunk.handle(control)) for control in controls], dtype=np.int64
        )
        self._state_offsets = np.zeros(len(bodies), dtype=np.int64)
        self._carried: pymunk.Body | None = None
        self._carried_at = -1
        self._pins = np.zeros(0, dtype=np.int64)

    def carry(self, body: pymunk.Body, pins: list[pymunk.Constraint]) -> None:
        """Read the pose of ``body`` and the forces of ``pins`` with every state."""
        self._carried = body
        self._pins = np.array(
            [chipmunk.address(chipmunk.handle(pin)) for pin in pins], dtype=np.int64
        )
        self._state_view = np.empty(0)  # lay the records out again, with the body's

    def advance(self, rim_speeds: np.ndarray, substeps: int) -> None:
        """Run ``substeps`` substeps (:func:`~hqp_env.world.substeps.run_substeps`).

        Raises:
            RuntimeError: if the space's bodies still do not match the records after they
                were laid out again (an internal error).
        """
        done = self._run(rim_speeds, substeps)
        if done == 0 and substeps > 0:  # bodies were added since the last period
            self._lay_out_substep()
            done = self._run(rim_speeds, substeps)
        if done != substeps:
            raise RuntimeError(
                f"the space's bodies changed during physics substep {done}; the drive lets "
                "bodies be added only between periods"
            )

    def state_table(self, rim_speeds: np.ndarray) -> np.ndarray:
        """The robots' rows, the carried pose and the pin forces, flat (one compiled call)."""
        table = self._read_state(rim_speeds)
        if not table.size:  # bodies were added since the last state
            self._lay_out_state()
            table = self._read_state(rim_speeds)
        return table

    def _lay_out_substep(self) -> None:
        """Find the robots' records among the space's records now, size the loads'."""
        batch = self._substep_records
        self._substep_view = batch.read()
        self._loads_view = self._substep_loads.read()
        self._robot_order = np.array([batch.offset(body) // batch.stride for body in self._bodies])

    def _lay_out_state(self) -> None:
        """Find the robots' and the carried body's records among the space's records now."""
        batch = self._state_records
        self._state_view = batch.read()
        self._state_offsets = np.array([batch.offset(body) for body in self._bodies])
        self._carried_at = -1 if self._carried is None else batch.offset(self._carried)

    def _run(self, rim_speeds: np.ndarray, substeps: int) -> int:
        batch, loads = self._substep_records, self._substep_loads
        return run_substeps(
            self._substep_view,
            batch.count,
            batch.addresses,
            self._loads_view,
            loads.count,
            loads.addresses,
            self._robot_order,
            self._control_addresses,
            self._limits,
            rim_speeds,
            self._constants,
            substeps,
        )

    def _read_state(self, rim_speeds: np.ndarray) -> np.ndarray:
        batch = self._state_records
        return read_drive_state(
            self._state_view,
            batch.count,
            batch.addresses,
            self._state_offsets,
            self._carried_at,
            self._pins,
            rim_speeds,
            self._constants[1],
            self._constants[2],
        )
