"""The Gymnasium environment ``hqp_env/Transport-v0``."""

from __future__ import annotations

import os
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from hqp_env.envs.actions import checked_action
from hqp_env.envs.adapter import CoreAdapter
from hqp_env.envs.layouts import centralised_observation, centralised_size
from hqp_env.envs.observation import OBSERVATION_LIMIT
from hqp_env.envs.rendering import RENDER_FPS, RENDER_MODES
from hqp_env.scenarios import Scenario

__all__ = ["TransportEnv"]


class TransportEnv(CoreAdapter, gym.Env[np.ndarray, np.ndarray]):
    r"""n wheeled robots carry a pinned payload to its goals, the HQP controller in the loop.

    ## Description

    The robots of a scenario (:mod:`hqp_env.scenarios`) carry a plate pinned at their offset
    points through obstacles, in the pymunk world of :mod:`hqp_env.world`, stepped by
    :class:`~hqp_env.sim.simulation.TransportSimulation`. The paper's HQP controller
    (:class:`~hqp_env.TransportController`) runs at every step: its command is observed, and
    depending on the action mode the agent adds a residual to it, replaces it, or adds a
    residual that the hierarchy keeps below the formation task. Centralised: one agent
    commands every robot.

    ## Action Space

    ``Box(-1, 1, (2n,), float32)``: (a_v, a_ω) per robot, robot after robot, clipped to
    [-1, 1]. With s = (s_v, s_ω) = ``action_scale`` and u_hqp the HQP's command:

    | ``action_mode`` | command u | default s |
    |---|---|---|
    | ``"residual"`` | u_hqp + s ⊙ a, each wheel saturated by the world | (v_max, ω_max) / 2 |
    | ``"gain_residual"`` | u_hqp ⊙ (1 + s ⊙ a), saturated likewise; s gains ≤ 1 | (0.25, 0.25) |
    | ``"direct"`` | s ⊙ a, each wheel saturated by the world | (v_max, ω_max) |
    | ``"safe_residual"`` | ``TransportController.track(u_hqp + s ⊙ a)`` | (v_max, ω_max) / 2 |

    v_max = r max|ω_wheel| (0.99 m/s for a Husky) and ω_max = 2 v_max / b (3.47 rad/s).
    ``safe_residual`` solves the hierarchy (1) the step's formation level (in S1 with its
    individual obstacle rows), its optimum kept; (2) min ||u - (u_hqp + s ⊙ a)||² under the
    step's team obstacle rows (S2); with the wheel limits hard at both levels. The residual
    can only move u within the formation level's optimum: it cannot change the command's
    formation rate J_f J_x u, ask a wheel for more than its limit, or break an obstacle row
    that the HQP's own command meets; it takes the place of the navigation task. These are
    guarantees on the command, not on the physical formation error: the bodies follow the
    commands through traction and inertia, so the true ||d - d*|| may lag a few centimetres
    behind the HQP's own. If the tracking QP fails, zero commands are sent and
    ``info["fallback"]`` is True. ``gain_residual`` scales the HQP's command robot by robot
    (a wheel-radius error is such a scale), so its residual vanishes where the HQP stops. At
    a = 0 the three residual modes send u_hqp bit for bit, so the episode is the HQP's own.

    ## Observation Space

    ``Box(-10, 10, (13n + 3k + 5,), float32)``, k = ``obstacle_slots``, in the formation
    frame F (origin at the centroid of the true offset points, yaw ψ of the formation;
    vectors in F are R(ψ)ᵀ v), each entry clipped to [-10, 10]:

    | index | size | observation | unit |
    |---|---|---|---|
    | 13i + 0, 1 | 2 | robot i's offset-point error R(ψ)ᵀ(p_i - p_c) - (q_i - q̄) | 0.1 m |
    | 13i + 2, 3 | 2 | cos, sin of θ_i - (θ_0 + ψ), heading relative to the formation | - |
    | 13i + 4, 5 | 2 | robot i's centre velocity (ẋ, ẏ) in F | v_max |
    | 13i + 6 | 1 | robot i's turn rate θ̇_i | ω_max |
    | 13i + 7, 8 | 2 | the HQP's command (v_i, ω_i) (0 after the last goal) | v_max, ω_max |
    | 13i + 9 | 1 | robot i's payload pin force (0 before mounting) | 100 N |
    | 13i + 10..12 | 3 | nearest obstacle to p_i: (π · direction in F, π), π = 1 - d/ρ | - |
    | 13n + 3j..3j+2 | 3k | the k nearest obstacles to p_c, same form, nearest first | - |
    | 13n + 3k + 0, 1 | 2 | target position R(ψ)ᵀ(p_t - p_c) (0 after the last goal) | 10 m |
    | 13n + 3k + 2, 3 | 2 | cos, sin of wrap(ψ_t - ψ) | - |
    | 13n + 3k + 4 | 1 | stage: 1 in S2 (carrying), 0 in S1 (forming) | - |

    With ``history=H`` (and ``radius_estimate=True``, ``privileged=True``) every robot has
    e = 8H (+ 1) (+ 3) more numbers, appended after the stage, robot after robot
    (13n + 3k + 5 + n e in all); with j = 13n + 3k + 5 + e i + 8h the start of robot i's
    period h (h = 0: the last one) and q = 13n + 3k + 5 + e i + 8H:

    | index | size | observation | unit |
    |---|---|---|---|
    | j + 0, 1 | 2 | the action (a_v, a_ω) of robot i, h periods ago | - |
    | j + 2, 3 | 2 | the command (v, ω) sent to it then | v_max, ω_max |
    | j + 4, 5 | 2 | its forward speed and turn rate at that period's end | v_max, ω_max |
    | j + 6, 7 | 2 | its left and right wheel slip then (rim minus ground speed) | 0.1 m/s |
    | q | 1 | radius estimate: (ρ̂_i - 1) / 0.1, clipped to ± 5 | - |
    | q + 1..3 (q + 0..2 without it) | 3 | privileged: (ρ_i - 1) / 0.1, τ_i / 0.1 s, κ_i | - |

    ρ_i is robot i's true wheel-radius ratio, τ_i its actuator lag, κ_i its traction scale;
    periods before the first are zeros. ρ̂_i is the least-squares ratio of robot i's rim
    speeds to its commanded ones over the episode so far, from the history's own quantities
    (:mod:`hqp_env.envs.radius_estimate`; 1 before the robot moves). Mounted, the pins make
    every robot move with the team, so a wrong radius shows in the wheel slip, not in the
    motion (:mod:`hqp_env.envs.history`).

    d is an obstacle's signed distance, ρ the sensor range; an empty slot is (0, 0, 0). The
    target t is the goal being tracked, or with ``planner=True`` the waypoint before it
    (heading ψ_t the goal's). The state is the true one; only the HQP's command is computed
    from the noisy poses the controller sees. See :mod:`hqp_env.envs.observation`.

    ## Rewards

    The sum of ``progress`` (w_p per metre of progress of ||p_c - p_t|| + L_ψ |ψ - ψ_t|),
    ``formation`` (-w_f ||d - d*|| / 0.1 m per second), ``pin_force`` (-w_F mean pin force
    / 100 N per second), ``collision`` (-w_c per period with a contact), ``success``
    (w_s at the last goal) and ``duration`` (-w_t per second); each is in ``info``, with the
    team's mean pin force [N] (``mean_pin_force``), ``payload_mounted``, a safety ``cost``
    (1 at a contact or a formation breach) and ``is_success``. See :mod:`hqp_env.envs.reward`.

    ## Starting State

    ``start="carrying"`` (default): S2, payload mounted, the robots in the exact desired
    shape at the scenario's start formation pose. ``start="mission"``: the scenario's own
    start (S1 forming first, the payload mounted at the controller's switch). The
    localisation noise, and for ``scenario="random"`` the scenario itself, are drawn from the
    environment's ``np_random`` (seeded by ``reset(seed)``), not from ``scenario.seed``: with
    noise on, the a = 0 episode equals ``TransportSimulation(scenario, rng=...)`` given the
    same noise generator (:meth:`~hqp_env.envs.core.TransportCore.reset` says which), not
    ``run_mission(scenario)``.

    ## Episode End

    Terminated when the last goal is reached (``info["is_success"]``), at a contact (robot
    or payload with an obstacle, robot with robot; unless ``terminate_on_collision=False``)
    or at a formation breach: the true ||d - d*|| more than ``formation_limit`` above the
    lowest value it has reached so far in the episode (its value at reset included), so that
    once formed, pulling the robots ``formation_limit`` out of shape is a breach. In S2 the
    pins hold the shape, so a breach is mostly an S1 event; pulling against the pins shows
    as pin forces, which the reward penalises. Truncated at the time limit (``time_limit``,
    by default the scenario's ``duration``).

    ## Arguments

    - ``scenario``: a built-in name (``"sim1"``, ``"sim2"``, ``"experiment"``,
      ``"u_trap"``), ``"random"`` (a new :func:`~hqp_env.scenarios.random_scenario` per
      reset with ``n_robots`` robots), a scenario file path or a
      :class:`~hqp_env.scenarios.Scenario`. Default ``"experiment"``.
    - ``action_mode``: ``"residual"`` (default), ``"gain_residual"``, ``"direct"`` or
      ``"safe_residual"``.
    - ``render_mode``: ``None``, ``"rgb_array"`` (frames (height, width, 3) uint8) or
      ``"human"`` (a pygame window at ``1 / dt`` frames per second).
    - ``render_width``, ``render_height``: frame size [px], default 640 x 480, at least
      320 x 240 (checked when a render mode is given). ``metadata["render_fps"]`` is 1 / dt.
    - Episode keywords (:class:`~hqp_env.envs.config.EpisodeConfig`): ``start``,
      ``action_scale`` (a pair, at most 10 times (v_max, ω_max)), ``n_robots`` (only for
      ``"random"``, default 4; with a fixed scenario it must equal the scenario's count),
      ``dt`` (0.05 s, at most 0.5 s), ``time_limit``, ``obstacle_slots`` (3),
      ``formation_limit`` (0.25 m), ``terminate_on_collision``, ``planner`` (off; on: the
      team tracks the waypoints of :func:`~hqp_env.planning.plan_waypoints` before each
      goal, as ``python -m baselines.evaluate --planner on``; planned once for a fixed
      scenario, per reset for ``"random"``; a leg without a path is a ``ValueError``).
    - Plant keywords (:class:`~hqp_env.envs.config.PlantOptions`): ``disturbances``
      (``"scenario"`` or the ``"disturbed"`` plant preset: 0.3 s lag, wheel radii ±5 %,
      half the traction, no noise), ``actuator_lag`` [s],
      ``wheel_radius_ratio``, ``traction_scale``, ``position_noise`` [m], ``heading_noise``
      [rad], ``plant_ranges`` (a new plant per reset: ``{field: [low, high]}``, each robot's
      value drawn from U[low, high] with the env's ``np_random``,
      :mod:`hqp_env.envs.plant_draws`). A noise keyword raises the scenario's S1/S2 switch
      thresholds to at least carry = 1.3 √(2m) σ and reform = 3 √(2m) σ (m = n(n-1)/2,
      σ = √(σ_p² + (l σ_θ)²); :mod:`hqp_env.envs.scenario_source`), so that the noise does
      not make the stage chatter.
    - ``controller``: a mapping of :class:`~hqp_env.common.params.ControllerParams` overrides
      (e.g. ``{"carry_threshold": 0.1, "reform_threshold": 0.3}``), merged over the
      scenario's own and validated by it; explicit values win over the noise rule.
    - Observation keywords: ``history`` (0: past periods of action, command and achieved
      motion per robot), ``radius_estimate`` (False: the running wheel-radius estimate per
      robot) and ``privileged`` (False: the true plant per robot).
    - Reward keywords (:class:`~hqp_env.envs.reward.RewardWeights`): ``progress_weight``
      (1), ``heading_length`` (1 m/rad), ``formation_weight`` (1), ``pin_force_weight``
      (0.05), ``collision_penalty`` (10), ``success_bonus`` (10), ``time_penalty`` (0).

    Registered variants: ``hqp_env/Transport-v0``; ``hqp_env/TransportDisturbed-v0``
    (``disturbances="disturbed"`` on the noise-free ``sim2`` by default: the lag would filter
    ``experiment``'s localisation noise and make the HQP look better, see
    :data:`~hqp_env.envs.registration.ENV_IDS`); ``hqp_env/TransportMission-v0``
    (``start="mission"``). Two tasks with headroom for a residual policy, where the plant is
    not the one the HQP assumes (random 4-robot scenarios, ``history=3``,
    ``pin_force_weight=1``, ``time_penalty=0.2``):
    ``hqp_env/TransportMiscalibrated-v0`` (wheel-radius ratios 1.10, 0.90, 1.05, 0.95,
    repeating over the team; no lag, nominal traction) and
    ``hqp_env/TransportRandomPlant-v0`` (a new plant per reset, per robot: ratio U[0.9, 1.1],
    lag U[0, 0.2] s, traction U[0.6, 1.0]). On both the HQP alone fights its own pins: its
    mean pin force is about 48 N and 34 N, against 21 N and 20 N for the HQP that knows the
    radii (:class:`~baselines.oracle.RadiusOracle`), and its pin-force penalty (about 9 and
    6 per episode) is comparable to the success bonus (10).

    ## Version History

    - v0: initial version. ``TransportMiscalibrated-v0`` and ``TransportRandomPlant-v0``
      were added at v0 with the ``history``, ``privileged``, ``plant_ranges`` and
      ``time_penalty`` keywords; the existing ids keep their defaults (no history, no
      time penalty), so their behaviour is unchanged. The ``radius_estimate`` keyword came
      later within v0; it is off on every id, so no id's behaviour changed.

    Raises:
        ValueError: for an unknown keyword, action mode or render mode, or a bad value.
    """

    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": list(RENDER_MODES),
        "render_fps": RENDER_FPS,
    }

    def __init__(
        self,
        scenario: str | os.PathLike[str] | Scenario = "experiment",
        action_mode: str = "residual",
        render_mode: str | None = None,
        render_width: int = 640,
        render_height: int = 480,
        **options: Any,
    ) -> None:
        super().__init__(scenario, action_mode, render_mode, render_width, render_height, **options)
        n, slots = self._core.n, self._core.episode.obstacle_slots
        size = centralised_size(n, slots, self._core.extra_width)
        self.observation_space = spaces.Box(
            -OBSERVATION_LIMIT, OBSERVATION_LIMIT, (size,), np.float32
        )
        self.action_space = spaces.Box(-1.0, 1.0, (2 * n,), np.float32)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Start an episode (see Starting State); ``options`` must be empty.

        Raises:
            ValueError: for any option (the episode's settings are constructor keywords);
                with ``planner=True``, for a random scenario with a leg without a path.
        """
        super().reset(seed=seed)
        if options:
            raise ValueError(
                f"reset() takes no options, got {sorted(options)}; pass episode settings as "
                "keywords of gym.make / TransportEnv"
            )
        info = self._core.reset(self.np_random)
        self._renderer.reset()
        if self.render_mode == "human":
            self.render()
        return self._observation(), info

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Apply an action for one control period (see the class doc).

        Raises:
            ValueError: for an action of the wrong shape, or with complex, NaN or infinite
                entries.
            RuntimeError: before reset() or after the episode has ended.
        """
        outcome = self._core.step(checked_action(action, self._core.n))
        if self.render_mode == "human":
            self.render()
        observation = self._observation()
        return observation, outcome.reward, outcome.terminated, outcome.truncated, outcome.info

    def _observation(self) -> np.ndarray:
        return centralised_observation(self._core.features(), self._core.robot_extras())
