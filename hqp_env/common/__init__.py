"""Layer 0: the value types that the controller and the world both use.

- :mod:`~hqp_env.common.params`: :class:`ControllerParams`, the robots' geometry, limits,
  gains, safety distances and switching thresholds;
- :mod:`~hqp_env.common.unicycle`: the unicycle's offset point and wheel relations;
- :mod:`~hqp_env.common.proximity`: :class:`Proximity`, obstacle readings;
- :mod:`~hqp_env.common.kernel_types`: the argument types of the compiled kernels;
- :mod:`~hqp_env.common.frozen`: frozen dataclasses built without their checks.

May import: nothing of ``hqp_env`` outside this package (numpy and numba only).
"""

from hqp_env.common.params import ControllerParams
from hqp_env.common.proximity import Proximity

__all__ = ["ControllerParams", "Proximity"]
