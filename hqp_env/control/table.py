"""The paper's Table I as data: each stage's priority levels, highest first.

A level names its objective, a task whose rows it minimises in the least-squares sense, and
the inequality row sets it carries (soft at their level, docs/method.md §6):

- tasks: ``"formation"``, min ||J_f J_x u + λ_f (d - d*)||², and ``"navigation"``,
  min ||J_n J_x u + (λ_p (p_c - p_d), λ_θ wrap(θ_c - θ_d))||²;
- inequality sets: ``"individual"``, each robot's avoidance rows (obstacles sensed from its
  offset point), and ``"team"``, the centroid's (obstacles sensed from p_c).

The wheel limits J_lim u <= ω_lim are hard at every level and are not part of the table.
:data:`TABLE_I` is the paper's::

    S1 (forming):  1. formation, s.t. individual avoidance
    S2 (carrying): 1. formation
                   2. navigation, s.t. team avoidance

:class:`~hqp_env.control.controller.TransportController` reads the table it is given
(``table=TABLE_I`` by default): adding a level or moving a task is a change of one line of a
table, for example a third S2 level that keeps the team's clearance above the navigation::

    {**TABLE_I, Stage.CARRYING: (TaskLevel("formation"), TaskLevel(None, ("team",)),
                                 TaskLevel("navigation"))}
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

from hqp_env.control.stages import Stage

__all__ = ["INEQUALITY_SETS", "TABLE_I", "TASKS", "TaskLevel", "checked_table"]

TASKS = ("formation", "navigation")
"""The objectives a level may minimise."""
INEQUALITY_SETS = ("individual", "team")
"""The inequality row sets a level may carry."""


@dataclass(frozen=True)
class TaskLevel:
    """One priority level of a stage: a task's objective and the inequality sets it carries.

    Attributes:
        task: one of :data:`TASKS`, or None for a level of inequalities alone.
        inequalities: names of :data:`INEQUALITY_SETS`, each at most once.

    Raises:
        ValueError: for an unknown task or set, a set named twice, or a level with neither.
    """

    task: str | None
    inequalities: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.task is not None and self.task not in TASKS:
            raise ValueError(f"TaskLevel.task must be one of {TASKS} or None, got {self.task!r}")
        sets = tuple(self.inequalities)
        unknown = [name for name in sets if name not in INEQUALITY_SETS]
        if unknown or len(set(sets)) != len(sets):
            raise ValueError(
                f"TaskLevel.inequalities must name each of {INEQUALITY_SETS} at most once, got "
                f"{self.inequalities!r}"
            )
        if self.task is None and not sets:
            raise ValueError("a TaskLevel needs a task, inequalities or both; got neither")
        object.__setattr__(self, "inequalities", sets)


TABLE_I: Mapping[Stage, tuple[TaskLevel, ...]] = MappingProxyType(
    {
        Stage.FORMING: (TaskLevel("formation", ("individual",)),),
        Stage.CARRYING: (TaskLevel("formation"), TaskLevel("navigation", ("team",))),
    }
)
"""The paper's Table I (module docstring)."""


def checked_table(table: Mapping[Stage, object]) -> dict[Stage, tuple[TaskLevel, ...]]:
    """``table`` as a dict of tuples, checked to give every stage at least one level.

    Raises:
        ValueError: for a missing or unknown stage, a stage without levels or an entry that
            is not a :class:`TaskLevel`.
    """
    if not isinstance(table, Mapping) or set(table) != set(Stage):
        keys = list(table) if isinstance(table, Mapping) else table
        raise ValueError(f"a stack table maps each of {list(Stage)} to its levels, got {keys!r}")
    checked = {}
    for stage in Stage:
        levels = tuple(table[stage])  # type: ignore[arg-type]
        if not levels or not all(isinstance(level, TaskLevel) for level in levels):
            raise ValueError(
                f"the table's {stage} entry must be a non-empty sequence of TaskLevel, got "
                f"{table[stage]!r}"
            )
        checked[stage] = levels
    return checked
