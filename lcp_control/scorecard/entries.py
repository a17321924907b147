"""The laws a scorecard compares: each entry a law by name with its parameters.

An entry is written ``NAME`` or ``NAME(KEY=VALUE, ...)`` (``fixed-bound(rho=2)``,
``legendre(gamma=1e4, terms=13)``, ``mypkg.laws:MyLaw(gain=0.5)``), each VALUE read as TOML
(``2`` an int, ``2.0`` a float, ``true``, ``'text'``, else a bare text), or ``NAME`` followed
on the command line by ``--set law.KEY=VALUE`` for that entry. So ρ = 2 and ρ = 5 V of the
fixed-bound law are two entries, ``--law 'fixed-bound(rho=2)' --law 'fixed-bound(rho=5)'``.
NAME is a law of :mod:`lcp_control.control.registry`: built in, registered, or an import path.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any

from lcp_control.control.registry import RegisteredLaw, parameters_text, resolve_law
from lcp_control.core.changes_text import parse_value
from lcp_control.core.exceptions import ParameterError

_ENTRY = re.compile(r"^\s*([^()\s]+)\s*(?:\((.*)\))?\s*$", re.DOTALL)


@dataclass(frozen=True)
class LawEntry:
    """One law of the scorecard: its registry name and the parameters it is given.

    Attributes:
        name: The law's name in the registry (``fixed-bound``, ``mypkg.laws:MyLaw``).
        parameters: Its parameters by name, in its own units (``law.parameters``).
    """

    name: str
    parameters: dict[str, Any] = field(default_factory=dict)

    @property
    def law(self) -> RegisteredLaw:
        return resolve_law(self.name)

    @property
    def label(self) -> str:
        """``fixed-bound(rho=2)``: the name with its parameters, as tables show it."""
        return self.name + parameters_text(self.parameters)

    def changes(self) -> dict[str, Any]:
        """The dotted changes of the experiment that make it run this law (exact model)."""
        return {"law.name": self.name, "law.parameters": dict(self.parameters)}


def parse_entry(text: str, extra: dict[str, Any] | None = None) -> LawEntry:
    """The entry of ``NAME`` or ``NAME(KEY=VALUE, ...)``, with ``extra`` parameters (from
    ``--set law.KEY=VALUE``) added; the law is resolved and its parameters checked.

    Raises:
        ParameterError: a malformed entry, a parameter given twice, or one the law refuses.
        LawNotFoundError, LawError: no such law.
    """
    match = _ENTRY.match(text)
    if not match:
        raise ParameterError(f"--law {text!r}: expected NAME or NAME(KEY=VALUE, ...), e.g. "
                             f"fixed-bound(rho=2)")
    name, inside = match.group(1), match.group(2)
    parameters: dict[str, Any] = {}
    for item in _split(inside or ""):
        key, sep, value = item.partition("=")
        key = key.strip()
        if not sep or not key.isidentifier():
            raise ParameterError(f"--law {text!r}: {item.strip()!r} is not KEY=VALUE")
        if key in parameters:
            raise ParameterError(f"--law {text!r}: {key} given twice")
        parameters[key] = parse_value(value.strip())
    for key, value in (extra or {}).items():
        if key in parameters:
            raise ParameterError(f"--law {text!r} --set law.{key}: {key} given twice")
        parameters[key] = value
    entry = LawEntry(name, parameters)
    entry.law.check_parameters(parameters)
    return entry


def _split(text: str) -> list[str]:
    """``a=1, b=[1, 2], c='x,y'`` → its items, commas inside brackets and quotes kept."""
    items, depth, quote, start = [], 0, None, 0
    for k, char in enumerate(text):
        if quote:
            quote = None if char == quote else quote
        elif char in "\"'":
            quote = char
        elif char in "[{":
            depth += 1
        elif char in "]}":
            depth -= 1
        elif char == "," and depth == 0:
            items.append(text[start:k])
            start = k + 1
    items.append(text[start:])
    return [item for item in items if item.strip()]
