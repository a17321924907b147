"""The "[docs]" links of the highlighted sources reach the modules' pages too.

``sphinx.ext.viewcode`` writes each source module's page with its links back to where each of
its objects is documented, but it builds every anchor of one source module from one module
name: the first it saw the module's objects documented under. The top-level names are
documented as ``lcp_control.<name>`` (the API reference), and the other public names of the
same source module as ``lcp_control.<module>.<name>`` (the Modules page), so viewcode anchors
the second kind as ``lcp_control.<name>`` as well. This gives every object signature on a
module's page that second id, so both kinds of link land on their object. And a type alias
(``Sweep = tuple[...]``) is looked for in the module that defines it, not in ``builtins``.
"""

from __future__ import annotations

import importlib

from docutils import nodes
from sphinx import addnodes
from sphinx.application import Sphinx

#: The folder of the reference's generated pages, and the package's top-level name.
GENERATED, PACKAGE = "api/generated/", "lcp_control"


def add_top_level_ids(app: Sphinx, doctree: nodes.document) -> None:
    if not app.env.docname.startswith(GENERATED + PACKAGE + "."):
        return
    for signature in doctree.findall(addnodes.desc_signature):
        module, fullname = signature.get("module"), signature.get("fullname")
        if not module or module == PACKAGE or not fullname:
            continue
        alias = f"{PACKAGE}.{fullname}"
        if alias not in signature["ids"]:
            signature["ids"].append(alias)


def own_module(app: Sphinx, modname: str, attribute: str) -> str | None:
    """The module whose source holds ``modname.attribute``: the package's own module for an
    object whose ``__module__`` lies outside the package (a type alias), else None (viewcode
    then follows ``__module__`` itself)."""
    try:
        value = importlib.import_module(modname)
        for part in attribute.split("."):
            value = getattr(value, part)
    except (ImportError, AttributeError):
        return None
    home = getattr(value, "__module__", None)
    if isinstance(home, str) and not home.startswith(PACKAGE) and modname.startswith(PACKAGE):
        return modname
    return None


def setup(app: Sphinx) -> dict:
    app.connect("doctree-read", add_top_level_ids)
    app.connect("viewcode-follow-imported", own_module)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
