"""Validation shared by the world's frozen specification dataclasses."""

from __future__ import annotations

import math
from dataclasses import fields
from typing import Any

__all__ = ["check_spec_fields"]


def check_spec_fields(
    spec: Any, zero_allowed: tuple[str, ...] = (), infinite_allowed: tuple[str, ...] = ()
) -> None:
    """Raise ValueError unless every field of ``spec`` is finite and > 0 (>= 0 if named).

    Args:
        spec: a dataclass instance whose fields are all real numbers.
        zero_allowed: names of the fields that may be 0 (e.g. a friction coefficient).
        infinite_allowed: names of the fields that may be ``math.inf`` (a limit that can be
            switched off).
    """
    for field in fields(spec):
        value = getattr(spec, field.name)
        zero_ok = field.name in zero_allowed
        finite_ok = math.isfinite(value) or (field.name in infinite_allowed and value == math.inf)
        if not (finite_ok and (value >= 0 if zero_ok else value > 0)):
            bound = ">= 0" if zero_ok else "> 0"
            kind = "finite or math.inf" if field.name in infinite_allowed else "finite"
            raise ValueError(
                f"{type(spec).__name__}.{field.name} must be {kind} and {bound}, got {value!r}"
            )
