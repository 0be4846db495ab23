r"""The numbers of one run, computed from its :class:`~hqp_env.sim.mission.MissionLog`.

With e_k(t) = d_k - d*_k the true inter-distance errors of the log's edges and S2 the periods
spent carrying (``stages == 2``):

- ``max_interdistance_error_s2_m`` = max over S2 and edges of |e_k|; ``rms_...`` =
  sqrt(mean over S2 and edges of e_k²) (``None`` without S2);
  ``max_interdistance_error_s2_after_1s_m``, the max from ``SETTLING_TIME`` after the mounting
  on: without the instant the plate's pins pull the formation into the exact shape;
- ``final_heading_error_deg`` / ``final_position_error_m``: |wrap(ψ - ψ_t)| and ||p_c - p_t||
  at the end of the last period, for its target (the last goal once reached);
- ``time_to_goal_s``: when the last goal was reached (``None`` if it was not);
- ``min_goal_distance_m``: the smallest ||p_c - p_goal|| to the last goal while it was the
  target: how close a run that never met the heading tolerance came in position;
- ``s1_duration_s``: the payload's mounting time, i.e. the first S1 to S2 switch (0 when it
  starts mounted, ``None`` if never); ``reforming_events``: S2 to S1 switches;
- ``min_clearance_m``: true geometry (:func:`~baselines.clearance.min_clearance`);
- ``collisions``: contact episodes (runs of consecutive periods in which a robot or the plate
  touches an obstacle); ``collision_steps``: periods in contact;
- ``max_pin_force_N``; ``max_pin_force_after_1s_N``, the same from ``SETTLING_TIME`` (1 s)
  after the mounting on: it leaves out the start-up load of accelerating the plate from rest,
  which every controller that starts at full speed pays, and keeps the internal forces of
  inconsistent commands;
- ``max_slip_mps`` (lateral slip of the robot centres), ``max_wheel_slip_mps`` (longitudinal
  slip of the wheels: rim speed minus ground speed, large when wheels fight each other),
  ``max_wheel_speed_radps`` (largest |ω| asked of a wheel), ``solver_failures`` (fallbacks);
- ``median_control_step_us``: wall-clock, measured outside the log
  (:class:`~baselines.timing.TimedController`).

Values that do not exist are ``None`` (JSON ``null``) rather than NaN or infinity.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from baselines.clearance import min_clearance
from hqp_env.scenarios import Scenario
from hqp_env.sim.mission import MissionLog

__all__ = ["METRIC_NAMES", "SETTLING_TIME", "mission_metrics"]

SETTLING_TIME = 1.0
"""Time [s] after the mounting that the ``..._after_1s_...`` metrics leave out. *Ours*."""

METRIC_NAMES = (
    "reached_goal",
    "goals_reached",
    "time_to_goal_s",
    "goal_times_s",
    "max_interdistance_error_s2_m",
    "rms_interdistance_error_s2_m",
    "max_interdistance_error_s2_after_1s_m",
    "final_heading_error_deg",
    "final_position_error_m",
    "min_goal_distance_m",
    "s1_duration_s",
    "reforming_events",
    "min_clearance_m",
    "collisions",
    "collision_steps",
    "max_pin_force_N",
    "max_pin_force_after_1s_N",
    "max_slip_mps",
    "max_wheel_slip_mps",
    "max_wheel_speed_radps",
    "solver_failures",
    "median_control_step_us",
    "simulated_time_s",
)
"""Keys of :func:`mission_metrics`' result, in the order they are written."""


def _number(value: float) -> float | None:
    """A finite float, or None for NaN and infinities (JSON has neither)."""
    value = float(value)
    return value if math.isfinite(value) else None


def _episodes(flags: np.ndarray) -> int:
    """Number of runs of consecutive True values."""
    flags = np.asarray(flags, dtype=bool)
    return int(np.count_nonzero(flags[1:] & ~flags[:-1]) + bool(flags[:1].any()))


def _min_goal_distance(log: MissionLog) -> float | None:
    """Smallest centroid distance [m] to the last goal over the rows that tracked it."""
    tracking = (log.targets == log.goals[-1]).all(axis=1)
    if not tracking.any():
        return None
    errors = log.navigation_errors[tracking]
    return _number(np.hypot(errors[:, 0], errors[:, 1]).min())


def mission_metrics(
    log: MissionLog, scenario: Scenario, median_control_step_us: float = math.nan
) -> dict[str, Any]:
    """The metrics of the module docstring, as a JSON-ready dict (keys: :data:`METRIC_NAMES`).

    Args:
        log: the run's log.
        scenario: the scenario it ran (obstacles, payload margin, offset length).
        median_control_step_us: the controller's median step time [µs], measured outside.
    """
    carrying = log.stages == 2
    errors = log.formation_errors[carrying]
    settled_errors = log.formation_errors[carrying & (log.times >= log.mount_time + SETTLING_TIME)]
    in_contact = log.contacts[:, :2].sum(axis=1) > 0
    pins = log.pin_forces[np.isfinite(log.pin_forces)]
    settled = log.pin_forces[log.times >= log.mount_time + SETTLING_TIME]
    settled = settled[np.isfinite(settled)]
    last = log.navigation_errors[-1]
    goal_times = [_number(t) for t in log.goal_times]
    clearance = min_clearance(log, scenario.obstacles)
    if in_contact.any():  # a contact within a period counts, whatever the pose at its end
        clearance = min(clearance, 0.0)
    return {
        "reached_goal": log.reached_all_goals,
        "goals_reached": int(np.isfinite(log.goal_times).sum()),
        "time_to_goal_s": goal_times[-1],
        "goal_times_s": goal_times,
        "max_interdistance_error_s2_m": _number(np.abs(errors).max()) if errors.size else None,
        "rms_interdistance_error_s2_m": (
            _number(np.sqrt(np.mean(errors**2))) if errors.size else None
        ),
        "max_interdistance_error_s2_after_1s_m": (
            _number(np.abs(settled_errors).max()) if settled_errors.size else None
        ),
        "final_heading_error_deg": _number(math.degrees(abs(last[2]))),
        "final_position_error_m": _number(math.hypot(last[0], last[1])),
        "min_goal_distance_m": _min_goal_distance(log),
        "s1_duration_s": _number(log.mount_time),
        "reforming_events": int(np.count_nonzero((log.stages[1:] == 1) & (log.stages[:-1] == 2))),
        "min_clearance_m": _number(clearance),
        "collisions": _episodes(in_contact),
        "collision_steps": int(np.count_nonzero(in_contact)),
        "max_pin_force_N": _number(pins.max()) if pins.size else None,
        "max_pin_force_after_1s_N": _number(settled.max()) if settled.size else None,
        "max_slip_mps": _number(np.abs(log.lateral_slip).max()),
        "max_wheel_slip_mps": _number(np.abs(log.wheel_slip).max()),
        "max_wheel_speed_radps": _number(np.abs(log.wheel_speeds_commanded).max()),
        "solver_failures": int(np.count_nonzero(log.fallbacks)),
        "median_control_step_us": _number(median_control_step_us),
        "simulated_time_s": _number(log.times[-1] + log.dt),
    }
