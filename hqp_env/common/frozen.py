"""Frozen dataclass instances built without their generated ``__init__``, for hot paths.

A frozen dataclass sets each field through ``object.__setattr__``, and runs its
``__post_init__`` checks. Two objects of every control period are built this way instead,
where ``benchmarks/construction.py`` shows the checks to cost at least 2 % of the step: the
sensing's :class:`~hqp_env.common.proximity.Proximity` readings and the world's
:class:`~hqp_env.world.readouts.Readout`. Their code builds fields that are consistent by
construction, so it puts them straight into the instance's ``__dict__``, where the dataclass
keeps them: the same instance (fields, equality, ``dataclasses.replace``) at a fraction of
the cost.
"""

from __future__ import annotations

from typing import Any, TypeVar

__all__ = ["unchecked"]

_T = TypeVar("_T")


def unchecked(cls: type[_T], **fields: Any) -> _T:
    """``cls(**fields)`` for a frozen dataclass, without its ``__init__`` and checks.

    Every field must be given, already in its final form.
    """
    instance = object.__new__(cls)
    vars(instance).update(fields)
    return instance
