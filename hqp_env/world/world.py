r"""The physical world: n unicycle robots, an optional pinned payload and static obstacles.

A top view in SI units (m, kg, s, rad, N), no gravity. Every control period dt is split into
a fixed number of physics substeps h = dt / substeps with a fixed number of solver iterations,
in a single-threaded pymunk space, so the same inputs give bit-identical runs. Per period:

1. the commands (v, ω) go through the robots' speed limiters and the wheels
   (:mod:`hqp_env.world.wheels`): the acceleration limits, saturation, optional lag and
   wheel-radius error give every wheel's rim speed per substep;
2. before each substep every robot gets its wheel force and torque from the slip between
   rim and ground, and its lateral no-slip constraint is aligned with its heading
   (:mod:`hqp_env.world.robots`), then the space steps by h;
3. a :class:`~hqp_env.world.readouts.Readout` is taken.

A period is three compiled calls (numba): the wheel plan (:mod:`hqp_env.world.wheel_plan`),
the substeps (:mod:`hqp_env.world.substeps`) and the readout of the robots' state, the
payload's pose and the pin forces (:mod:`hqp_env.world.drive_state`); they read and write
every body of the space in one C call each and call Chipmunk's C functions directly
(:mod:`hqp_env.world.chipmunk`): the same functions as pymunk's properties, without their
Python overhead. Bodies may be added to the space only between periods: Chipmunk aborts the
process when a callback adds or removes one while the space steps.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

import numpy as np
import pymunk
from numpy.typing import ArrayLike

from hqp_env.common.params import ControllerParams
from hqp_env.common.unicycle import offset_points
from hqp_env.world.contacts import ContactMonitor
from hqp_env.world.disturbances import Disturbances
from hqp_env.world.layers import OBSTACLE_FILTER, Layer
from hqp_env.world.obstacles import Obstacle, build_shapes
from hqp_env.world.payload import Payload, PayloadSpec
from hqp_env.world.readouts import Contacts, Readout, SensorReadings
from hqp_env.world.robots import RobotSpec, WheelDrive
from hqp_env.world.sensing import ObstacleSensor, noisy_poses
from hqp_env.world.specs import check_count, check_positive
from hqp_env.world.wheels import WheelModel

__all__ = ["MAX_PIN_GAP", "World"]

#: Farthest a pin hole may be from its robot's offset point when mounting [m] (*ours*).
MAX_PIN_GAP = 0.1


def _pose_array(poses: ArrayLike, name: str, n: int | None) -> np.ndarray:
    array = np.asarray(poses, dtype=float)
    if array.ndim != 2 or array.shape[1] != 3 or array.shape[0] < 1:
        raise ValueError(
            f"{name} must have shape (n, 3), rows (x [m], y [m], θ [rad]) with n >= 1, got "
            f"shape {array.shape}"
        )
    if n is not None and array.shape[0] != n:
        raise ValueError(f"{name} must have one row per robot, shape ({n}, 3), got {array.shape}")
    # count_nonzero: the same test as .all(), at half its cost on these small arrays.
    if np.count_nonzero(np.isfinite(array)) != array.size:
        rows = np.flatnonzero(~np.all(np.isfinite(array), axis=1)).tolist()
        raise ValueError(f"{name} must be finite; rows {rows} are not: {array[rows].tolist()}")
    return array


class World:
    """Robots carrying a payload among obstacles, stepped one control period at a time.

    Args:
        poses: initial robot centre poses (x, y, θ) [m, m, rad], shape (n, 3); θ is the
            heading, along the body's long axis.
        obstacles: static obstacles; index i in readings and contacts is ``obstacles[i]``.
        params: the controller's geometry and wheel limits: offset length l (where the
            payload is pinned and where sensing happens), wheel radius r, full track b and
            wheel-speed limits. Defaults to ``ControllerParams()``.
        robot: body and drive of every robot. Defaults to ``RobotSpec()`` (Husky).
        payload: the plate mounted by :meth:`mount_payload`. Defaults to ``PayloadSpec()``.
        disturbances: plant errors unknown to the controller. Defaults to none.
        dt: control period [s]; each :meth:`step` advances time by dt.
        substeps: physics substeps per control period (h = dt / substeps).
        iterations: pymunk solver iterations per substep.
        collision_slop: overlap [m] pymunk allows between touching shapes (pymunk's default,
            0.1, assumes pixels).
        payload_mounted: mount the payload at construction instead of by
            :meth:`mount_payload`.

    Obstacle shapes have friction 1, so a contact's Coulomb coefficient is the robot's or
    payload's ``contact_friction`` (robot against robot: their product).
    """

    def __init__(
        self,
        poses: ArrayLike,
        *,
        obstacles: Sequence[Obstacle] = (),
        params: ControllerParams | None = None,
        robot: RobotSpec | None = None,
        payload: PayloadSpec | None = None,
        disturbances: Disturbances | None = None,
        dt: float = 0.05,
        substeps: int = 10,
        iterations: int = 10,
        collision_slop: float = 1e-3,
        payload_mounted: bool = False,
    ) -> None:
        initial = _pose_array(poses, "poses", None)
        self._n = initial.shape[0]
        self._params = params if params is not None else ControllerParams()
        self._payload_spec = payload if payload is not None else PayloadSpec()
        self._dt = check_positive(dt, "dt", unit="s", hint="give the control period, e.g. 0.05")
        self._substeps = check_count(substeps, "substeps", hint="physics steps per control period")
        self._substep = self._dt / self._substeps
        self._obstacles = tuple(obstacles)
        slop = check_positive(collision_slop, "collision_slop", zero_allowed=True, unit="m")
        resolved = (disturbances if disturbances is not None else Disturbances()).for_robots(
            self._n
        )

        self._space = pymunk.Space(threaded=False)
        passes = check_count(iterations, "iterations", hint="solver passes per substep")
        self._space.iterations = passes
        self._space.collision_slop = slop
        spec = robot if robot is not None else RobotSpec()
        self._drive = WheelDrive(
            self._space,
            initial,
            spec,
            self._params.track_width,
            resolved.traction_scale,
            self._substep,
        )
        obstacle_of_shape = self._add_obstacles()
        self._sensor = ObstacleSensor(obstacle_of_shape)
        self._contacts = ContactMonitor(self._space, self._drive.shapes, obstacle_of_shape)
        self._wheels = WheelModel(
            self._params,
            resolved.actuator_lag,
            resolved.wheel_radius_ratio,
            self._substep,
            spec.max_acceleration,
            spec.max_angular_acceleration,
        )
        self._payload: Payload | None = None
        self._steps = 0
        self._readout = self._take_readout(np.zeros((self._n, 2)), Contacts())
        self._observed: np.ndarray | None = None  # the last observed_poses, for sense
        if payload_mounted:
            self.mount_payload()

    def _add_obstacles(self) -> dict[pymunk.Shape, int]:
        """Add the obstacles' shapes to the space; return each shape's obstacle index."""
        obstacle_of_shape: dict[pymunk.Shape, int] = {}
        for index, obstacle in enumerate(self._obstacles):
            for shape in build_shapes(obstacle, self._space.static_body):
                shape.filter = OBSTACLE_FILTER
                shape.collision_type = Layer.OBSTACLE
                shape.friction = 1.0
                obstacle_of_shape[shape] = index
        if obstacle_of_shape:
            self._space.add(*obstacle_of_shape)
        return obstacle_of_shape

    @property
    def n(self) -> int:
        """Number of robots."""
        return self._n

    @property
    def dt(self) -> float:
        """Control period [s]."""
        return self._dt

    @property
    def substeps(self) -> int:
        """Physics substeps per control period."""
        return self._substeps

    @property
    def physics(self) -> str:
        """How the substeps run: ``"compiled"`` or ``"public"`` (pymunk's properties).

        See :func:`~hqp_env.world.drive_paths.physics_path`.
        """
        return self._drive.physics

    @property
    def time(self) -> float:
        """Simulated time [s]."""
        return self._readout.time

    @property
    def obstacles(self) -> tuple[Obstacle, ...]:
        """The obstacles, in index order."""
        return self._obstacles

    @property
    def params(self) -> ControllerParams:
        """The geometry and wheel limits the world was built with."""
        return self._params

    @property
    def payload_mounted(self) -> bool:
        """Whether the payload is pinned to the robots."""
        return self._payload is not None

    @property
    def payload_size(self) -> np.ndarray | None:
        """The mounted plate's (length, width) [m] along its axes, centred on its pose."""
        return None if self._payload is None else self._payload.size

    @property
    def readout(self) -> Readout:
        """The latest readout (at construction: time 0, zero forces and wheel speeds)."""
        return self._readout

    @property
    def space(self) -> pymunk.Space:
        """The pymunk space, for drawing. Changing it breaks the world's guarantees."""
        return self._space

    def mount_payload(self, pin_points: ArrayLike | None = None, yaw: float | None = None) -> None:
        """Pin the payload to the robots (the S1 to S2 switch).

        The plate starts at rest (see :mod:`hqp_env.world.payload`).

        Args:
            pin_points: world positions [m] of the plate's pin holes, shape (n, 2), each
                within ``MAX_PIN_GAP`` of its robot's offset point: typically the desired
                shape placed over the formation, so that the pins pull the robots into the
                exact shape (the plate's holes are made for it). By default the holes are
                at the current offset points, and the formation error at mounting stays.
            yaw: the plate's axes [rad], e.g. the formation pose's ψ when the holes are the
                desired shape placed at that pose (the plate is then the shape's own plate);
                the robots' mean heading by default.

        Raises:
            RuntimeError: if the payload is already mounted (check :attr:`payload_mounted`).
            ValueError: for pin points of the wrong shape, not finite, or too far from the
                offset points.
        """
        if self._payload is not None:
            raise RuntimeError("the payload is already mounted; check World.payload_mounted")
        points = offset_points(self._readout.poses, self._params.offset_length)
        holes = points if pin_points is None else self._checked_pin_points(pin_points, points)
        if yaw is not None and not math.isfinite(yaw):
            raise ValueError(f"yaw must be a finite angle in rad, got {yaw!r}")
        self._payload = Payload(
            self._space,
            self._drive.bodies,
            holes,
            self._params.offset_length,
            self._payload_spec,
            None if yaw is None else float(yaw),
        )
        self._drive.carry(self._payload.body, self._payload.pins)
        drive = self._drive.state(self._wheels.rim_speeds)
        self._readout = dataclasses.replace(
            self._readout, payload_pose=drive.carried_pose, pin_forces=drive.pin_forces
        )

    def _checked_pin_points(self, pin_points: ArrayLike, points: np.ndarray) -> np.ndarray:
        holes = np.array(pin_points, dtype=float)
        if holes.shape != points.shape or not np.isfinite(holes).all():
            raise ValueError(
                f"pin_points must be finite, one (x, y) per robot, shape {points.shape}; got "
                f"{holes.shape}"
            )
        gaps = np.linalg.norm(holes - points, axis=1)
        if gaps.max() > MAX_PIN_GAP:
            robot = int(np.argmax(gaps))
            raise ValueError(
                f"pin hole {robot} is {gaps[robot]:.3g} m from robot {robot}'s offset point "
                f"(at most {MAX_PIN_GAP} m); mount only once the robots are in the shape"
            )
        return holes

    def step(self, commands: ArrayLike) -> Readout:
        """Apply commands for one control period dt and report the state at its end.

        Args:
            commands: (v [m/s], ω [rad/s]) per robot, shape (n, 2), finite. They are
                saturated at the wheels before being applied.

        Returns:
            The readout at the end of the period (also :attr:`readout`).

        Raises:
            ValueError: if the commands have the wrong shape or are not finite.
        """
        plan = self._wheels.plan(self._command_array(commands), self._substeps)
        self._contacts.start_period()
        self._drive.advance(plan.rim_speeds, self._substeps)
        self._steps += 1
        self._readout = self._take_readout(plan.commanded, self._contacts.period_contacts())
        return self._readout

    def _command_array(self, commands: ArrayLike) -> np.ndarray:
        array = np.asarray(commands, dtype=float, order="C")
        if array.shape != (self._n, 2):
            raise ValueError(
                f"commands must have shape ({self._n}, 2), rows (v [m/s], ω [rad/s]) per robot, "
                f"got shape {array.shape}"
            )
        # count_nonzero: the same test as .all(), at half its cost on these small arrays.
        if np.count_nonzero(np.isfinite(array)) != array.size:
            rows = np.flatnonzero(~np.all(np.isfinite(array), axis=1)).tolist()
            raise ValueError(
                f"commands must be finite; robots {rows} got {array[rows].tolist()} "
                "(send (0, 0) to stop a robot)"
            )
        return array

    def _take_readout(self, commanded: np.ndarray, contacts: Contacts) -> Readout:
        wheels = self._wheels
        drive = self._drive.state(wheels.rim_speeds)
        # The drive's arrays are read-only views; the wheel model's speeds are among them
        # uncopied, as the model replaces them every period and never writes into them.
        commanded.setflags(write=False)
        wheels.speeds.setflags(write=False)
        return Readout.of_read_only(
            time=self._steps * self._dt,
            poses=drive.poses,
            velocities=drive.velocities,
            payload_pose=drive.carried_pose,
            pin_forces=drive.pin_forces,
            lateral_slip=drive.lateral_slip,
            wheel_speeds_commanded=commanded,
            wheel_speeds_achieved=wheels.speeds,
            contacts=contacts,
            wheel_slip=drive.wheel_slip,
        )

    def sense(self, sensor_range: float, poses: ArrayLike | None = None) -> SensorReadings:
        """Obstacle readings from the offset points and from their centroid.

        Args:
            sensor_range: report obstacles whose signed distance is below this [m], > 0 (may
                be ``math.inf``).
            poses: the robot poses to sense from, shape (n, 3), e.g. from
                :meth:`observed_poses`; defaults to the true poses of :attr:`readout`.

        Returns:
            For every robot's offset point p_i, one reading per obstacle in range (owners =
            robot index; a compound obstacle gives its closest part), and the same for the
            centroid p_c = (1/n) Σ p_i without owners.
        """
        sensor_range = check_positive(sensor_range, "sensor_range", infinite_allowed=True, unit="m")
        # The readout's poses and those observed_poses made last are checked and read-only.
        if poses is None:
            source = self._readout.poses
        elif poses is self._readout.poses or poses is self._observed:
            source = poses
        else:
            source = _pose_array(poses, "poses", self._n)
        points = offset_points(source, self._params.offset_length)
        return self._sensor.read(points, sensor_range)

    def observed_poses(
        self, rng: np.random.Generator, position_std: float = 0.0, heading_std: float = 0.0
    ) -> np.ndarray:
        """The robot poses as a localisation system with Gaussian errors would report them.

        Args:
            rng: noise source (``numpy.random.default_rng(seed)``): same seed, same noise.
            position_std: standard deviation of the x and y errors [m]. Paper's lidar
                localisation: about 0.034 m.
            heading_std: standard deviation of the heading error [rad].

        Returns:
            Noisy poses (x, y, θ), shape (n, 3), read-only; the world's true state is
            unchanged.
        """
        noisy = noisy_poses(self._readout.poses, rng, position_std, heading_std)
        noisy.setflags(write=False)
        self._observed = noisy[:]  # a view of a read-only base cannot be made writable again
        return self._observed
