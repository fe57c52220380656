"""The floors of docs/ARCHITECTURE.md, read from the code's own import statements.

Every import counts — at module level, inside a function, or under ``TYPE_CHECKING`` —
so a cycle cannot be hidden by deferring one side of it.
"""

from __future__ import annotations

import ast
from graphlib import CycleError, TopologicalSorter
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def _module(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imported(path: Path) -> set[str]:
    """Every dotted name the file imports: ``a.b`` and, for ``from a.b import c``, ``a.b.c``."""
    name = _module(path)
    package = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = package[: len(package) - node.level + 1] if node.level else []
            module = ".".join([*base, *([node.module] if node.module else [])])
            out.add(module)
            out.update(f"{module}.{alias.name}" for alias in node.names)
    return out


def _graph(*packages: str) -> dict[str, set[str]]:
    """module → the modules of ``packages`` it imports (names resolved to the deepest module)."""
    files = {_module(p): p for pkg in packages for p in (ROOT / pkg).rglob("*.py")}
    graph = {}
    for module, path in files.items():
        targets = set()
        for name in _imported(path):
            while name and name not in files:
                name = name.rpartition(".")[0]
            if name and name != module:
                targets.add(name)
        graph[module] = targets
    return graph


def test_engine_and_schemas_have_no_import_cycles():
    graph = _graph("engine", "schemas")
    assert len(graph) > 50  # the walk found the packages
    try:
        TopologicalSorter(graph).prepare()
    except CycleError as err:
        pytest.fail("import cycle: " + " → ".join(err.args[1]))


@pytest.mark.parametrize(("package", "forbidden"), [
    ("engine", ("service",)),
    ("schemas", ("engine", "service")),
])
def test_each_floor_imports_only_the_floors_below(package, forbidden):
    wrong = sorted(
        f"{_module(path)} imports {name}"
        for path in (ROOT / package).rglob("*.py")
        for name in _imported(path)
        if name.split(".")[0] in forbidden
    )
    assert wrong == []
