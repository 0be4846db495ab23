"""Layer 3: scenarios, the robots, desired shape, goals, obstacles and settings of a mission.

May import: :mod:`hqp_env.common`, :mod:`hqp_env.control` and :mod:`hqp_env.world`.

Build a :class:`Scenario` in Python, load one from a file (:func:`load_scenario`), take a
built-in (:func:`builtin_scenario`: ``sim1``, ``sim2``, ``experiment``, ``u_trap``) or draw a
random one (:func:`random_scenario`); :func:`resolve_scenario` accepts any of these forms.
Every scenario is validated when it is built, and bad input raises ValueError naming the key
and the fix; so does an impossible mission: a start or a goal whose team footprint (robot
bodies, payload plate) overlaps an obstacle, or a sensing range too short for the team.

File format (YAML for .yaml/.yml, JSON for .json), SI units, angles in radians::

    robots: [[x, y, theta], ...]        # robot centre poses, (n, 3)
    shape: [[x, y], ...]                # desired offset points in the formation frame, (n, 2)
    heading_weights: [a_1, ..., a_n]    # sum 1, not all 1/n
    goals: [[x, y, psi], ...]           # formation poses to reach in order, k >= 1
    obstacles:
      - {circle: {center: [x, y], radius: r}}
      - {box: {center: [x, y], size: [length, width], angle: a}}   # angle optional, 0
      - {polygon: {vertices: [[x, y], ...]}}                        # convex
      - {compound: [{box: ...}, {polygon: ...}, ...]}               # convex parts
      - {u_shape: {center: [x, y], width: w, depth: d, thickness: t, angle: a}}
    payload: {mass: 20.0, margin: 0.3, contact_friction: 0.5}      # any PayloadSpec fields
    noise: {position_std: 0.034, heading_std: 0.0}
    disturbances: {actuator_lag: 0.1, wheel_radius_ratio: 1.02, traction_scale: 0.8}
    time_limit: 200.0                   # null: derived from the path (Scenario.duration)
    controller: {position_gain: 0.5}    # any ControllerParams fields
    payload_mounted: false
    sensor_range: null                  # null: team safety distance + 1 m (Scenario)
    seed: 0
    name: experiment

robots, shape, heading_weights and goals are required; an optional key that is missing or
null takes its default. Disturbances are numbers or per-robot lists. A U-shape is saved as the
compound of its three boxes. In YAML write exponents with a dot (1.0e-3): PyYAML reads 1e-3
as text.
"""

from hqp_env.scenarios.builtin import BUILTIN_NAMES, builtin_scenario, resolve_scenario
from hqp_env.scenarios.files import load_scenario, save_scenario
from hqp_env.scenarios.generator import random_scenario
from hqp_env.scenarios.noise import Noise
from hqp_env.scenarios.scenario import Scenario

__all__ = [
    "BUILTIN_NAMES",
    "Noise",
    "Scenario",
    "builtin_scenario",
    "load_scenario",
    "random_scenario",
    "resolve_scenario",
    "save_scenario",
]
