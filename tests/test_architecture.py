"""The structure the code promises: which packages and rooms may import which, and no
import cycles. Read from the source with ``ast`` (every import, also those inside
functions and under ``TYPE_CHECKING``), so a lazy import cannot hide a dependency.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("engine", "schemas", "service")


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for pkg in PACKAGES for p in sorted((ROOT / pkg).rglob("*.py"))}


MODULES = _modules()


def _resolve(module: str, node: ast.ImportFrom) -> str:
    if not node.level:
        return node.module or ""
    base = module.split(".")
    is_package = MODULES[module].name == "__init__.py"
    base = base[: len(base) - node.level + (1 if is_package else 0)]
    return ".".join([*base, node.module] if node.module else base)


def _ours(name: str) -> str | None:
    """The module of ours that an imported name lives in (the longest known prefix)."""
    parts = name.split(".")
    for n in range(len(parts), 0, -1):
        candidate = ".".join(parts[:n])
        if candidate in MODULES:
            return candidate
    return None


def imports(module: str, top_level_only: bool = False) -> set[str]:
    """Our modules that ``module`` imports (``from p import m`` counts ``p.m`` when it is
    a module)."""
    tree = ast.parse(MODULES[module].read_text(encoding="utf-8"))
    nodes = tree.body if top_level_only else list(ast.walk(tree))
    out: set[str] = set()
    for node in nodes:
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = _resolve(module, node)
            names = [f"{base}.{a.name}" for a in node.names] + [base]
        else:
            continue
        out |= {m for m in map(_ours, names) if m is not None and m != module}
    return out


#: Who may not import whom: (importer prefix, forbidden prefixes, why).
RULES = [
    ("schemas", ("engine", "service"), "the schemas are the contract, below both"),
    ("engine", ("service",), "the engine runs without the service"),
    ("service.storage", ("service.api", "service.rendering", "service.jobs", "service.cli"),
     "storage is the bottom room"),
    ("service.rendering", ("service.api", "service.cli", "service.storage.store",
                           "service.storage.db"),
     "workers never open the database or answer HTTP"),
    ("service.jobs", ("service.api", "service.cli"), "jobs run without HTTP"),
    ("service.api", ("service.cli",), "the API does not reach into the command line"),
    ("service.cli", ("service.api",), "the command line starts the app, not its routes"),
]
SHARED = ("service.settings", "service.kinds", "service.grid_limit",
          "service.problem_documents", "service.lifeline")


@pytest.mark.parametrize(("importer", "forbidden", "why"), RULES, ids=[r[0] for r in RULES])
def test_rooms_import_only_what_they_should(importer, forbidden, why):
    bad = sorted(
        f"{m} → {dep}" for m in MODULES if m == importer or m.startswith(importer + ".")
        for dep in imports(m) if any(dep == f or dep.startswith(f + ".") for f in forbidden)
    )
    assert not bad, f"{why}: {bad}"


def test_the_shared_service_modules_import_no_room_above_them():
    rooms = ("service.api", "service.cli", "service.jobs")
    bad = sorted(f"{m} → {dep}" for m in SHARED for dep in imports(m)
                 if any(dep == r or dep.startswith(r + ".") for r in rooms))
    assert not bad, bad


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan's algorithm)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_no_import_cycles():
    # Every import counts, lazy ones too, except a package's own __init__ re-exporting
    # its modules (the package is not a module of its own concept).
    graph = {m: {d for d in imports(m) if not (MODULES[d].name == "__init__.py"
                                                 and m.startswith(d + "."))}
             for m in MODULES}
    graph = {m: {d for d in deps if not (MODULES[m].name == "__init__.py"
                                         and d.startswith(m + "."))}
             for m, deps in graph.items()}
    assert _cycles(graph) == []


def test_the_checker_sees_a_cycle_and_a_lazy_import():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert "service.rendering.engine_problems" in imports("service.rendering.worker_main")
