"""Typed trees of frozen dataclasses, read from and written to plain data by dotted name.

An experiment (:mod:`lcp_control.experiment.definition`) is a tree of frozen dataclasses: each node
is a typed class of the toolkit (``Friction``, ``SensorModel``, ...), whose own ``__post_init__``
holds its checks. This module reads such a tree from plain data (a TOML file's tables), writes
it back, exports its JSON Schema, and reads and sets any leaf by its dotted name
(``plant.drive.friction.coulomb``), in the manner of Drake's ``yaml_load_typed``: the type
hints say what each field holds, an unknown key is refused, and every message names the
dotted field, what was expected and the value given.

A field's documentation is the ``Attributes:`` entry of its class's docstring (the one
``help()`` shows), and its unit the first ``[...]`` there, so the unit of every field is
written once. A field whose metadata says ``{"file": False}`` is the toolkit's own (a
Monte-Carlo draw) and is neither read nor written.

Supported field types: ``bool``, ``int``, ``float``, ``str``, ``Literal[...]`` of strings,
``tuple[float, ...]`` and fixed tuples, ``dict[str, T]``, nested frozen dataclasses, ``Any``
(a value a file can hold) and ``T | None``. In a file, ``"none"`` stands for None (TOML has no
null).
"""

from __future__ import annotations

import dataclasses
import difflib
import functools
import math
import re
import types
import typing
from collections.abc import Callable, Mapping
from typing import Any, Literal

from lcp_control.core.exceptions import ParameterError

#: How a file spells None (TOML has no null).
NONE = "none"


# --- the fields of a class ------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class FieldInfo:
    """One field of a typed class: its name, type, default, documentation and unit."""

    name: str
    type: Any
    default: Any
    doc: str
    unit: str | None

    @property
    def required(self) -> bool:
        return self.default is dataclasses.MISSING


@functools.cache
def fields_of(cls: type) -> tuple[FieldInfo, ...]:
    """The file fields of the dataclass ``cls``, in order, with their docs and units."""
    hints = typing.get_type_hints(cls)
    docs = attribute_docs(cls)
    out = []
    for f in dataclasses.fields(cls):
        if not f.init or f.metadata.get("file") is False:
            continue
        if f.default is not dataclasses.MISSING:
            default = f.default
        elif f.default_factory is not dataclasses.MISSING:
            default = f.default_factory()
        else:
            default = dataclasses.MISSING
        doc = docs.get(f.name, "")
        unit = re.search(r"\[([^\]]+)\]", doc) if holds_numbers(hints[f.name]) else None
        out.append(FieldInfo(f.name, hints[f.name], default, doc,
                             unit.group(1) if unit else None))
    return tuple(out)


def attribute_docs(cls: type) -> dict[str, str]:
    """``name → text`` of the ``Attributes:`` (or ``Args:``) section of ``cls``'s docstring."""
    text = cls.__doc__ or ""
    docs: dict[str, str] = {}
    inside, current, indent = False, None, None
    for line in text.splitlines():
        stripped = line.strip()
        if stripped in ("Attributes:", "Args:"):
            inside, current, indent = True, None, None
            continue
        if not inside:
            continue
        if not stripped:
            current = None
            continue
        width = len(line) - len(line.lstrip())
        match = re.match(r"(\w+)(?: \([^)]*\))?: (.*)", stripped)
        if match and (indent is None or width <= indent):
            indent = width
            current = match.group(1)
            docs[current] = match.group(2)
        elif current is not None and indent is not None and width > indent:
            docs[current] += " " + stripped
        else:
            inside = False
    return docs


def holds_numbers(tp: Any) -> bool:
    """Whether ``tp`` holds numbers (a unit applies)."""
    inner = split_optional(tp)[1]
    return inner in (int, float) or typing.get_origin(inner) is tuple

def _field(cls: type, name: str) -> FieldInfo | None:
    return next((f for f in fields_of(cls) if f.name == name), None)


# --- types ----------------------------------------------------------------------------------------
def split_optional(tp: Any) -> tuple[bool, Any]:
    """(whether ``tp`` admits None, ``tp`` without None)."""
    if typing.get_origin(tp) in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if len(args) < len(typing.get_args(tp)):
            return True, args[0] if len(args) == 1 else typing.Union[tuple(args)]  # noqa: UP007
    return False, tp


def is_node(tp: Any) -> bool:
    """Whether ``tp`` is a typed class (a dataclass) rather than a leaf."""
    return isinstance(tp, type) and dataclasses.is_dataclass(tp)


def describe_type(tp: Any) -> str:
    """The type as messages say it: ``a number``, ``one of ['tanh', 'lugre']``, ..."""
    optional, tp = split_optional(tp)
    suffix = " or none" if optional else ""
    origin = typing.get_origin(tp)
    if tp is bool:
        text = "true or false"
    elif tp is int:
        text = "a whole number"
    elif tp is float:
        text = "a number"
    elif tp is str:
        text = "a text"
    elif origin is Literal:
        text = f"one of {list(typing.get_args(tp))}"
    elif origin is tuple:
        args = typing.get_args(tp)
        item = {float: "numbers", int: "whole numbers", str: "texts"}.get(args[0], "values")
        text = (f"a list of {item}" if len(args) == 2 and args[1] is Ellipsis
                else f"a list of {len(args)} {item}")
    elif origin in (dict, Mapping) or tp is dict:
        text = "a table"
    elif is_node(tp):
        text = f"a table of {tp.__name__}'s fields"
    else:
        text = "a number, text, true/false or a list of them"
    return text + suffix


# --- reading --------------------------------------------------------------------------------------
class Where:
    """Where a value came from, for messages: a dotted path and, from a file, its line."""

    def __init__(self, source: str | None = None, lines: Mapping[str, int] | None = None,
                 renamed: Mapping[str, str] | None = None) -> None:
        self.source, self.lines, self.renamed = source, lines or {}, renamed or {}

    def at(self, path: str) -> str:
        if self.source is None:
            return path
        line = self.lines.get(path)
        while line is None and "." in path:
            path = path.rsplit(".", 1)[0]
            line = self.lines.get(path)
        return f"{self.source}:{line}: {path}" if line else f"{self.source}: {path}"


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def convert(tp: Any, value: Any, path: str, where: Where) -> Any:
    """``value`` (plain data, or already typed) as the type ``tp``, checked; messages name
    ``path``."""
    optional, inner = split_optional(tp)
    if value is None or (optional and value == NONE):
        if optional:
            return None
        raise ParameterError(f"{where.at(path)} = none: expected {describe_type(tp)}")
    tp = inner
    origin = typing.get_origin(tp)
    if is_node(tp):
        if isinstance(value, tp):
            return value
        if not isinstance(value, Mapping):
            raise ParameterError(f"{where.at(path)} = {value!r}: expected {describe_type(tp)}")
        return build(tp, value, path, where)
    if tp is Any:
        return _plain(value, path, where)
    if tp is bool:
        if isinstance(value, bool):
            return value
    elif tp is int:
        if isinstance(value, int) and not isinstance(value, bool):
            return value
        if isinstance(value, float) and value.is_integer():
            return int(value)
    elif tp is float:
        if _is_number(value):
            return float(value)
    elif tp is str:
        if isinstance(value, str):
            return value
    elif origin is Literal:
        if value in typing.get_args(tp):
            return value
        close = difflib.get_close_matches(str(value), [str(a) for a in typing.get_args(tp)], 1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise ParameterError(f"{where.at(path)} = {value!r}: expected {describe_type(tp)}"
                             f"{hint}")
    elif origin is tuple:
        args = typing.get_args(tp)
        if isinstance(value, (list, tuple)):
            if len(args) == 2 and args[1] is Ellipsis:
                return tuple(convert(args[0], v, f"{path}[{k}]", where)
                             for k, v in enumerate(value))
            if len(value) == len(args):
                return tuple(convert(a, v, f"{path}[{k}]", where)
                             for k, (a, v) in enumerate(zip(args, value, strict=True)))
    elif origin in (dict, Mapping) or tp is dict:
        if isinstance(value, Mapping):
            args = typing.get_args(tp) or (str, Any)
            return {str(k): convert(args[1], v, f"{path}.{k}", where) for k, v in value.items()}
    else:  # pragma: no cover - a field type this module does not know is a bug of the tree
        raise TypeError(f"{path}: unsupported field type {tp!r}")
    raise ParameterError(f"{where.at(path)} = {value!r}: expected {describe_type(tp)}")


def _plain(value: Any, path: str, where: Where) -> Any:
    """A value a file can hold (a number, text, true/false or a list of them), as given."""
    if isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, (list, tuple)) and all(isinstance(v, (bool, int, float, str))
                                                for v in value):
        return list(value)
    raise ParameterError(f"{where.at(path)} = {value!r}: expected {describe_type(Any)}")


def unknown_key(cls: type, key: str, path: str, where: Where) -> ParameterError:
    """The error of a key ``cls`` has no field for: where it moved, or what it may have
    meant."""
    full = f"{path}.{key}" if path else key
    moved = where.renamed.get(full)
    names = [f.name for f in fields_of(cls)]
    if moved:
        return ParameterError(f"{where.at(full)}: this field is now {moved!r}")
    close = difflib.get_close_matches(key, names, 1)
    hint = f"did you mean {close[0]!r}? " if close else ""
    if not close and not path:
        moved_close = difflib.get_close_matches(key, list(where.renamed), 1)
        if moved_close:
            hint = (f"did you mean {moved_close[0]!r} (now "
                    f"{where.renamed[moved_close[0]]!r})? ")
    return ParameterError(f"{where.at(full)}: unknown field of {cls.__name__}; {hint}"
                          f"fields: {', '.join(names)}")


def build(cls: type, data: Mapping[str, Any], path: str = "", where: Where | None = None) -> Any:
    """An instance of the typed class ``cls`` from the table ``data`` (missing fields keep
    their defaults), checked field by field and then by the class itself."""
    where = where or Where()
    known = {f.name: f for f in fields_of(cls)}
    values = {}
    for key, value in data.items():
        if key not in known:
            raise unknown_key(cls, key, path, where)
        info = known[key]
        values[key] = convert(info.type, value, f"{path}.{key}" if path else key, where)
    missing = [f.name for f in known.values() if f.required and f.name not in values]
    if missing:
        name = f"{path}.{missing[0]}" if path else missing[0]
        expected = describe_type(known[missing[0]].type)
        raise ParameterError(f"{where.at(name)}: required ({expected})")
    try:
        return cls(**values)
    except ParameterError as error:
        culprit = _culprit(path, values, error) or cls.__name__
        text, at = str(error), where.at(culprit)
        for said in (culprit, culprit.rsplit(".", 1)[-1]):
            if text.startswith(f"{said}=") and at.endswith(culprit):
                # the refusal names the field already (``duration=-1.0: ...``): say it once
                raise ParameterError(f"{at}{text[len(said):]}") from None
        raise ParameterError(f"{at}: {text}") from None


def _culprit(path: str, values: Mapping[str, Any], error: Exception) -> str:
    """The dotted field a class's refusal names (its message says ``name=value`` or
    ``name value``), else the class's own path."""
    text = str(error)
    for key in values:
        if re.search(rf"(^|[ .]){re.escape(key)}[=:]", text):
            return f"{path}.{key}" if path else key
    return path


def check_parts(obj: Any) -> None:
    """Refuse a field of a typed class that holds another type than its typed part (a
    ``Experiment(sim="x")``), naming the field and what it should be."""
    for info in fields_of(type(obj)):
        optional, inner = split_optional(info.type)
        value = getattr(obj, info.name)
        if is_node(inner) and not isinstance(value, inner) and not (optional and value is None):
            raise ParameterError(f"{type(obj).__name__}.{info.name} is a "
                                 f"{type(value).__name__}: expected a {inner.__name__}")


def refuse_unknown_keywords(cls: type, renamed: Mapping[str, str] | None = None) -> type:
    """Make ``cls(...)`` refuse an unknown keyword with the toolkit's message (the closest
    field, or where a renamed one moved) instead of Python's bare ``TypeError``; a class
    decorator (above ``@dataclass``)."""
    init = cls.__init__
    names = {f.name for f in dataclasses.fields(cls)}
    where = Where(renamed=renamed)

    @functools.wraps(init)
    def __init__(self, *args: Any, **kwargs: Any) -> None:
        unknown = sorted(set(kwargs) - names)
        if unknown:
            raise unknown_key(cls, unknown[0], "", where)
        init(self, *args, **kwargs)

    cls.__init__ = __init__
    return cls


# --- writing --------------------------------------------------------------------------------------
def to_data(obj: Any, *, defaults: bool = True) -> Any:
    """Plain data of a typed value (tables, lists, numbers, text; None as ``"none"``); with
    ``defaults=False`` only the fields that differ from their class's default."""
    if is_node(type(obj)):
        out = {}
        for info in fields_of(type(obj)):
            value = getattr(obj, info.name)
            if not defaults and _same(value, info.default):
                continue
            data = to_data(value, defaults=defaults)
            if not defaults and is_node(type(value)) and data == {} and info.default is not None:
                continue
            out[info.name] = data
        return out
    if obj is None:
        return NONE
    if isinstance(obj, Mapping):
        return {str(k): to_data(v, defaults=True) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_data(v) for v in obj]
    if isinstance(obj, float) or _is_number(obj):
        return obj
    return obj


def _same(a: Any, b: Any) -> bool:
    if b is dataclasses.MISSING:
        return False
    try:
        return bool(a == b) and type(a) is type(b) or (
            _is_number(a) and _is_number(b) and a == b)
    except Exception:  # an array-valued field compared elementwise
        return False


def flatten(data: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """``{"a": {"b": 1}}`` → ``{"a.b": 1}``."""
    out: dict[str, Any] = {}
    for key, value in data.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping) and value:
            out.update(flatten(value, name + "."))
        else:
            out[name] = value
    return out


#: The longest repr of :func:`short_repr` [characters].
REPR_LIMIT = 480


def short_repr(obj: Any, default: Any) -> str:
    """``Cls(a.b=1, c='x')``: the dotted fields of ``obj`` that differ from ``default``; when
    that is longer than :data:`REPR_LIMIT`, groups of more than two fields (a table of motors)
    are counted instead of listed, the deepest groups first."""
    items = [(k, _show(v)) for k, v in flatten(to_data(obj, defaults=False)).items()]
    for depth in (3, 2, 1):
        if len(_joined(items)) <= REPR_LIMIT:
            break
        groups: dict[str, list[tuple[str, str]]] = {}
        for key, value in items:
            groups.setdefault(".".join(key.split(".")[:depth]), []).append((key, value))
        items = [item for head, group in groups.items()
                 for item in ([(f"{head}.*", f"<{len(group)} fields>")] if len(group) > 2
                              else group)]
    text = _joined(items)
    if len(text) > REPR_LIMIT:
        text = text[:REPR_LIMIT - 3] + "..."
    return f"{type(obj).__name__}({text})"


def _joined(items: list[tuple[str, str]]) -> str:
    return ", ".join(f"{k}={v}" for k, v in items)


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


# --- dotted access --------------------------------------------------------------------------------
def leaf_type(cls: type, dotted: str, *, extra: Callable[[type], str | None] | None = None,
              where: Where | None = None) -> Any:
    """The type of the field ``dotted`` of ``cls`` (``"plant.drive.friction.coulomb"`` →
    float). ``extra(cls)`` names a class's catch-all table field (a law's parameters), where
    an unknown key goes."""
    where = where or Where()
    tp: Any = cls
    walked = []
    for key in dotted.split("."):
        _, tp = split_optional(tp)
        origin = typing.get_origin(tp)
        if is_node(tp):
            info = _field(tp, key)
            if info is None:
                spill = extra(tp) if extra else None
                if spill is None:
                    raise unknown_key(tp, key, ".".join(walked), where)
                tp = typing.get_args(_field(tp, spill).type)[1]
            else:
                tp = info.type
        elif origin in (dict, Mapping) or tp is dict:
            tp = (typing.get_args(tp) or (str, Any))[1]
        else:
            raise ParameterError(f"{where.at('.'.join(walked))} is {describe_type(tp)}: it has "
                                 f"no field {key!r}")
        walked.append(key)
    return tp


def get(obj: Any, dotted: str, *, extra: Callable[[type], str | None] | None = None) -> Any:
    """The value at ``dotted`` (None where an optional part is absent)."""
    for key in dotted.split("."):
        if obj is None:
            return None
        if isinstance(obj, Mapping):
            obj = obj.get(key)
        elif _field(type(obj), key) is not None:
            obj = getattr(obj, key)
        else:
            spill = extra(type(obj)) if extra else None
            if spill is None:
                raise unknown_key(type(obj), key, "", Where())
            obj = getattr(obj, spill).get(key)
    return obj


def set_dotted(data: dict, cls: type, dotted: str, value: Any, *,
               extra: Callable[[type], str | None] | None = None,
               where: Where | None = None) -> None:
    """Set ``dotted`` in the plain tables ``data`` of the typed class ``cls``, in place: an
    absent or none part on the way becomes a table, a key that is no field of a class goes to
    its catch-all table (``extra``); unknown fields are left for :func:`build` to refuse with
    their path (or where they moved)."""
    keys = dotted.split(".")
    tp: Any = cls
    table = data
    for k, key in enumerate(keys):
        _, tp = split_optional(tp)
        last = k == len(keys) - 1
        if is_node(tp):
            info = _field(tp, key)
            if info is None and extra is not None and extra(tp) is not None:
                spill = extra(tp)
                if not isinstance(table.get(spill), dict):
                    table[spill] = {}
                table, key = table[spill], key
                info = FieldInfo(key, Any, dataclasses.MISSING, "", None)
            if info is None:  # unknown: build() names it
                table[key] = value if last else _nested(keys[k + 1:], value)
                return
            tp = info.type
        elif typing.get_origin(tp) in (dict, Mapping) or tp is dict:
            tp = (typing.get_args(tp) or (str, Any))[1]
        else:
            where = where or Where()
            raise ParameterError(f"{where.at('.'.join(keys[:k]))} is {describe_type(tp)}: it "
                                 f"has no field {key!r}")
        if last:
            table[key] = to_data(value) if is_node(type(value)) else value
            return
        if not isinstance(table.get(key), dict):
            table[key] = {}
        table = table[key]


def _nested(keys: list[str], value: Any) -> dict:
    out: Any = value
    for key in reversed(keys):
        out = {key: out}
    return out


def leaves(cls: type, prefix: str = "") -> list[tuple[str, FieldInfo]]:
    """Every dotted leaf field of ``cls`` (through optional parts), with its info."""
    out = []
    for info in fields_of(cls):
        name = f"{prefix}{info.name}"
        _, inner = split_optional(info.type)
        if is_node(inner):
            out.extend(leaves(inner, name + "."))
        else:
            out.append((name, info))
    return out


# --- JSON Schema ----------------------------------------------------------------------------------
def schema(cls: type, title: str | None = None) -> dict:
    """The JSON Schema (draft 2020-12) of ``cls``'s tables: every field with its type,
    default, unit and documentation; unknown keys refused."""
    out = _schema(cls)
    out = {"$schema": "https://json-schema.org/draft/2020-12/schema",
           "title": title or cls.__name__, **out}
    return out


def _schema(tp: Any, info: FieldInfo | None = None) -> dict:
    optional, tp = split_optional(tp)
    origin = typing.get_origin(tp)
    if is_node(tp):
        properties = {f.name: _schema(f.type, f) for f in fields_of(tp)}
        out = {"type": "object", "properties": properties, "additionalProperties": False}
        required = [f.name for f in fields_of(tp) if f.required]
        if required:
            out["required"] = required
    elif tp is bool:
        out = {"type": "boolean"}
    elif tp is int:
        out = {"type": "integer"}
    elif tp is float:
        out = {"type": "number"}
    elif tp is str:
        out = {"type": "string"}
    elif origin is Literal:
        out = {"enum": list(typing.get_args(tp))}
    elif origin is tuple:
        args = typing.get_args(tp)
        out = {"type": "array", "items": _schema(args[0])}
        if not (len(args) == 2 and args[1] is Ellipsis):
            out |= {"minItems": len(args), "maxItems": len(args)}
    elif origin in (dict, Mapping) or tp is dict:
        args = typing.get_args(tp) or (str, Any)
        out = {"type": "object", "additionalProperties": _schema(args[1])}
    else:
        out = {}
    if optional:
        out = {"anyOf": [out, {"const": NONE}]}
    if info is not None:
        if info.doc:
            out["description"] = info.doc
        if info.unit:
            out["x-unit"] = info.unit
        if not info.required and not is_node(split_optional(info.type)[1]):
            default = to_data(info.default)
            if not (isinstance(default, float) and not math.isfinite(default)):
                out["default"] = default
    return out
