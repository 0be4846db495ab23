"""Layer 2: the paper's controller, with no physics engine.

- :mod:`~hqp_env.control.kinematics`: the offset points' Jacobian J_x;
- :mod:`~hqp_env.control.tasks`: the formation, navigation, obstacle and wheel-limit rows;
- :mod:`~hqp_env.control.rows`: their per-step arithmetic, compiled;
- :mod:`~hqp_env.control.controller`: :class:`TransportController`, Table I's stacks on the
  solver of :mod:`hqp_env.hqp`, and the S1/S2 state machine.

May import: :mod:`hqp_env.common` and :mod:`hqp_env.hqp`; never the world or pymunk.
"""

from hqp_env.control.controller import ControlOutput, Stage, TeamState, TransportController

__all__ = ["ControlOutput", "Stage", "TeamState", "TransportController"]
