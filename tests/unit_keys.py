"""A check shared by the tests of result files: every number must say its unit."""

from __future__ import annotations

import numbers

from lcp_control.core.units import unit_of


def missing_units(document) -> set[str]:
    """Paths of the numbers (or lists of numbers) in a JSON document whose key has no unit:
    neither a unit suffix nor an entry of :data:`lcp_control.core.units.UNITS` (or ``WITHIN``),
    nor, for a field of the experiment, an entry of the document's ``units.experiment`` (the
    field's unit from its class's docstring,
    :func:`lcp_control.experiment.definition.field_units`)."""
    fields = document.get("units", {}).get("experiment", {}) if isinstance(document, dict) \
        else {}
    return {"/".join(path) for key, path in _numeric_keys(document)
            if unit_of(key, path[:-1]) is None and _field(path) not in fields
            and key not in fields}  # a swept field's column, by its dotted name


def _field(path: tuple[str, ...]) -> str | None:
    """The dotted field of a path under ``experiment``, else None."""
    if "experiment" not in path:
        return None
    return ".".join(path[path.index("experiment") + 1:])


def _numeric_keys(document, path=()):
    """(key, path) of every number, or list of numbers, in a JSON document."""
    if isinstance(document, dict):
        for key, value in document.items():
            if key == "units":
                continue
            if _is_number(value) or (isinstance(value, list) and value
                                     and all(_is_number(v) for v in value)):
                yield key, path + (key,)
            else:
                yield from _numeric_keys(value, path + (key,))
    elif isinstance(document, list):
        for item in document:
            yield from _numeric_keys(item, path + ("[]",))


def _is_number(value) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool)
