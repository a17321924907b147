"""Read the package's plain-text docstrings as reST without changing what they say.

The docstrings write mathematics in plain text: ``|v| ≤ v_max`` for an absolute value, and
signatures such as ``factory(nominal, kp, **parameters)``. reST would take ``|v|`` for a
substitution and ``**parameters`` for the start of bold text, and fail. Before autodoc renders a
docstring this escapes exactly those two forms (outside ``inline literals``, and not in a table
row); everything else is read as written.

A constant such as ``lcp_control.PAPER_MOTOR`` has no docstring of its own: autodoc would show
its class's docstring, fields and all, a second time. Its page shows the ``#:`` comment above
its assignment in the module that defines it instead.
"""

from __future__ import annotations

import re
import sys

from sphinx.application import Sphinx
from sphinx.pycode import ModuleAnalyzer

#: ``|x|`` with no space inside the bars and no word or bar around them: an absolute value.
ABSOLUTE = re.compile(r"(?<![\w|\\`])\|(?=[^\s|])([^|`\n]*?[^\s|\\])\|(?![\w|`])")
#: ``**name`` or ``*name`` of a signature, after ``(``, ``,`` or a space, not closed later.
STARRED = re.compile(r"(?<=[(,\s])(\*\*?)(?=[A-Za-z_]\w*(?:[),=\]\s]|$))(?![^*\n]*\*)")
LITERAL = re.compile(r"(``.*?``)")


def escape_line(line: str) -> str:
    """``line`` with its absolute values and starred names escaped, literals untouched."""
    stripped = line.strip()
    if stripped.startswith(("+-", "+=", "| ")) or (stripped[:1] == "|" == stripped[-1:]
                                                   and stripped.count("|") > 2):
        return line  # a reST table row or a line block
    parts = LITERAL.split(line)
    for k in range(0, len(parts), 2):  # the parts outside ``...``
        text = ABSOLUTE.sub(lambda m: rf"\|{m[1]}\|", parts[k])
        parts[k] = STARRED.sub(lambda m: "\\*" * len(m[1]), text)
    return "".join(parts)


def constant_comment(name: str, obj: object) -> list[str] | None:
    """The ``#:`` comment above the assignment of the package's constant ``obj`` (None if none)."""
    attribute = name.rpartition(".")[2]
    for module_name, module in sorted(sys.modules.items()):
        if not module_name.startswith("lcp_control."):
            continue
        if getattr(module, attribute, None) is not obj:
            continue
        try:
            comments = ModuleAnalyzer.for_module(module_name).find_attr_docs()
        except Exception:  # a compiled module has no source to read
            continue
        if ("", attribute) in comments:
            return list(comments["", attribute])
    return None


def escape_docstring(app, what, name, obj, options, lines: list[str]) -> None:
    if what == "data":
        lines[:] = constant_comment(name, obj) or lines
    lines[:] = [escape_line(line) for line in lines]


def setup(app: Sphinx) -> dict:
    app.connect("autodoc-process-docstring", escape_docstring)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
