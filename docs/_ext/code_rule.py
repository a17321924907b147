"""Code in the pages runs: a Python block of a Markdown page must be a ``{code-cell}``.

myst-nb executes the ``{code-cell} python`` blocks of every ``.md`` page during the build. A
plain fenced block (```` ```python ````, ```` ```pycon ````, ``{code-block} python``, a
``>>>`` prompt, ...) would be shown without ever running, so this extension refuses it: each one
is a warning naming the page and line, and the build's ``-W`` makes it an error. Blocks of
other languages (``console``, ``toml``, ``text``) are shown as they are.

myst-nb reads a Markdown page as a notebook, and so runs its cells, only when the page's top
matter says ``file_format: mystnb``; a page with code cells and without it would fail the build
("unexpected code-cell"). Such a page is read with that top matter and the ``python3`` kernel
added, so a page need not repeat them.
"""

from __future__ import annotations

from docutils import nodes
from sphinx.application import Sphinx
from sphinx.util import logging

logger = logging.getLogger(__name__)

#: The languages a Python block is written in.
PYTHON = {"python", "python3", "py", "py3", "pycon", "ipython", "ipython3"}


def _in_code_cell(node: nodes.Node) -> bool:
    """Whether ``node`` belongs to a cell myst-nb executed (its source or its output)."""
    parent = node.parent
    while parent is not None:
        if isinstance(parent, nodes.container) and parent.get("nb_element"):
            return True
        parent = parent.parent
    return False


def check_code_blocks(app: Sphinx, doctree: nodes.document) -> None:
    source = app.env.doc2path(app.env.docname)
    if not str(source).endswith(".md"):
        return
    for block in doctree.findall(nodes.literal_block):
        if _in_code_cell(block):
            continue
        language = (block.get("language") or "").lower()
        if language in PYTHON or block.astext().lstrip().startswith(">>>"):
            logger.warning(
                "a Python block that the build does not run (language %r); write it as a "
                "```{code-cell} python``` block so that it is executed", language or "none",
                location=block, type="lcp", subtype="unexecuted_code")


#: What a page with code cells is read with when its top matter does not say it.
NOTEBOOK = ("file_format: mystnb\n"
            "kernelspec:\n  name: python3\n  display_name: Python 3\n")


def read_as_notebook(app: Sphinx, docname: str, source: list[str]) -> None:
    from myst_nb.core.read import is_myst_markdown_notebook

    text = source[0]
    if not str(app.env.doc2path(docname)).endswith(".md") or "{code-cell}" not in text:
        return
    if is_myst_markdown_notebook(text):
        return
    if text.startswith("---\n"):  # a top matter of its own: add the two keys to it
        source[0] = "---\n" + NOTEBOOK + text[len("---\n"):]
    else:
        source[0] = "---\n" + NOTEBOOK + "---\n" + text


def setup(app: Sphinx) -> dict:
    app.connect("source-read", read_as_notebook)
    app.connect("doctree-read", check_code_blocks)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
