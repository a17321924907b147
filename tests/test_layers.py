"""The package's import graph: no cycle, and no module imports a layer above its own.

Every ``import`` and ``from ... import`` of every module of ``lcp_control`` counts, including
the ones inside functions (lazy imports are still dependencies). Data flows one way:

    foundation → physics → control → simulation → presentation → composition → studies

A new module must be given a layer here, so the table stays the package's map.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import lcp_control

PACKAGE = Path(lcp_control.__file__).parent

LAYERS: dict[str, tuple[str, ...]] = {
    "foundation": ("exceptions", "metrics", "_engine", "linalg", "model_spec", "trajectories",
                   "import_paths", "paths", "result", "result_file", "files", "time_grid",
                   "bases", "bases.*", "urdf", "urdf.*", "robots", "study.sizes", "units",
                   "text_numbers", "typed", "toml_text", "changes_text"),
    "physics": ("robot", "validation", "motors", "loading", "variations", "sensing",
                "disturbances", "drive", "plant", "feasibility", "placement"),
    "control": ("controllers", "controllers.*", "baselines", "law_registry", "scenario_grid"),
    "simulation": ("engine", "simulator"),
    "presentation": ("plotting", "viewer"),
    "composition": ("experiment", "run", "stages", "arms", "scenarios", "sweeps", "montecarlo"),
    "studies": ("study", "study.design", "study.plan", "study.execution", "study.folder",
                "study.results", "study.ensemble", "study.workers", "study.oneliners",
                "study.replot",
                "study.figures", "study.run", "maps", "report", "bench", "scorecard",
                "scorecard.*"),
}
ORDER = list(LAYERS)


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
    for layer, members in LAYERS.items():
        for member in members:
            if name == member or (member.endswith(".*") and name.startswith(member[:-1])):
                return layer
    raise AssertionError(f"module lcp_control.{name} has no layer in tests/test_layers.py")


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
    assert "plotting" in GRAPH["montecarlo"]  # figure() imports it inside the function
    assert "_engine" in GRAPH["linalg"]
    assert "controllers.controller" in GRAPH["engine"]


@pytest.mark.parametrize("name", sorted(MODULES))
def test_no_module_imports_a_higher_layer(name):
    mine = ORDER.index(_layer(name))
    upward = sorted(d for d in GRAPH[name] if ORDER.index(_layer(d)) > mine)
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
    monkeypatch.setitem(GRAPH, "engine", GRAPH["engine"] | {"simulator"})
    with pytest.raises(AssertionError, match="import cycles"):
        test_no_import_cycle()


def test_the_layer_check_finds_a_planted_upward_import(monkeypatch):
    """robot (physics) importing study.plan (studies) fails the check."""
    monkeypatch.setitem(GRAPH, "robot", GRAPH["robot"] | {"study.plan"})
    with pytest.raises(AssertionError, match="imports higher layers"):
        test_no_module_imports_a_higher_layer("robot")
