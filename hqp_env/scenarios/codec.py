"""Plain data (what YAML and JSON hold) to validated objects and back.

Every function names the offending key by its path (``obstacles[2].box.size``) so that a
message points at the line of the file to fix.
"""

from __future__ import annotations

import numbers
from collections.abc import Callable, Iterable, Mapping
from dataclasses import fields
from typing import Any, TypeVar

import numpy as np

from hqp_env.world.obstacles import Box, Circle, Compound, Obstacle, Polygon

__all__ = [
    "OBSTACLE_KINDS",
    "check_keys",
    "check_numbers",
    "float_array",
    "obstacle_from_data",
    "obstacle_to_data",
    "spec_from_data",
    "spec_to_data",
]

Spec = TypeVar("Spec")

OBSTACLE_KINDS = ("circle", "box", "polygon", "compound", "u_shape")
"""The keys that name an obstacle's kind in a file."""

_PART_KINDS = ("circle", "box", "polygon")
_OBSTACLE_KEYS: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    # kind: (required keys, optional keys)
    "circle": (("center", "radius"), ()),
    "box": (("center", "size"), ("angle",)),
    "polygon": (("vertices",), ()),
    "u_shape": (("center", "width", "depth", "thickness"), ("angle",)),
}


def _listing(names: Iterable[str]) -> str:
    return ", ".join(names)


def check_keys(
    data: object, where: str, allowed: Iterable[str], required: Iterable[str] = ()
) -> Mapping[str, Any]:
    """Check that ``data`` is a mapping with string keys, no unknown and no missing key.

    Args:
        data: the value read from the file.
        where: its path, for the messages (e.g. ``"payload"``).
        allowed: every key it may have.
        required: the keys it must have.

    Returns:
        ``data``, typed as a mapping.
    """
    allowed = tuple(allowed)
    if not isinstance(data, Mapping):
        raise ValueError(
            f"{where} must be a mapping with keys among {_listing(allowed)}, got "
            f"{type(data).__name__} {data!r}"
        )
    for key in data:
        if key not in allowed:
            raise ValueError(
                f"unknown key {key!r} in {where}; allowed keys: {_listing(allowed)} "
                "(check the spelling)"
            )
    for key in required:
        if key not in data:
            raise ValueError(f"{where} is missing the required key {key!r}; add it")
    return data


def check_numbers(value: object, where: str) -> None:
    """Raise ValueError unless ``value`` is a real number or nested lists of them.

    Booleans and strings are rejected; numeric arrays pass.
    """
    if isinstance(value, np.ndarray):
        if value.dtype.kind not in "iuf":
            raise ValueError(f"{where} must hold numbers, got an array of dtype {value.dtype}")
        return
    if isinstance(value, (list, tuple)):
        for index, item in enumerate(value):
            check_numbers(item, f"{where}[{index}]")
        return
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        hint = ""
        if isinstance(value, str):
            try:
                float(value)
            except ValueError:
                pass
            else:
                hint = (
                    "; YAML reads exponents without a dot (1e-3) as text, write 1.0e-3, and "
                    "do not quote numbers"
                )
        raise ValueError(f"{where} must be a number, got {type(value).__name__} {value!r}{hint}")


def float_array(value: object, where: str, shape: str, dims: int) -> np.ndarray:
    """``value`` as a finite float array with ``dims`` dimensions.

    Args:
        value: nested lists of numbers, or an array.
        where: its path, for the messages.
        shape: the expected shape in words, e.g. ``"(n, 3), rows [x, y, theta]"``.
        dims: the expected number of dimensions.
    """
    check_numbers(value, where)
    try:
        array = np.array(value, dtype=float)
    except ValueError as error:  # ragged rows
        raise ValueError(f"{where} must have shape {shape}; its rows differ in length") from error
    if array.ndim != dims:
        raise ValueError(f"{where} must have shape {shape}, got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{where} must be finite, got {array.tolist()}")
    return array


def _number(value: object, where: str) -> float:
    check_numbers(value, where)
    if not isinstance(value, (numbers.Real, np.ndarray)) or np.ndim(value) != 0:
        raise ValueError(f"{where} must be a single number, got {value!r}")
    return float(value)


def _guarded(build: Callable[[], Spec], where: str) -> Spec:
    """Run a constructor; its ValueError or TypeError becomes a ValueError naming ``where``."""
    try:
        return build()
    except (TypeError, ValueError) as error:
        raise ValueError(f"{where}: {error}") from error


def obstacle_from_data(data: object, where: str) -> Obstacle:
    """An obstacle from ``{kind: parameters}``, e.g. ``{"circle": {"center": [0, 1], ...}}``.

    Kinds: circle, box, polygon, compound (a list of circle, box and polygon parts) and
    u_shape (:meth:`Compound.u_shape`). Sizes and convexity are checked by the obstacle
    classes themselves.
    """
    return _obstacle(data, where, OBSTACLE_KINDS)


def _obstacle(data: object, where: str, kinds: tuple[str, ...]) -> Obstacle:
    if not isinstance(data, Mapping) or len(data) != 1:
        raise ValueError(
            f"{where} must be a mapping with exactly one key, the obstacle kind (one of "
            f"{_listing(kinds)}), e.g. {{circle: {{center: [x, y], radius: r}}}}; got {data!r}"
        )
    ((kind, params),) = data.items()
    if kind not in kinds:
        extra = " (a compound's parts must be convex: list them)" if kind in OBSTACLE_KINDS else ""
        raise ValueError(
            f"{where}: unknown obstacle kind {kind!r}; use one of {_listing(kinds)}{extra}"
        )
    where = f"{where}.{kind}"
    if kind == "compound":
        if not isinstance(params, (list, tuple)) or not params:
            raise ValueError(f"{where} must be a non-empty list of circle, box or polygon parts")
        parts = tuple(
            _obstacle(part, f"{where}[{index}]", _PART_KINDS) for index, part in enumerate(params)
        )
        return _guarded(lambda: Compound(parts), where)
    required, optional = _OBSTACLE_KEYS[kind]
    params = check_keys(params, where, required + optional, required)
    if kind == "circle":
        center = float_array(params["center"], f"{where}.center", "(2,), [x, y]", 1)
        radius = _number(params["radius"], f"{where}.radius")
        return _guarded(lambda: Circle(tuple(center), radius), where)
    if kind == "box":
        center = float_array(params["center"], f"{where}.center", "(2,), [x, y]", 1)
        size = float_array(params["size"], f"{where}.size", "(2,), [length, width]", 1)
        angle = _number(params.get("angle", 0.0), f"{where}.angle")
        return _guarded(lambda: Box(tuple(center), tuple(size), angle), where)
    if kind == "polygon":
        vertices = float_array(params["vertices"], f"{where}.vertices", "(m, 2), rows [x, y]", 2)
        return _guarded(lambda: Polygon(tuple(map(tuple, vertices.tolist()))), where)
    center = float_array(params["center"], f"{where}.center", "(2,), [x, y]", 1)
    sizes = {key: _number(params[key], f"{where}.{key}") for key in required[1:]}
    angle = _number(params.get("angle", 0.0), f"{where}.angle")
    return _guarded(lambda: Compound.u_shape(tuple(center), angle=angle, **sizes), where)


def obstacle_to_data(obstacle: Obstacle) -> dict[str, Any]:
    """The file form of an obstacle (a U-shape is written as the compound of its parts)."""
    if isinstance(obstacle, Circle):
        return {"circle": {"center": list(obstacle.center), "radius": obstacle.radius}}
    if isinstance(obstacle, Box):
        return {
            "box": {
                "center": list(obstacle.center),
                "size": list(obstacle.size),
                "angle": obstacle.angle,
            }
        }
    if isinstance(obstacle, Polygon):
        return {"polygon": {"vertices": [list(vertex) for vertex in obstacle.vertices]}}
    if isinstance(obstacle, Compound):
        return {"compound": [obstacle_to_data(part) for part in obstacle.parts]}
    raise ValueError(
        f"obstacles must be Circle, Box, Polygon or Compound, got {type(obstacle).__name__}"
    )


def spec_from_data(cls: Callable[..., Spec], data: object, where: str) -> Spec:
    """A frozen spec dataclass from a mapping of some of its fields (the others default).

    Unknown keys are rejected with the list of fields; values must be numbers, or lists of
    numbers where the class allows them (per-robot disturbances); the class validates them.
    """
    names = [field.name for field in fields(cls)]  # type: ignore[arg-type]
    data = check_keys(data, where, names)
    for key, value in data.items():
        check_numbers(value, f"{where}.{key}")
    return _guarded(lambda: cls(**dict(data)), where)


def spec_to_data(spec: object) -> dict[str, Any]:
    """The fields of a spec dataclass as plain floats or lists of floats."""
    data = {}
    for field in fields(spec):  # type: ignore[arg-type]
        value = getattr(spec, field.name)
        data[field.name] = [float(v) for v in value] if isinstance(value, tuple) else float(value)
    return data
