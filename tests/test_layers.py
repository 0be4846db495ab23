"""The package's layers (docs/architecture.md): who may import whom, and no import cycle.

Every import statement of every module counts, wherever it is: at the top, inside a function,
or under ``if TYPE_CHECKING``. ``from P import m`` counts as an import of the module ``P.m``
when there is one, and of ``P`` otherwise; the parents that Python imports first are not
counted (every submodule would otherwise depend on its package's ``__init__``).
"""

import ast
from pathlib import Path

import pytest

import hqp_env

ROOT = Path(hqp_env.__file__).parent

# Each layer, and the layers it may import (besides itself). The root's own modules (the
# package's __init__, transport_v0, legacy_paths) may import anything.
ALLOWED = {
    "common": set(),
    "hqp": {"common"},
    "control": {"common", "hqp"},
    "world": {"common"},
    "scenarios": {"common", "control", "world"},
    "planning": {"common", "control", "world", "scenarios"},
    "sim": {"common", "hqp", "control", "world", "scenarios", "planning"},
    "rendering": {"common", "hqp", "control", "world", "scenarios", "planning", "sim"},
    "envs": {"common", "hqp", "control", "world", "scenarios", "planning", "sim", "rendering"},
}
ROOT_MODULES = {"hqp_env", "hqp_env.transport_v0", "hqp_env.legacy_paths"}


def module_name(path: Path) -> str:
    parts = path.relative_to(ROOT.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {module_name(path): path for path in ROOT.rglob("*.py")}


def imported_modules(source: str, package: str) -> set[str]:
    """Every module a module's source imports, anywhere in it; ``package``: its package."""
    found = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")
                anchor = parts[: len(parts) - node.level + 1]
                base = ".".join(anchor + ([base] if base else []))
            for alias in node.names:
                submodule = f"{base}.{alias.name}"
                found.add(submodule if submodule in MODULES else base)
    return found


def imports(name: str) -> set[str]:
    """Every module the hqp_env module ``name`` imports (of any package)."""
    path = MODULES[name]
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    return imported_modules(path.read_text(), package) - {name}


GRAPH = {name: {m for m in imports(name) if m in MODULES} for name in MODULES}


def layer(name: str) -> str | None:
    """The layer of an hqp_env module, None for the root's own modules."""
    if name in ROOT_MODULES:
        return None
    return name.split(".")[1]


def test_the_root_holds_only_the_package_interface():
    assert {name for name in MODULES if name.count(".") <= 1} - set(
        f"hqp_env.{layer}" for layer in ALLOWED
    ) == ROOT_MODULES
    assert set(ALLOWED) == {name.split(".")[1] for name in MODULES if name not in ROOT_MODULES}


@pytest.mark.parametrize("name", sorted(name for name in MODULES if name not in ROOT_MODULES))
def test_a_module_imports_only_its_layer_and_those_below(name):
    own = layer(name)
    wrong = {
        target
        for target in GRAPH[name]
        if target in ROOT_MODULES or (layer(target) != own and layer(target) not in ALLOWED[own])
    }
    assert not wrong, f"{name} (layer {own}) imports {sorted(wrong)}"


@pytest.mark.parametrize(
    "name", sorted(n for n in MODULES if layer(n) in {"common", "hqp", "control"})
)
def test_the_controller_needs_no_physics_engine(name):
    engines = {m for m in imports(name) if m.split(".")[0] in {"pymunk", "pygame"}}
    assert not engines, f"{name} imports {sorted(engines)}"


def test_there_is_no_import_cycle():
    # Depth-first search with the path on a stack: a back edge is a cycle.
    state: dict[str, int] = {}  # 1 on the current path, 2 done
    cycles = []

    def visit(name, path):
        state[name] = 1
        for target in sorted(GRAPH[name]):
            if state.get(target) == 1:
                cycles.append([*path[path.index(target) :], target])
            elif target not in state:
                visit(target, [*path, target])
        state[name] = 2

    for name in sorted(GRAPH):
        if name not in state:
            visit(name, [name])
    assert not cycles, "import cycles: " + "; ".join(" -> ".join(c) for c in cycles)


def test_the_walk_sees_function_local_type_checking_and_relative_imports():
    source = (
        "from typing import TYPE_CHECKING\n"
        "if TYPE_CHECKING:\n"
        "    from hqp_env.world import World\n"
        "def f():\n"
        "    from hqp_env.control import controller\n"
        "    from . import rows\n"
    )
    found = imported_modules(source, "hqp_env.control")
    assert {"hqp_env.world", "hqp_env.control.controller", "hqp_env.control.rows"} <= found


@pytest.mark.parametrize("package", sorted(ALLOWED))
def test_each_package_says_its_layer_and_what_it_may_import(package):
    doc = ast.get_docstring(ast.parse((ROOT / package / "__init__.py").read_text()))
    assert doc is not None and doc.startswith("Layer ") and "May import" in doc, package
