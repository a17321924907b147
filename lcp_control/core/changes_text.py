"""``FIELD=VALUE`` words of the command line (``lcp-bench --set``) as dotted changes.

Each VALUE is read as TOML (``0.05``, ``true``, ``[1, 2]``, ``"text"``, ``inf``), else kept
as the text itself; ``none`` stays the text ``"none"``, which the typed experiment reads as
None (:mod:`lcp_control.core.typed`).
"""

from __future__ import annotations

import tomllib
from collections.abc import Sequence
from typing import Any

from lcp_control.core.exceptions import ParameterError


def parse_value(text: str) -> Any:
    """A ``--set`` value: TOML (``0.05``, ``true``, ``[1, 2]``, ``"text"``, ``inf``), else
    the text itself; ``none`` is None."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def parse_changes(tokens: Sequence[str]) -> dict[str, Any]:
    """``FIELD=VALUE`` tokens of ``--set`` → dotted changes; a field given twice is refused."""
    changes: dict[str, Any] = {}
    for token in tokens:
        name, sep, text = str(token).partition("=")
        name = name.strip()
        if not sep or not name:
            raise ParameterError(f"--set {token!r}: expected FIELD=VALUE, e.g. "
                                 f"plant.drive.friction.coulomb=0.05")
        if name in changes:
            raise ParameterError(f"--set {name}: given twice")
        changes[name] = parse_value(text.strip())
    return changes
