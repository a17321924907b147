"""The package's import graph: no cycle, and no module imports a layer above its own.

A module's layer is its folder under ``lcp_control/``; the folders, lowest first:

    core → model → paths → control → sim → present → experiment → study → scorecard → cli

A module may import modules of its own folder and of the folders below it, never above. The
compiled engine ``lcp_control._engine`` sits under every folder; the package's own
``__init__`` (the public face) and ``_moved`` (the old paths, kept for one release) sit above
them all. Every ``import`` and ``from ... import`` counts, including the ones inside functions
(lazy imports are still dependencies).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import lcp_control

PACKAGE = Path(lcp_control.__file__).parent

#: The folders of the package, lowest first.
ORDER = ["core", "model", "paths", "control", "sim", "present", "experiment", "study",
         "scorecard", "cli"]
#: Top-level modules outside the folders: below them all, or above them all.
BELOW, ABOVE = ("_engine",), ("_moved", "robots")


def _modules() -> dict[str, Path]:
    modules = {}
    for path in PACKAGE.rglob("*.py"):
        parts = path.relative_to(PACKAGE).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        if name:  # the package's own __init__ is the public API, above every layer
            modules[name] = path
    return modules


MODULES = _modules()


def _layer(name: str) -> str:
    """The folder of ``lcp_control.<name>`` (its first component), or where it sits outside."""
    top = name.split(".")[0]
    if top in ORDER or top in BELOW or top in ABOVE:
        return top
    raise AssertionError(f"module lcp_control.{name} is in no layer folder: move it into one of "
                         f"{ORDER} (tests/test_layers.py)")


def _rank(layer: str) -> int:
    if layer in BELOW:
        return -1
    if layer in ABOVE:
        return len(ORDER)
    return ORDER.index(layer)


def _known(target: str) -> bool:
    inner = target.removeprefix("lcp_control.")
    return inner in MODULES or inner == "_engine"


def _imports(name: str) -> set[str]:
    """The package's modules that ``name`` imports, anywhere in its text."""
    path = MODULES[name]
    package = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - node.level + 1]
                module = ".".join(["lcp_control", *base, *([node.module] if node.module else [])])
            else:
                module = node.module or ""
            # `from package import module` names the module; `from module import name` the module
            targets = [f"{module}.{a.name}" if _known(f"{module}.{a.name}") else module
                       for a in node.names]
        else:
            continue
        for target in targets:
            if not target.startswith("lcp_control."):
                continue
            if _known(target):
                found.add(target.removeprefix("lcp_control."))
    found.discard(name)
    return found


GRAPH = {name: _imports(name) for name in MODULES}


def test_every_module_has_a_layer():
    for name in MODULES:
        _layer(name)


def test_the_graph_sees_lazy_and_relative_imports():
    """The parser finds what it must: a function-level import and ``from . import _engine``."""
    assert "present.plots" in GRAPH["study.montecarlo"]  # figure() imports it inside the function
    assert "_engine" in GRAPH["core.linalg"]
    assert "control.law" in GRAPH["sim.engine"]


@pytest.mark.parametrize("name", sorted(MODULES))
def test_no_module_imports_a_higher_layer(name):
    mine = _rank(_layer(name))
    upward = sorted(d for d in GRAPH[name] if _rank(_layer(d)) > mine)
    assert not upward, (f"lcp_control.{name} ({_layer(name)}) imports higher layers: "
                        f"{[(d, _layer(d)) for d in upward]}")


def test_no_import_cycle():
    """Tarjan's strongly connected components of the import graph are all single modules."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    cycles: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in GRAPH[v]:
            if w not in GRAPH:
                continue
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
                cycles.append(sorted(component))

    for v in GRAPH:
        if v not in index:
            visit(v)
    assert not cycles, f"import cycles: {cycles}"


def test_the_cycle_check_finds_a_planted_cycle(monkeypatch):
    """A graph with a → b → a fails the check (so the check above can fail)."""
    monkeypatch.setitem(GRAPH, "sim.engine", GRAPH["sim.engine"] | {"sim.simulator"})
    with pytest.raises(AssertionError, match="import cycles"):
        test_no_import_cycle()


def test_the_layer_check_finds_a_planted_upward_import(monkeypatch):
    """model.robot importing study.plan fails the check."""
    monkeypatch.setitem(GRAPH, "model.robot", GRAPH["model.robot"] | {"study.plan"})
    with pytest.raises(AssertionError, match="imports higher layers"):
        test_no_module_imports_a_higher_layer("model.robot")


def test_a_module_outside_the_folders_is_refused():
    """A new flat module, lcp_control/helpers.py, has no layer."""
    with pytest.raises(AssertionError, match="in no layer folder"):
        _layer("helpers")


def test_the_folders_are_the_package():
    """Every folder of lcp_control/ with Python in it is a layer, or the shipped arms
    (``robots/``, which the installed package holds as ``lcp_control.robots``)."""
    folders = {p.name for p in PACKAGE.iterdir() if p.is_dir() and any(p.rglob("*.py"))}
    assert folders <= set(ORDER) | {"robots"}, folders - set(ORDER) - {"robots"}
    assert set(ORDER) <= folders
