"""TOML text of plain data (tables, lists, numbers, text, booleans) and the line of each key.

Python reads TOML with the standard :mod:`tomllib` but writes none, and ``tomllib`` tells no
line for a value; this module does both for the files of :mod:`lcp_control.experiment.definition`.
Numbers are written by ``repr``, so a float read back is the float written, bit for bit.
"""

from __future__ import annotations

import json
import math
import re
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from lcp_control.core.exceptions import ParameterError

_BARE = re.compile(r"^[A-Za-z0-9_-]+$")


def key_text(key: str) -> str:
    return key if _BARE.match(key) else json.dumps(key, ensure_ascii=False)


def value_text(value: Any) -> str:
    """One TOML value: a boolean, integer, float (exact ``repr``; ``inf``, ``nan``), string
    or a list of them."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(value_text(v) for v in value) + "]"
    if isinstance(value, Mapping):
        return "{" + ", ".join(f"{key_text(k)} = {value_text(v)}" for k, v in value.items()) + "}"
    raise TypeError(f"no TOML form for {value!r}")


def dumps(data: Mapping[str, Any], *, header: str = "") -> str:
    """The TOML text of nested tables ``data``: each table's values, then its tables."""
    lines = [f"# {line}".rstrip() for line in header.splitlines()]
    if lines:
        lines.append("")
    _table(data, [], lines)
    return "\n".join(lines).strip("\n") + "\n"


def _table(data: Mapping[str, Any], path: list[str], lines: list[str]) -> None:
    scalars = {k: v for k, v in data.items() if not isinstance(v, Mapping)}
    tables = {k: v for k, v in data.items() if isinstance(v, Mapping)}
    if path and (scalars or not tables):
        lines.append("")
        lines.append("[" + ".".join(key_text(p) for p in path) + "]")
    for key, value in scalars.items():
        lines.append(f"{key_text(key)} = {value_text(value)}")
    for key, value in tables.items():
        _table(value, [*path, key], lines)


def key_lines(text: str) -> dict[str, int]:
    """The line (from 1) of each dotted key and table header of a TOML text (values inside
    inline tables and multi-line arrays take their key's line)."""
    lines: dict[str, int] = {}
    prefix = ""
    depth = 0  # open brackets of a multi-line value
    for number, raw in enumerate(text.splitlines(), start=1):
        line = _uncomment(raw).strip()
        if depth:
            depth += line.count("[") - line.count("]")
            continue
        if not line:
            continue
        header = re.match(r"^\[\[?\s*([^\]]+?)\s*\]\]?$", line)
        if header:
            prefix = ".".join(_unquote(p) for p in _split_key(header.group(1)))
            lines.setdefault(prefix, number)
            continue
        key, sep, rest = line.partition("=")
        if not sep:
            continue
        name = ".".join(_unquote(p) for p in _split_key(key.strip()))
        full = f"{prefix}.{name}" if prefix else name
        lines.setdefault(full, number)
        depth = max(0, rest.count("[") - rest.count("]"))
    return lines


def _uncomment(line: str) -> str:
    quote = None
    for i, char in enumerate(line):
        if quote:
            if char == quote and line[i - 1] != "\\":
                quote = None
        elif char in "\"'":
            quote = char
        elif char == "#":
            return line[:i]
    return line


def _split_key(key: str) -> list[str]:
    return [p.strip() for p in re.findall(r'"[^"]*"|\'[^\']*\'|[^.]+', key)]


def _unquote(part: str) -> str:
    if len(part) >= 2 and part[0] == part[-1] and part[0] in "\"'":
        return part[1:-1]
    return part


def read(path: str | Path) -> tuple[dict, dict[str, int], str]:
    """(tables, line of each key, the text) of the TOML file ``path``.

    Raises:
        ParameterError: the file is missing, unreadable or not TOML, naming the file and,
            for a syntax error, its line.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ParameterError(f"{path}: no such file") from None
    except (OSError, UnicodeDecodeError) as error:
        raise ParameterError(f"{path}: cannot be read ({error})") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ParameterError(f"{path}: not a TOML file: {error}") from None
    return data, key_lines(text), text
