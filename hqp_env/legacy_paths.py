"""The modules' former paths, importable still (pickles and old imports keep working).

Before the layered layout (docs/architecture.md), ``hqp_env.params``, ``hqp_env.controller``
and the others below sat at the package's root. A pickle names the module of each class it
holds, so a pickle saved then names those paths. :func:`install` puts a finder first on
``sys.meta_path`` that resolves a former path to the module that now holds its code (the same
module object, not a copy), with a DeprecationWarning that gives the new path.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
import warnings
from types import ModuleType

__all__ = ["MOVED", "install", "new_path"]

MOVED = {
    "hqp_env.params": "hqp_env.common.params",
    "hqp_env.kernel_types": "hqp_env.common.kernel_types",
    "hqp_env.frozen": "hqp_env.common.frozen",
    "hqp_env.tasks": "hqp_env.control.tasks",
    "hqp_env.kinematics": "hqp_env.control.kinematics",
    "hqp_env.control_rows": "hqp_env.control.rows",
    "hqp_env.controller": "hqp_env.control.controller",
    "hqp_env.simulation": "hqp_env.sim.simulation",
    "hqp_env.mission": "hqp_env.sim.mission",
    "hqp_env.kinematic_sim": "hqp_env.sim.kinematic_sim",
    "hqp_env.render": "hqp_env.rendering.render",
}
"""Former module path → current one; a moved package's submodules follow it."""


def new_path(name: str) -> str | None:
    """The current path of the former module ``name``, or None if it has not moved."""
    for old, new in MOVED.items():
        if name == old or name.startswith(old + "."):
            return new + name[len(old) :]
    return None


class _Alias(importlib.abc.Loader):
    """Loads a former path as the module at its current path."""

    def __init__(self, target: str) -> None:
        self.target = target

    def exec_module(self, module: ModuleType) -> None:
        warnings.warn(
            f"{module.__name__} is now {self.target}; import it from there",
            DeprecationWarning,
            stacklevel=2,
        )
        # The import system returns what sys.modules holds under the name once this returns.
        sys.modules[module.__name__] = importlib.import_module(self.target)


class _MovedFinder(importlib.abc.MetaPathFinder):
    """Finds the former paths of :data:`MOVED` (before the file system is searched)."""

    def find_spec(self, fullname, path, target=None):
        current = new_path(fullname)
        if current is None:
            return None
        return importlib.util.spec_from_loader(fullname, _Alias(current))


def install() -> None:
    """Put the finder first on ``sys.meta_path`` (once)."""
    if not any(isinstance(finder, _MovedFinder) for finder in sys.meta_path):
        sys.meta_path.insert(0, _MovedFinder())
