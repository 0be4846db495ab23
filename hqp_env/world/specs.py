"""Validation shared by the frozen specification dataclasses (the world's and the envs')."""

from __future__ import annotations

import math
import numbers
from dataclasses import fields
from typing import Any

__all__ = ["check_count", "check_positive", "check_spec_fields"]


def check_count(value: object, name: str, low: int = 1, *, unit: str = "", hint: str = "") -> int:
    """``value`` as an int, if it is an integer >= ``low`` (a bool is not one here).

    Raises:
        ValueError: "<name> must be an integer >= <low> (<hint>), got ..." otherwise, or
            "<name> must be an integer number of <unit> >= <low> ..." with a unit.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < low:
        kind = f"an integer number of {unit}" if unit else "an integer"
        remedy = f" ({hint})" if hint else ""
        raise ValueError(f"{name} must be {kind} >= {low}{remedy}, got {value!r}")
    return int(value)


def check_positive(
    value: object,
    name: str,
    *,
    zero_allowed: bool = False,
    infinite_allowed: bool = False,
    unit: str = "",
    hint: str = "",
) -> float:
    """``value`` as a float, if it is a real number, finite and > 0 (>= 0 if zero is allowed).

    Args:
        value: the value to check; a bool is not a number here (``True`` is no mass).
        name: what the messages call it, e.g. ``"RobotSpec.mass"`` or ``"dt"``.
        zero_allowed: accept 0 (e.g. a friction coefficient).
        infinite_allowed: accept ``math.inf`` (a limit that can be switched off).
        unit: the unit the messages give in brackets after the bound, e.g. ``"s"``.
        hint: a remedy the out-of-bounds message ends with, after a semicolon.

    Raises:
        ValueError: "<name> must be a number [unit], got ..." for a bool or a value that is
            not a real number; "<name> must be finite and > 0 [unit], got ..." (">= 0",
            "finite or math.inf" as allowed) for a number out of bounds.
    """
    units = f" [{unit}]" if unit else ""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a number{units}, got {value!r}")
    finite_ok = math.isfinite(value) or (infinite_allowed and value == math.inf)
    if not (finite_ok and (value >= 0 if zero_allowed else value > 0)):
        bound = ">= 0" if zero_allowed else "> 0"
        kind = "finite or math.inf" if infinite_allowed else "finite"
        remedy = f"; {hint}" if hint else ""
        raise ValueError(f"{name} must be {kind} and {bound}{units}, got {value!r}{remedy}")
    return float(value)


def check_spec_fields(
    spec: Any,
    zero_allowed: tuple[str, ...] = (),
    infinite_allowed: tuple[str, ...] = (),
    *,
    hint: str = "",
) -> None:
    """Raise ValueError unless every field of ``spec`` is finite and > 0 (>= 0 if named).

    Each field is checked by :func:`check_positive`, which names it
    ``<class name>.<field name>``.

    Args:
        spec: a dataclass instance whose fields are all real numbers (bools are not).
        zero_allowed: names of the fields that may be 0 (e.g. a friction coefficient).
        infinite_allowed: names of the fields that may be ``math.inf`` (a limit that can be
            switched off).
        hint: a remedy the out-of-bounds messages end with (see :func:`check_positive`).
    """
    for field in fields(spec):
        check_positive(
            getattr(spec, field.name),
            f"{type(spec).__name__}.{field.name}",
            zero_allowed=field.name in zero_allowed,
            infinite_allowed=field.name in infinite_allowed,
            hint=hint,
        )
