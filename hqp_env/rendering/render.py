"""Top-view pictures of a transport simulation with pygame: RGB arrays and a ``human`` window.

Each frame shows, over a floor grid, the obstacles (circles, rotated boxes, convex polygons,
compounds), the goals still to reach (the desired offset points placed at the goal and an
arrow along the team's heading there; the current target in blue, later goals pale), the
trails of the offset points, the robot bodies (the footprints of
:class:`~hqp_env.world.RobotSpec`, one colour per robot, a white heading mark at the front),
the payload plate (translucent, its real outline from the physics world) and its pins once
mounted, the formation edges between the offset points coloured by their inter-distance error
|d_ij - d*_ij| (green at 0, yellow at half the limit, red at or above it; the legend gives the
limit), and a status strip: the stage (S1 forming / S2 carrying), the time, the target, the
true formation error ||d - d*|| over every pair of robots, the heading error to the target and
the largest pin force.

The view fits the scenario's start footprints, goals and obstacles with a margin, with the
same scale [px/m] on both axes and the world's y axis pointing up. A simulation of another
scenario (a new episode of a random scenario) refits the view and clears the trails.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from hqp_env.common.unicycle import offset_points
from hqp_env.control.controller import Stage
from hqp_env.rendering.canvas import Canvas
from hqp_env.rendering.palette import (
    FLOOR,
    GOAL,
    GRID,
    INK,
    PLATE,
    PLATE_EDGE,
    REMAINING_GOAL,
    STAGE_COLORS,
    error_colors,
    lighter,
)
from hqp_env.rendering.panel import Panel, Segment
from hqp_env.rendering.scene import (
    draw_arrow,
    draw_dots,
    draw_edges,
    draw_grid,
    draw_obstacles,
    draw_polygon,
    draw_robots,
    pixel_ints,
)
from hqp_env.rendering.trails import Trails
from hqp_env.rendering.viewport import Viewport, scenario_bounds
from hqp_env.rendering.window import Window
from hqp_env.scenarios import Scenario
from hqp_env.scenarios.geometry import placed_shape
from hqp_env.sim.simulation import Target, TransportSimulation
from hqp_env.world import RobotSpec, World
from hqp_env.world.layers import Layer
from hqp_env.world.specs import check_count

__all__ = ["MIN_HEIGHT", "MIN_WIDTH", "TransportRenderer"]

MIN_WIDTH = 320
"""Smallest frame width [px]: the status strip needs it."""
MIN_HEIGHT = 240
"""Smallest frame height [px]."""

#: Floor grid spacings [m] to choose from: the smallest at least _GRID_PIXELS apart.
_GRID_STEPS = (0.25, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0)
_GRID_PIXELS = 24
#: Sizes in the world [m], so that they scale with the view (each at least 2 px).
_EDGE_WIDTH = 0.05
_POINT_RADIUS = 0.06
_GOAL_POINT_RADIUS = 0.07


class TransportRenderer:
    """Draws a :class:`~hqp_env.sim.simulation.TransportSimulation` on an offscreen surface.

    pygame's font module is initialised on construction and the display only by
    :meth:`show`; with ``SDL_VIDEODRIVER=dummy`` everything runs without a screen.

    Args:
        scenario: the mission whose start, goals and obstacles the view fits.
        width: frame width [px], an integer >= ``MIN_WIDTH``.
        height: frame height [px], an integer >= ``MIN_HEIGHT``.
        robot: the robot bodies' dimensions; ``RobotSpec()`` by default, which is what
            :class:`~hqp_env.sim.simulation.TransportSimulation` builds.
        error_limit: the inter-distance error [m] drawn full red, > 0; by default the
            scenario's ``reform_threshold`` (0.1 m: the S2 to S1 switch-back).
        margin: free border [m] around the fitted region, >= 0.
        trail_length: most points kept in each offset point's trail, an integer >= 2.

    Raises:
        ValueError: naming the argument, for a bad size, limit, margin or trail length.
    """

    def __init__(
        self,
        scenario: Scenario,
        width: int = 640,
        height: int = 480,
        *,
        robot: RobotSpec | None = None,
        error_limit: float | None = None,
        margin: float = 0.5,
        trail_length: int = 2000,
    ) -> None:
        self.width = check_count(width, "width", MIN_WIDTH, unit="pixels")
        self.height = check_count(height, "height", MIN_HEIGHT, unit="pixels")
        if error_limit is not None and not (_finite_real(error_limit) and error_limit > 0):
            raise ValueError(
                f"error_limit must be a finite number of metres > 0 (the edge error drawn red), "
                f"got {error_limit!r}"
            )
        if not (_finite_real(margin) and margin >= 0):
            raise ValueError(f"margin must be a finite number of metres >= 0, got {margin!r}")
        trail_length = check_count(trail_length, "trail_length", 2, unit="points")
        self.robot = robot if robot is not None else RobotSpec()
        self._error_limit = error_limit
        self._margin = float(margin)
        self._panel = Panel(self.width, max(14, round(self.height / 22)))
        self._canvas = Canvas(self.width, self.height)
        self._surface = self._canvas.surface
        self._background = self._surface.copy()
        self._trails = Trails(trail_length)
        self._window = Window("hqp-env transport")
        self._fit(scenario)

    @property
    def viewport(self) -> Viewport:
        """The current projection of world metres onto the frame's pixels."""
        return self._viewport

    @property
    def error_limit(self) -> float:
        """The inter-distance error [m] drawn full red."""
        return self._limit

    def _fit(self, scenario: Scenario) -> None:
        """Fit the view to a scenario and draw the static layer: floor, grid, obstacles."""
        self._scenario = scenario
        self._limit = (
            self._error_limit if self._error_limit is not None else scenario.params.reform_threshold
        )
        top = self._panel.height
        self._area = (0, top, self.width, self.height - top)
        self._viewport = Viewport.fit(
            scenario_bounds(scenario, self.robot), self._area, self._margin
        )
        step = next(
            (s for s in _GRID_STEPS if s * self._viewport.scale >= _GRID_PIXELS), _GRID_STEPS[-1]
        )
        background = self._background
        background.fill(FLOOR)
        background.set_clip(self._area)
        draw_grid(background, self._viewport, self._area, step, GRID)
        draw_obstacles(background, self._viewport, scenario.obstacles)
        background.set_clip(None)
        self._panel.draw_legend(background, self._limit, step)
        self._trails.clear()

    def draw(self, simulation: TransportSimulation) -> np.ndarray:
        """Draw the simulation's current state and add it to the trails.

        Args:
            simulation: the simulation to show (a new scenario refits the view).

        Returns:
            The frame, shape (height, width, 3), uint8 RGB (a new array every call).
        """
        if simulation.scenario is not self._scenario:
            self._fit(simulation.scenario)
        world, viewport, surface = simulation.world, self._viewport, self._surface
        readout = world.readout
        points = offset_points(readout.poses, simulation.params.offset_length)
        self._trails.add(pixel_ints(viewport.to_pixels(points)))
        edge_errors = simulation.formation.error(points)
        target = simulation.target

        surface.blit(self._background, (0, 0))
        surface.set_clip(self._area)
        self._draw_goals(simulation, target)
        self._trails.draw(surface)
        draw_robots(surface, viewport, readout.poses, self.robot)
        if world.payload_mounted:
            plate = pixel_ints(viewport.to_pixels(_plate_corners(world)))
            draw_polygon(surface, plate, PLATE, PLATE_EDGE)
        edge_width = _world_pixels(_EDGE_WIDTH, viewport)
        colors = error_colors(edge_errors, self._limit)
        draw_edges(surface, viewport, points, simulation.formation.edges, colors, edge_width)
        point_radius = _world_pixels(_POINT_RADIUS, viewport)
        if world.payload_mounted:
            draw_dots(surface, viewport, points, point_radius + 1, PLATE_EDGE)
        else:
            draw_dots(surface, viewport, points, point_radius, INK)
        surface.set_clip(None)
        self._panel.draw_status(surface, self._status(simulation, points, edge_errors, target))
        return self._canvas.array()

    def _draw_goals(self, simulation: TransportSimulation, target: Target | None) -> None:
        """The goals not yet reached, pale, then the current target in the goal colour."""
        reached = ~np.isnan(simulation.goal_times)
        current = target.goal_index if target is not None and target.is_goal else None
        for index, goal in enumerate(simulation.goals):
            if not reached[index] and index != current:
                self._draw_pose(simulation, goal, REMAINING_GOAL)
        if target is not None:
            self._draw_pose(simulation, target.pose, GOAL)

    def _draw_pose(self, simulation: TransportSimulation, pose: np.ndarray, color: tuple) -> None:
        """The desired offset points placed at a formation pose and the heading arrow there."""
        viewport, surface = self._viewport, self._surface
        radius = _world_pixels(_GOAL_POINT_RADIUS, viewport)
        placed = placed_shape(simulation.formation.shape, pose)
        draw_dots(surface, viewport, placed, radius, lighter(color, 0.75), color)
        heading = float(pose[2]) + simulation.navigation.reference_heading
        length = max(0.5, 0.6 * simulation.formation.radius)
        width = _world_pixels(_EDGE_WIDTH, viewport)
        draw_arrow(surface, viewport, pose[:2], heading, length, color, width)

    def _status(
        self,
        simulation: TransportSimulation,
        points: np.ndarray,
        edge_errors: np.ndarray,
        target: Target | None,
    ) -> list[list[Segment]]:
        """The two status lines: stage, time and target; formation, heading and pin figures."""
        world = simulation.world
        # A controller without a stage attribute (the simulation needs only step and reset):
        # the stage that the payload shows.
        stage = getattr(simulation.controller, "stage", None)
        if not isinstance(stage, Stage):
            stage = Stage.CARRYING if world.payload_mounted else Stage.FORMING
        name = "forming" if stage is Stage.FORMING else "carrying"
        pose = target.pose if target is not None else simulation.goals[-1]
        error = simulation.navigation.error(points, pose)
        goals = simulation.goals.shape[0]
        if target is None:
            where = "every goal reached"
        else:
            kind = "goal" if target.is_goal else "waypoint to goal"
            where = f"{kind} {target.goal_index + 1}/{goals}, {math.hypot(*error[:2]):.2f} m away"
        figures = (
            f"||d - d*|| = {np.linalg.norm(edge_errors):.3f} m    "
            f"heading error {math.degrees(error[2]):+.1f}°"
        )
        forces = world.readout.pin_forces
        if forces is not None:
            figures += f"    max pin force {forces.max():.0f} N"
        return [
            [
                (f"{stage.value} {name}", STAGE_COLORS[stage.value]),
                (f"   t = {world.readout.time:.2f} s   {where}", INK),
            ],
            [(figures, INK)],
        ]

    def show(self, frame: np.ndarray, fps: float) -> None:
        """Show a frame in the window (opened on first use) and keep to ``fps`` frames/s.

        Args:
            frame: a frame from :meth:`draw`, shape (height, width, 3), uint8.
            fps: frames per second, > 0: the call returns 1 / fps after the previous one.
        """
        self._window.show(frame, fps)

    def reset(self) -> None:
        """Clear the trails (at the start of an episode)."""
        self._trails.clear()

    def close(self) -> None:
        """Close the window if one is open; safe to call twice."""
        self._window.close()


def _plate_corners(world: World) -> np.ndarray:
    """World corners [m] of the mounted payload plate's shape, shape (4, 2)."""
    plate = next(shape for shape in world.space.shapes if shape.collision_type == Layer.PAYLOAD)
    return np.array([tuple(plate.body.local_to_world(v)) for v in plate.get_vertices()])


def _world_pixels(length: float, viewport: Viewport) -> int:
    """A world length [m] in whole pixels, at least 2."""
    return max(2, round(length * viewport.scale))


def _finite_real(value: object) -> bool:
    return not isinstance(value, bool) and isinstance(value, numbers.Real) and math.isfinite(value)
