"""Objects named by an import path ``"package.module:Attribute"``: a path function, a law.

One reader of the form for every place that takes one (``path.shape = "mypaths:spiral"``,
``lcp-bench --law mylaws:fixed_bound``), so each failure reads the same wherever it happens: a
malformed name, a module that is not on the import path, a module that fails while importing,
a missing attribute (listing the module's public callables), an attribute that is not callable.
Every message is one line naming what was asked for, what was tried and what was expected.
"""

from __future__ import annotations

import difflib
import functools
import hashlib
import importlib
import re
import sys
from collections.abc import Callable
from pathlib import Path

from lcp_control.core.exceptions import LcpError, ParameterError, _listing

#: ``module.sub:attribute.inner``: dotted identifiers on both sides of one colon.
IMPORT_PATH = re.compile(r"[A-Za-z_]\w*(\.[A-Za-z_]\w*)*:[A-Za-z_]\w*(\.[A-Za-z_]\w*)*")


def is_import_path(text: str) -> bool:
    """Whether ``text`` has the form ``"module:attribute"`` (nothing is imported)."""
    return IMPORT_PATH.fullmatch(text) is not None


def import_callable(
    name: str,
    what: str,
    *,
    expected: str,
    example: str,
    form: str = "MODULE:FUNCTION",
    error: type[LcpError] = ParameterError,
) -> Callable:
    """The callable that the import path ``name`` (``"module:attribute"``) names.

    Args:
        name: The import path.
        what: What the callable is to the caller, first in every message ("path function",
            "law").
        expected: What a non-callable attribute should have been ("a function").
        example: An import path of the right form, for the message on a malformed name.
        form: How that message writes the form.
        error: The exception raised.

    Raises:
        error: a malformed name, a module that does not exist or fails while importing (the
            first line of its exception), a missing attribute (listing the module's public
            callables) or one that is not callable.
    """
    if not is_import_path(name):
        raise error(f"{what} {name!r}: expected {form}, e.g. {example!r}")
    module_name, _, attribute = name.partition(":")
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        if exc.name is None or not (module_name + ".").startswith(exc.name + "."):
            raise error(f"{what} {name!r}: importing module {module_name!r} failed: "
                        f"{_first_line(exc)}") from None
        raise error(f"{what} {name!r}: no module named {exc.name!r} on the "
                    f"import path") from None
    except Exception as exc:  # the module exists and fails: say so in one line
        raise error(f"{what} {name!r}: importing module {module_name!r} failed: "
                    f"{_first_line(exc)}") from None
    try:
        found = functools.reduce(getattr, attribute.split("."), module)
    except AttributeError:
        available = [n for n, v in vars(module).items() if callable(v) and not n.startswith("_")]
        close = difflib.get_close_matches(attribute, available, n=3)
        hint = f" Did you mean {' or '.join(repr(c) for c in close)}?" if close else ""
        raise error(f"{what} {name!r}: module {module_name!r} has no "
                    f"{attribute!r}.{hint} Available callables: {_listing(available)}"
                    ) from None
    if not callable(found):
        raise error(f"{what} {name!r} is a {type(found).__name__}, not {expected}")
    return found


def source_sha256(obj: object) -> str | None:
    """The hex SHA-256 of the source file of the module defining ``obj`` (None without one),
    so a result file says which version of a user's code made it."""
    module = sys.modules.get(getattr(obj, "__module__", "") or "")
    source = getattr(module, "__file__", None)
    if not source or not Path(source).is_file():
        return None
    return hashlib.sha256(Path(source).read_bytes()).hexdigest()


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0]}" if text else type(exc).__name__
