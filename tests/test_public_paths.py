"""The examples and the documentation pages import public paths only.

Public means: a name of ``lcp_control.__all__``, or a module listed in the API reference's
Modules page (``docs/api/modules.rst``) and the names it has that do not start with ``_``.
A user who copies an example never leans on an internal module, and the reference documents
every path the examples show.
"""

from __future__ import annotations

import ast
import functools
import importlib
import re

import pytest
from docs_text import DOCS, ROOT, pages

import lcp_control

MODULES_PAGE = DOCS / "api" / "modules.rst"


def public_modules() -> set[str]:
    """The modules the Modules page lists."""
    text = MODULES_PAGE.read_text(encoding="utf-8")
    return set(re.findall(r"^\s+(lcp_control(?:\.\w+)+)\s*$", text, flags=re.MULTILINE))


def page_code(text: str) -> str:
    """The Python of a page's code cells and ``python`` blocks, one after the other (without
    the cells' options and IPython's ``%`` and ``!`` lines)."""
    cells = re.findall(r"^```(?:\{code-cell\}[^\n]*|python)\n(.*?)^```", text,
                       flags=re.MULTILINE | re.DOTALL)
    skipped = (":", "%", "!")
    return "\n".join("\n".join(line for line in cell.splitlines() if not line.startswith(skipped))
                     for cell in cells)


def private_imports(source: str, modules: set[str]) -> list[str]:
    """The imports of ``source`` that reach past the public paths."""
    found = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found += [a.name for a in node.names if a.name.startswith("lcp_control.")
                      and a.name not in modules]
        elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("lcp_control"):
            for alias in node.names:
                name, module = alias.name, node.module
                if f"{module}.{name}" in modules:
                    continue  # a listed module, by its package
                if module == "lcp_control":
                    if name not in lcp_control.__all__:
                        found.append(f"{module}.{name}")
                elif module not in modules or name.startswith("_"):
                    found.append(f"{module}.{name}")
                elif not hasattr(importlib.import_module(module), name):
                    found.append(f"{module}.{name} (no such name)")
    return found


@functools.cache
def sources() -> dict[str, str]:
    found = {f"examples/{p.name}": p.read_text(encoding="utf-8")
             for p in sorted((ROOT / "examples").glob("*.py"))}
    found.update({f"docs/{name}": page_code(text) for name, text in pages().items()})
    found["README.md"] = page_code((ROOT / "README.md").read_text(encoding="utf-8"))
    return found


@pytest.mark.parametrize("name", sorted(sources()))
def test_imports_are_public(name: str) -> None:
    private = private_imports(sources()[name], public_modules())
    assert not private, (f"{name} imports {', '.join(private)}: import it from lcp_control, or "
                         f"list its module in {MODULES_PAGE.relative_to(ROOT)}")


def test_every_listed_module_imports_and_says_what_it_is() -> None:
    modules = public_modules()
    assert "lcp_control.study.report" in modules
    for name in sorted(modules):
        module = importlib.import_module(name)
        assert (module.__doc__ or "").strip(), f"{name} has no docstring for its page"


def test_the_check_refuses_an_internal_path() -> None:
    modules = public_modules()
    assert private_imports("from lcp_control.experiment.stages import build_run", modules) == [
        "lcp_control.experiment.stages.build_run"]
    assert private_imports("from lcp_control import _moved", modules) == [
        "lcp_control._moved"]
    assert private_imports("from lcp_control.study.report import _cell", modules) == [
        "lcp_control.study.report._cell"]
    assert private_imports("from lcp_control import simulate_batch, study\n"
                           "from lcp_control.study import report", modules) == []
