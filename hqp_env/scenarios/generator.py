r"""Random scenarios that a reactive controller can complete.

:func:`random_scenario` draws, from ``numpy.random.default_rng(seed)``:

1. the shape: a regular n-gon of circumradius R, every vertex jittered by up to 15 % of the
   vertex spacing in angle and 10 % in radius, then centred; drawn again until no two points
   are closer than the spacing that keeps the robots' footprints apart (see below);
2. heading weights 1/2 on two adjacent robots;
3. the start: formation pose (x, y) uniform in [-0.5, 0.5]² m, ψ uniform in [-π, π); every
   offset point moved by up to ``perturbation`` in a random direction, every robot heading
   the formation's heading θ_c plus up to ±0.2 rad; the payload is not mounted (S1 first);
4. one goal at a distance uniform in ``goal_distance`` from the start centroid, in a uniform
   direction, with ψ uniform in [-π, π);
5. obstacles, circles or rotated boxes with equal odds, beside the straight path start
   centroid -> goal: each one's nearest point is 0 to 1.5 m outside a corridor of half width
   h = c + margin / 2, on a random side, where c = max(R + 0.8 m, √2 (R + payload margin))
   is the clearance the team and its plate need
   (:func:`~hqp_env.scenarios.geometry.passing_clearance`); a draw that comes closer than h to
   the path (pymunk segment query) is drawn again.

The corridor keeps the start footprints and the goal's team footprint (the plate, and the
robots at any heading) clear of the obstacles, and the resulting
:class:`~hqp_env.scenarios.Scenario` validates them again. The sensing range is
``SENSOR_RANGE``, or c + ``SENSOR_MARGIN`` where that is larger, so that the team senses an
obstacle before its safety distance c is reached.
"""

from __future__ import annotations

import math

import numpy as np

from hqp_env.common.params import ControllerParams
from hqp_env.common.unicycle import offset_points
from hqp_env.control.tasks import NavigationTask
from hqp_env.scenarios.geometry import ObstacleMap, passing_clearance, placed_shape
from hqp_env.scenarios.scenario import SENSOR_MARGIN, Scenario
from hqp_env.world.obstacles import Box, Circle, Obstacle
from hqp_env.world.payload import PayloadSpec
from hqp_env.world.robots import RobotSpec
from hqp_env.world.specs import check_count, check_positive

__all__ = ["random_scenario"]

_HEADING_JITTER = 0.2  # [rad], largest deviation of a start heading from the formation's
_ATTEMPTS = 1000
#: Sensing range [m] (*ours*): 3 m, or the passing clearance plus SENSOR_MARGIN (1 m, the
#: margin of a Scenario's default range) for large teams, so obstacles are sensed before the
#: team safety distance is reached. Set explicitly: for teams whose clearance is under 2 m, it
#: is larger than the default.
SENSOR_RANGE = 3.0


def _interval(value: tuple[float, float], name: str) -> tuple[float, float]:
    try:
        low, high = (float(bound) for bound in value)
    except (TypeError, ValueError) as error:
        raise ValueError(f"{name} must be a pair (low, high) of numbers, got {value!r}") from error
    if not (math.isfinite(high) and 0 < low <= high):
        raise ValueError(f"{name} must satisfy 0 < low <= high (finite), got {value!r}")
    return low, high


def random_scenario(
    seed: int,
    n_robots: int | None = None,
    n_obstacles: int | None = None,
    *,
    team_radius: tuple[float, float] = (1.0, 2.0),
    goal_distance: tuple[float, float] = (6.0, 15.0),
    perturbation: float = 0.15,
    corridor_margin: float = 0.5,
) -> Scenario:
    """A random valid scenario; the same arguments always give the same scenario.

    Args:
        seed: seed (>= 0) of the draw; also the scenario's noise seed. Named ``random-<seed>``.
        n_robots: robot count, >= 3. Default: uniform in 3..6.
        n_obstacles: obstacle count, >= 0. Default: uniform in 1..4.
        team_radius: range (low, high) of the shape's circumradius R [m]. Raised, for many
            robots, to the smallest R that keeps neighbouring robots apart.
        goal_distance: range (low, high) of the goal's distance from the start centroid [m].
        perturbation: largest displacement of a start offset point from the shape [m], >= 0.
        corridor_margin: the straight path keeps a free corridor of width
            2 * max(R + 0.8 m, √2 (R + 0.3 m)) + ``corridor_margin`` [m], >= 0: room for the
            robots (0.8 m around each offset point) and for the payload plate.

    Raises:
        ValueError: for arguments out of range.
    """
    seed = check_count(seed, "seed", 0)
    rng = np.random.default_rng(seed)
    n = check_count(int(rng.integers(3, 7)) if n_robots is None else n_robots, "n_robots", 3)
    count = int(rng.integers(1, 5)) if n_obstacles is None else n_obstacles
    count = check_count(count, "n_obstacles", 0)
    radius_range = _interval(team_radius, "team_radius")
    distance_range = _interval(goal_distance, "goal_distance")
    for name, value in (("perturbation", perturbation), ("corridor_margin", corridor_margin)):
        check_positive(value, name, zero_allowed=True, unit="m")

    params = ControllerParams()
    shape = _shape(rng, n, radius_range, _spacing(params, perturbation))
    weights = np.zeros(n)
    first = int(rng.integers(n))
    weights[[first, (first + 1) % n]] = 0.5
    robots = _start(rng, shape, weights, params.offset_length, perturbation)
    start = offset_points(robots, params.offset_length).mean(axis=0)
    distance = rng.uniform(*distance_range)
    direction = rng.uniform(-math.pi, math.pi)
    goal = np.array(
        [
            start[0] + distance * math.cos(direction),
            start[1] + distance * math.sin(direction),
            rng.uniform(-math.pi, math.pi),
        ]
    )
    clearance = passing_clearance(shape, PayloadSpec().margin, params.individual_safety_distance)
    half_width = clearance + 0.5 * corridor_margin
    obstacles: list[Obstacle] = []
    for _ in range(count):
        obstacles.append(_obstacle_beside(rng, start, goal[:2], half_width))
    return Scenario(
        robots=robots,
        shape=shape,
        heading_weights=weights,
        goals=goal[None, :],
        obstacles=tuple(obstacles),
        sensor_range=max(SENSOR_RANGE, clearance + SENSOR_MARGIN),
        seed=seed,
        name=f"random-{seed}",
    )


def _spacing(params: ControllerParams, perturbation: float) -> float:
    """Shape-point spacing [m] that keeps two footprints apart whatever their headings.

    A footprint lies within its circumradius ρ of the robot centre; two centres differ from
    their offset points' difference by at most 2 perturbation + 2 l sin(jitter).
    """
    robot = RobotSpec()
    circumradius = 0.5 * math.hypot(robot.length, robot.width)
    heading_shift = 2.0 * params.offset_length * math.sin(_HEADING_JITTER)
    return 2.0 * circumradius + 2.0 * perturbation + heading_shift + 0.05


def _shape(
    rng: np.random.Generator, n: int, radius_range: tuple[float, float], spacing: float
) -> np.ndarray:
    """A jittered regular n-gon, centred, with all points at least ``spacing`` apart."""
    step = 2.0 * math.pi / n
    smallest = spacing / (2.0 * math.sin(math.pi / n)) / 0.8  # room left for the jitter
    low, high = max(radius_range[0], smallest), max(radius_range[1], smallest)
    for _ in range(_ATTEMPTS):
        radius = rng.uniform(low, high) * rng.uniform(0.9, 1.1, n)
        angle = step * np.arange(n) + rng.uniform(-0.15, 0.15, n) * step
        points = radius[:, None] * np.column_stack((np.cos(angle), np.sin(angle)))
        points -= points.mean(axis=0)
        gaps = np.linalg.norm(points[:, None] - points[None, :], axis=2)
        if gaps[np.triu_indices(n, 1)].min() >= spacing:
            return points
    raise AssertionError("no shape drawn with the required spacing")  # pragma: no cover


def _start(
    rng: np.random.Generator,
    shape: np.ndarray,
    weights: np.ndarray,
    offset_length: float,
    perturbation: float,
) -> np.ndarray:
    """Robot centre poses near the shape placed at a random pose near the origin."""
    n = shape.shape[0]
    pose = (*rng.uniform(-0.5, 0.5, 2), rng.uniform(-math.pi, math.pi))
    moved = rng.uniform(0.0, perturbation, n)
    towards = rng.uniform(-math.pi, math.pi, n)
    points = placed_shape(shape, pose) + moved[:, None] * np.column_stack(
        (np.cos(towards), np.sin(towards))
    )
    heading = NavigationTask(weights, shape).reference_heading + pose[2]
    theta = heading + rng.uniform(-_HEADING_JITTER, _HEADING_JITTER, n)
    centres = points - offset_length * np.column_stack((np.cos(theta), np.sin(theta)))
    return np.column_stack((centres, theta))


def _obstacle_beside(
    rng: np.random.Generator, start: np.ndarray, goal: np.ndarray, half_width: float
) -> Obstacle:
    """A circle or box 0 to 1.5 m outside the corridor of ``half_width`` around start-goal."""
    path = goal - start
    normal = np.array([-path[1], path[0]]) / np.linalg.norm(path)
    for _ in range(_ATTEMPTS):
        along = start + rng.uniform(0.1, 0.9) * path
        side = 1.0 if rng.uniform() < 0.5 else -1.0
        outside = rng.uniform(0.0, 1.5)
        obstacle: Obstacle
        if rng.uniform() < 0.5:
            radius = rng.uniform(0.2, 0.7)
            centre = along + side * (half_width + outside + radius) * normal
            obstacle = Circle(tuple(centre), radius)
        else:
            size = rng.uniform(0.3, 1.2, 2)
            reach = 0.5 * float(np.hypot(*size))
            centre = along + side * (half_width + outside + reach) * normal
            obstacle = Box(tuple(centre), tuple(size), rng.uniform(-math.pi, math.pi))
        if not ObstacleMap([obstacle]).near_segment(start, goal, half_width):
            return obstacle
    raise AssertionError("no obstacle placed beside the corridor")  # pragma: no cover
