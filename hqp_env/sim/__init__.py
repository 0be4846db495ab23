"""Layer 5: the controller driving the world, one control period after another.

- :mod:`~hqp_env.sim.simulation`: :class:`TransportSimulation`, one mission's loop of
  sense → control → world step → readout;
- :mod:`~hqp_env.sim.mission`: :func:`run_mission`, a whole mission and its log;
- :mod:`~hqp_env.sim.kinematic_sim`: the controller on ideal unicycles, without physics.

May import: every layer below (:mod:`hqp_env.common`, :mod:`hqp_env.hqp`,
:mod:`hqp_env.control`, :mod:`hqp_env.world`, :mod:`hqp_env.scenarios`,
:mod:`hqp_env.planning`); never the rendering or the environments.
"""

from hqp_env.sim.mission import MissionLog, run_mission
from hqp_env.sim.simulation import PeriodRecord, TransportSimulation

__all__ = ["MissionLog", "PeriodRecord", "TransportSimulation", "run_mission"]
