r"""A transport mission: robots, desired shape, goals, obstacles and the world's settings.

A :class:`Scenario` is checked when it is built, whether in Python, from a dict or from a file:
shapes and weights by the tasks (:class:`~hqp_env.control.tasks.FormationTask`,
:class:`~hqp_env.control.tasks.NavigationTask`), obstacles by their own classes, controller
overrides by :class:`~hqp_env.common.params.ControllerParams`, and the geometry by pymunk queries
(:mod:`hqp_env.scenarios.geometry`), so that an impossible mission fails at load rather than
running its whole duration:

- no two start footprints overlap;
- no start footprint meets an obstacle, nor, when the payload starts mounted, the plate the
  world mounts at the start (the desired shape placed at the start formation pose);
- no goal's team footprint meets an obstacle: the payload plate over the desired shape
  placed at the goal pose, and around each of its offset points the disc that holds the
  robot's body at any heading (:func:`~hqp_env.scenarios.geometry.body_reach`, 0.751 m for a
  Husky: the robots turn about their pins, and a goal pose does not fix their headings);
- with obstacles, the sensing range exceeds the team safety distance d_st.

The error says which start or goal, which obstacle, and by how much they overlap [m].

The sensing range defaults to d_st + :data:`SENSOR_MARGIN` (1 m): wide teams get a range that
fits them, and an explicit ``sensor_range`` at most d_st is refused with the smallest valid
value.

Conventions (docs/method.md): SI units, angles in radians; a robot pose (x, y, θ) is that of the
robot centre; goals are formation poses (x, y, ψ), (x, y) the centroid of the offset points and
ψ = θ_c - θ_0, so the desired shape itself has ψ = 0.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from hqp_env.common.params import ControllerParams
from hqp_env.common.unicycle import offset_points
from hqp_env.control.tasks import FormationTask, NavigationTask, wrap_angle
from hqp_env.scenarios.codec import (
    check_keys,
    check_numbers,
    float_array,
    obstacle_from_data,
    obstacle_to_data,
    spec_from_data,
    spec_to_data,
)
from hqp_env.scenarios.geometry import (
    ObstacleMap,
    body_reach,
    footprint,
    overlapping_footprints,
    passing_clearance,
    placed_shape,
    plate_footprint,
)
from hqp_env.scenarios.noise import Noise
from hqp_env.scenarios.thresholds import raised_thresholds
from hqp_env.world.disturbances import Disturbances
from hqp_env.world.obstacles import Box, Circle, Compound, Obstacle, Polygon
from hqp_env.world.payload import PayloadSpec
from hqp_env.world.robots import RobotSpec
from hqp_env.world.specs import check_count, check_positive

__all__ = [
    "FORMING_TIME",
    "NOMINAL_SPEED",
    "NOMINAL_TURN_RATE",
    "SENSOR_MARGIN",
    "Noise",
    "Scenario",
]

FORMING_TIME = 60.0
"""Allowance [s] for forming (S1) and settling in the default duration. *Ours*."""
NOMINAL_SPEED = 0.25
"""Centroid speed [m/s] the default duration assumes. *Ours*."""
NOMINAL_TURN_RATE = 0.15
"""Formation turn rate [rad/s] the default duration assumes. *Ours*."""
SENSOR_MARGIN = 1.0
"""How far [m] beyond the team safety distance d_st the default sensing range reaches. *Ours*.

The team avoidance row, ḋ_o >= -λ_ot (d_o - d_st), lets the centroid approach an obstacle
that has just come into range (d_o = sensor_range) at λ_ot (sensor_range - d_st), i.e.
λ_ot times this margin. With the default gain λ_ot = 1/s and a 1 m margin that is 1 m/s, above
the team's top speed (the Husky's 6 rad/s at the 0.1651 m wheel radius: 0.99 m/s), so an
obstacle coming into range never asks the team to brake at once: its row comes in without a
jump in the command. It is also the margin of :func:`~hqp_env.scenarios.random_scenario`.
With a smaller ``team_avoidance_gain``, set a larger ``sensor_range`` for the same effect.
"""


class _ReadOnlyMapping(Mapping[str, Any]):
    """A read-only copy of a dict (unlike ``MappingProxyType``, it can be pickled)."""

    def __init__(self, data: Mapping[str, Any]) -> None:
        self._data = dict(data)

    def __getitem__(self, key: str) -> Any:
        return self._data[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._data)

    def __len__(self) -> int:
        return len(self._data)

    def __repr__(self) -> str:
        return repr(self._data)


_CONTROLLER_DEFAULTS = {item.name: item.default for item in fields(ControllerParams)}
_CONTROLLER_KEYS = tuple(_CONTROLLER_DEFAULTS)


@dataclass(frozen=True, eq=False)
class Scenario:
    """One mission, validated on construction.

    Attributes:
        robots: initial robot centre poses (x, y, θ) [m, m, rad], shape (n, 3).
        shape: desired offset-point positions q_i in the formation frame [m], shape (n, 2).
        heading_weights: a_i of the heading point, shape (n,), summing to 1, not all 1/n.
        goals: formation poses (x, y, ψ) [m, m, rad] to reach in order, shape (k, 3), k >= 1.
        obstacles: static obstacles, in world coordinates.
        payload: the carried plate.
        noise: localisation noise on what the controller sees.
        disturbances: plant errors the controller does not know about; per-robot sequences
            must have n entries.
        time_limit: mission time limit [s], > 0; ``None`` lets :attr:`duration` derive one.
        controller: :class:`~hqp_env.common.params.ControllerParams` overrides by field name,
            stored as a read-only mapping.
        payload_mounted: start in S2 with the payload already pinned; the start offset points
            must then be in the desired shape (||d - d*|| < ``carry_threshold``).
        sensor_range: obstacle sensing range ρ [m], > 0. ``None`` (the default) derives it
            from the team, d_st + :data:`SENSOR_MARGIN` with d_st the team safety distance of
            :attr:`params` (a team with d_st = 5.04 m gets 6.04 m); after construction
            it is always a number. With obstacles, an explicit value must exceed d_st, or the
            team would sense obstacles only once it is already closer than d_st.
        seed: seed (>= 0) of the localisation noise.
        name: a label for logs and files.

    Arrays are stored as read-only float arrays. Two scenarios are equal when every field is
    (arrays element by element). Robot footprints are ``RobotSpec()`` boxes (Husky,
    0.99 x 0.57 m), centred on the robot centre and aligned with its heading.

    Raises:
        ValueError: naming the field and the fix, for any invalid value (see the module doc).
    """

    robots: np.ndarray
    shape: np.ndarray
    heading_weights: np.ndarray
    goals: np.ndarray
    obstacles: tuple[Obstacle, ...] = ()
    payload: PayloadSpec = field(default_factory=PayloadSpec)
    noise: Noise = field(default_factory=Noise)
    disturbances: Disturbances = field(default_factory=Disturbances)
    time_limit: float | None = None
    controller: Mapping[str, float | None] = field(default_factory=dict)
    payload_mounted: bool = False
    sensor_range: float | None = None
    seed: int = 0
    name: str = "custom"

    def __post_init__(self) -> None:
        self._check_arrays()
        self._check_settings()
        self._check_geometry()
        self._check_sensor_range()

    def _set(self, name: str, value: object) -> None:
        object.__setattr__(self, name, value)

    def _check_arrays(self) -> None:
        specs = (
            ("robots", "(n, 3), rows [x, y, theta] of the robot centres", 2, 3),
            ("shape", "(n, 2), rows [x, y] of the desired offset points", 2, 2),
            ("heading_weights", "(n,), one weight per robot", 1, None),
            ("goals", "(k, 3), rows [x, y, psi]; write one goal as [[x, y, psi]]", 2, 3),
        )
        for name, words, dims, columns in specs:
            array = float_array(getattr(self, name), name, words, dims)
            if array.shape[0] == 0 or (columns is not None and array.shape[1] != columns):
                raise ValueError(f"{name} must have shape {words}, got shape {array.shape}")
            array.setflags(write=False)
            self._set(name, array)
        n = self.robots.shape[0]
        for name in ("shape", "heading_weights"):
            count = getattr(self, name).shape[0]
            if count != n:
                raise ValueError(
                    f"{name} has {count} entries but robots has {n} rows; give one {name} "
                    "entry per robot, in the same order"
                )
        try:
            FormationTask(self.shape)
        except ValueError as error:
            raise ValueError(f"shape: {error}") from error
        try:
            NavigationTask(self.heading_weights, self.shape)
        except ValueError as error:
            raise ValueError(f"heading_weights: {error}") from error

    def _check_settings(self) -> None:
        obstacles = self.obstacles
        if not isinstance(obstacles, (list, tuple)):
            raise ValueError(f"obstacles must be a tuple of obstacles, got {obstacles!r}")
        for index, obstacle in enumerate(obstacles):
            if not isinstance(obstacle, (Circle, Box, Polygon, Compound)):
                raise ValueError(
                    f"obstacles[{index}] must be a Circle, Box, Polygon or Compound "
                    f"(hqp_env.world.obstacles), got {type(obstacle).__name__}"
                )
        self._set("obstacles", tuple(obstacles))
        for name, kind in (
            ("payload", PayloadSpec),
            ("noise", Noise),
            ("disturbances", Disturbances),
        ):
            if not isinstance(getattr(self, name), kind):
                raise ValueError(f"{name} must be a {kind.__name__}, got {getattr(self, name)!r}")
        try:
            self.disturbances.for_robots(self.n)
        except ValueError as error:
            raise ValueError(f"disturbances: {error}") from error
        if self.time_limit is not None:
            self._set(
                "time_limit",
                check_positive(self.time_limit, "time_limit", unit="s", hint="null derives one"),
            )
        if self.sensor_range is not None:
            hint = "the obstacle sensing range; null derives one from the team"
            self._set(
                "sensor_range",
                check_positive(self.sensor_range, "sensor_range", unit="m", hint=hint),
            )
        if not isinstance(self.payload_mounted, (bool, np.bool_)):
            raise ValueError(f"payload_mounted must be true or false, got {self.payload_mounted!r}")
        self._set("payload_mounted", bool(self.payload_mounted))
        self._set("seed", check_count(self.seed, "seed", low=0))
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"name must be a non-empty string, got {self.name!r}")
        self._set("controller", _controller_overrides(self.controller))

    def _check_geometry(self) -> None:
        robot = RobotSpec()
        overlaps = overlapping_footprints(self.robots, robot)
        if overlaps:
            i, j = overlaps[0]
            raise ValueError(
                f"robots {i} and {j} overlap: their {robot.length} x {robot.width} m footprints "
                f"at {self.robots[i].tolist()} and {self.robots[j].tolist()} intersect or "
                "touch; move them apart"
            )
        obstacles = ObstacleMap(self.obstacles)
        for index, pose in enumerate(self.robots):
            for hit, depth in obstacles.overlaps(footprint(pose, robot)).items():
                raise ValueError(
                    f"robot {index}'s footprint at {pose.tolist()} meets obstacles[{hit}] "
                    f"{self.obstacles[hit]} at the start: they overlap by {_depth(depth)}; "
                    "move the robot or the obstacle"
                )
        if self.payload_mounted:
            self._check_mounted_start(obstacles)
        for number, goal in enumerate(self.goals):
            self._check_goal(number, goal, obstacles, robot)

    def _check_mounted_start(self, obstacles: ObstacleMap) -> None:
        """The start offset points are in the shape, and the plate mounted there is clear."""
        _, distance_errors = FormationTask(self.shape).evaluate(self._start_points())
        error = float(np.linalg.norm(distance_errors))
        threshold = self.params.carry_threshold
        if error >= threshold:
            raise ValueError(
                f"payload_mounted is true but the start offset points are not in the desired "
                f"shape (||d - d*|| = {error:.3g} m, carry_threshold {threshold} m); place "
                "the robots in the shape or set payload_mounted to false to form first"
            )
        start = NavigationTask(self.heading_weights, self.shape).formation_pose(
            self._start_points()
        )
        plate = self._plate(start)
        for hit, depth in obstacles.overlaps(plate).items():
            raise ValueError(
                f"the payload plate mounted at the start ({_plate_words(plate)}, over the "
                f"desired shape at the start formation pose {start.round(3).tolist()}) meets "
                f"obstacles[{hit}] {self.obstacles[hit]}: they overlap by {_depth(depth)}; move "
                "the robots or the obstacle, or set payload_mounted to false to form first"
            )

    def _plate(self, pose: np.ndarray) -> Box:
        """The plate the simulation mounts with the formation at pose (x, y, ψ)."""
        holes = placed_shape(self.shape, pose)
        return plate_footprint(holes, float(pose[2]), self.params.offset_length, self.payload)

    def _check_goal(
        self, number: int, goal: np.ndarray, obstacles: ObstacleMap, robot: RobotSpec
    ) -> None:
        """No obstacle meets the team's footprint at the goal pose (plate and robot discs)."""
        reach = body_reach(robot, self.params.offset_length)
        plate = self._plate(goal)
        parts = [("the payload plate", obstacles.overlaps(plate))]
        for index, point in enumerate(placed_shape(self.shape, goal)):
            parts.append((f"robot {index}'s body", obstacles.disc_overlaps(point, reach)))
        hits = sorted({hit for _, depths in parts for hit in depths})
        if not hits:
            return
        hit = hits[0]
        depths = ", ".join(
            f"{label} {_depth(found[hit])}" for label, found in parts if hit in found
        )
        raise ValueError(
            f"goals[{number}] {goal.tolist()} puts the team's footprint inside obstacles[{hit}] "
            f"{self.obstacles[hit]}; overlap depths: {depths}. Move the goal or the obstacle "
            f"(at a goal the footprint is the payload plate, {_plate_words(plate)}, and the "
            f"{reach:.3f} m reach of each robot's body around its offset point, whatever its "
            "heading)"
        )

    def _check_sensor_range(self) -> None:
        """Derive the sensing range, or check that an explicit one exceeds d_st."""
        team_safety = self.params.team_safety_distance
        assert team_safety is not None  # params derives it
        derived = self.sensor_range is None
        self._set("_derived_sensor_range", derived)
        if derived:
            self._set("sensor_range", team_safety + SENSOR_MARGIN)
            return
        if self.obstacles and self.sensor_range <= team_safety:
            smallest = math.floor(team_safety * 1000.0) / 1000.0 + 0.001
            while round(smallest, 3) <= team_safety:  # float rounding
                smallest += 0.001
            raise ValueError(
                f"sensor_range ({self.sensor_range} m) must exceed the team safety distance "
                f"({team_safety:.6g} m, the closest the centroid may come to an obstacle): "
                "obstacles would be sensed only once the team is already too close to them. "
                f"The smallest valid value, to the millimetre, is {round(smallest, 3)} m; omit "
                "sensor_range (or give null) for the team's default, the safety distance + "
                f"{SENSOR_MARGIN} m = {team_safety + SENSOR_MARGIN:.6g} m"
            )

    @property
    def n(self) -> int:
        """Number of robots."""
        return int(self.robots.shape[0])

    @property
    def params(self) -> ControllerParams:
        """``ControllerParams(**controller)``, with what the scenario implies where unset.

        - Unless ``controller`` sets ``team_safety_distance``, it is the passing clearance of
          :func:`~hqp_env.scenarios.geometry.passing_clearance`, which keeps the payload plate
          clear as well as the offset points (the controller alone, not knowing the plate,
          would take R + d_si).
        - With localisation noise, unless ``controller`` sets ``carry_threshold`` or
          ``reform_threshold``, they are those of
          :func:`~hqp_env.scenarios.thresholds.noise_thresholds` (at least the defaults):
          the paper's 0.02 m would never be seen under noise, and the team would never
          leave S1.
        """
        params = ControllerParams(**self.controller)
        implied: dict[str, float] = {}
        if params.team_safety_distance is None:
            implied["team_safety_distance"] = passing_clearance(
                self.shape, self.payload.margin, params.individual_safety_distance
            )
        noisy = self.noise.position_std > 0 or self.noise.heading_std > 0
        thresholds = {"carry_threshold", "reform_threshold"}
        if noisy and not thresholds & self.controller.keys():
            implied.update(raised_thresholds(params, self.n, self.noise, params.offset_length))
        return dataclasses.replace(params, **implied) if implied else params

    def _start_points(self) -> np.ndarray:
        """Offset points of the start robot poses [m], shape (n, 2)."""
        return offset_points(self.robots, self.params.offset_length)

    @property
    def duration(self) -> float:
        """The time limit [s], or, without one, a default long enough for the path.

        The default (*ours*) is ``FORMING_TIME`` (60 s) plus the summed centroid path length
        (start centroid, goal 1, goal 2, ...) at ``NOMINAL_SPEED`` (0.25 m/s) plus the summed
        |heading changes| (wrapped to (-π, π]) at ``NOMINAL_TURN_RATE`` (0.15 rad/s).
        """
        if self.time_limit is not None:
            return self.time_limit
        navigation = NavigationTask(self.heading_weights, self.shape)
        start = navigation.formation_pose(self._start_points())
        steps = np.diff(np.vstack((start, self.goals)), axis=0)
        length = float(np.hypot(steps[:, 0], steps[:, 1]).sum())
        turn = float(np.abs(wrap_angle(steps[:, 2])).sum())
        return FORMING_TIME + length / NOMINAL_SPEED + turn / NOMINAL_TURN_RATE

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Scenario):
            return NotImplemented
        for item in fields(self):
            mine, theirs = getattr(self, item.name), getattr(other, item.name)
            if isinstance(mine, np.ndarray):
                if not np.array_equal(mine, theirs):
                    return False
            elif mine != theirs:
                return False
        return True

    def to_dict(self) -> dict[str, Any]:
        """The file form: plain lists, floats, ints, bools and strings (see the package doc).

        A sensing range derived from the team is written as null (derived again on loading).
        """
        return {
            "robots": self.robots.tolist(),
            "shape": self.shape.tolist(),
            "heading_weights": self.heading_weights.tolist(),
            "goals": self.goals.tolist(),
            "obstacles": [obstacle_to_data(obstacle) for obstacle in self.obstacles],
            "payload": spec_to_data(self.payload),
            "noise": spec_to_data(self.noise),
            "disturbances": spec_to_data(self.disturbances),
            "time_limit": self.time_limit,
            "controller": dict(self.controller),
            "payload_mounted": self.payload_mounted,
            "sensor_range": None if self._derived_sensor_range else self.sensor_range,
            "seed": self.seed,
            "name": self.name,
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], name: str = "custom") -> Scenario:
        """A scenario from its file form, validated.

        Args:
            data: the mapping read from a file. Required keys: robots, shape, heading_weights,
                goals; an optional key that is missing or null takes its default.
            name: the name to use when ``data`` has none.

        Raises:
            ValueError: naming the key and the fix, for unknown or missing keys and bad values.
        """
        keys = [item.name for item in fields(cls)]
        data = check_keys(data, "the scenario", keys, keys[:4])
        for key in keys[:4]:
            if data[key] is None:
                raise ValueError(f"{key} is empty (null); it is required, give its values")
        given = {key: value for key, value in data.items() if value is not None}
        obstacles = given.get("obstacles", [])
        if not isinstance(obstacles, (list, tuple)):
            raise ValueError(
                f"obstacles must be a list of {{kind: parameters}} items, got {obstacles!r}"
            )
        given["obstacles"] = tuple(
            obstacle_from_data(item, f"obstacles[{index}]") for index, item in enumerate(obstacles)
        )
        for key, kind in (
            ("payload", PayloadSpec),
            ("noise", Noise),
            ("disturbances", Disturbances),
        ):
            if key in given:
                given[key] = spec_from_data(kind, given[key], key)
        given.setdefault("name", name)
        return cls(**given)

    def with_changes(self, **changes: Any) -> Scenario:
        """A copy with some fields replaced, validated again (e.g. ``noise=Noise(0.034)``).

        A sensing range derived from the team is derived again for the copy (a new shape or
        safety distance gives a new range) unless ``sensor_range`` is among the changes.
        """
        names = [item.name for item in fields(self)]
        for key in changes:
            if key not in names:
                raise ValueError(f"unknown Scenario field {key!r}; fields: {', '.join(names)}")
        if self._derived_sensor_range:
            changes.setdefault("sensor_range", None)
        return dataclasses.replace(self, **changes)


def _depth(depth: float) -> str:
    """An overlap depth [m] in words."""
    return f"{depth:.3f} m" if depth >= 5e-4 else f"{depth:.3f} m (they touch)"


def _plate_words(plate: Box) -> str:
    """The plate's size and pose in words."""
    length, width = plate.size
    x, y = plate.center
    return f"{length:.3f} x {width:.3f} m at [{x:.3f}, {y:.3f}], yaw {plate.angle:.3f} rad"


def _controller_overrides(overrides: object) -> _ReadOnlyMapping:
    """Checked ControllerParams overrides: known names, numbers (or None where allowed)."""
    check_keys(overrides, "controller", _CONTROLLER_KEYS)
    assert isinstance(overrides, Mapping)
    values: dict[str, float | None] = {}
    for key, value in overrides.items():
        if value is None and _CONTROLLER_DEFAULTS[key] is None:
            values[key] = None
            continue
        check_numbers(value, f"controller.{key}")
        if np.ndim(value) != 0:
            raise ValueError(f"controller.{key} must be a single number, got {value!r}")
        values[key] = float(value)
    try:
        ControllerParams(**values)
    except (TypeError, ValueError) as error:
        raise ValueError(f"controller: {error}") from error
    return _ReadOnlyMapping(values)
