"""Sweeps: a study over values of numeric fields of the experiment, by dotted name.

``FIELD=SPEC`` with FIELD a dotted field (:mod:`lcp_control.experiment.definition`: ``law.gamma``,
``plant.payload.mass``, ``sensing.i.noise``) and SPEC a list ``0,0.01,0.03`` or a range
``LO:HI:lin:N`` / ``LO:HI:log:N`` (N values, both ends included; ``log`` spaces them
geometrically). Several fields make a grid (every combination), in the order given:
``lcp-bench --sweep law.gamma=1e3:1e5:log:3 --sweep law.lam=1e-4``.

A field ``path.shape.KEY`` sweeps an option of the path's text form
(:data:`lcp_control.paths.SWEEPABLE`: a waypoint path's speed and acceleration limits ``v``,
``a``; a circle's ``phase``, ...): each point sets it in the text
(:func:`lcp_control.paths.with_option`), e.g. ``--set path.shape='waypoints:...@v=0.2,a=1'
--sweep path.shape.v=0.1,0.2,0.4``.

A field ``law.KEY`` that is no field of the law sweeps its parameter
``law.parameters.KEY``: each point sets it; the laws of a study that do not accept KEY run
once and their row is repeated at every value (:func:`lcp_control.study.plan_runs`).
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Iterable, Sequence

import numpy as np

from lcp_control.core import typed
from lcp_control.core.exceptions import ParameterError
from lcp_control.experiment.definition import Experiment, LawSpec, field_type, numeric_fields
from lcp_control.model.validation import parse_number
from lcp_control.paths import SWEEPABLE, with_option

#: A sweep: (field, values) pairs in the order given.
Sweep = tuple[tuple[str, tuple[float | int, ...]], ...]
#: Fields that move the desired path or the start: a sweep over them (or over a
#: ``path.shape.KEY``) checks the path again.
PATH_PREFIXES = ("path.", "start.", "sim.duration")
#: The prefix of a swept option of the path's text.
PATH_OPTION = "path.shape."
#: The prefix of a swept parameter of the laws (``law.parameters``).
LAW_OPTION = "law."
#: The options of a path's text that a sweep may set, as ``path.shape.KEY``.
PATH_OPTIONS = tuple(dict.fromkeys(PATH_OPTION + key for keys in SWEEPABLE.values()
                                   for key in keys))
_LAW_FIELDS = {f.name for f in typed.fields_of(LawSpec)}


def moves_path(sweep: Sequence[tuple[str, tuple]]) -> bool:
    """Whether a point of ``sweep`` moves the desired path or the start."""
    return any(name.startswith(PATH_PREFIXES) for name in fields_of(sweep))


def law_parameter(name: str) -> str | None:
    """The law parameter a dotted field sweeps (``law.gamma`` → ``gamma``,
    ``law.parameters.gamma`` → ``gamma``), None for any other field."""
    if name.startswith("law.parameters."):
        return name.removeprefix("law.parameters.")
    if name.startswith(LAW_OPTION):
        rest = name.removeprefix(LAW_OPTION)
        if "." not in rest and rest not in _LAW_FIELDS:
            return rest
    return None


def apply(experiment: Experiment, point: dict[str, float | int]) -> Experiment:
    """``experiment`` at a point of a sweep: its fields set by dotted name, its path's text
    options set in the text."""
    if not point:
        return experiment
    shape = experiment.path.shape
    for name, value in point.items():
        if name.startswith(PATH_OPTION):
            shape = with_option(shape, name.removeprefix(PATH_OPTION), value)
    changes = {k: v for k, v in point.items() if not k.startswith(PATH_OPTION)}
    if shape != experiment.path.shape:
        changes["path.shape"] = shape
    return experiment.replace(changes)


def default_value(name: str, law: str = "legendre") -> float | int | None:
    """The default of a swept field: the experiment's, or for a law parameter the default of
    ``law``'s factory (None where it has none)."""
    parameter = law_parameter(name)
    if parameter is None:
        return None if name.startswith(PATH_OPTION) else Experiment().get(name)
    import inspect

    from lcp_control.control.registry import resolve_law

    found = inspect.signature(resolve_law(law).factory).parameters.get(parameter)
    return None if found is None or found.default is found.empty else found.default


def check_varied_fields(variation) -> None:
    """Refuse a Monte-Carlo spread (:class:`~lcp_control.model.variations.VariationSpec`) of a
    dotted name that is no field of the experiment (with the closest name, or where it moved)
    or that holds no real number."""
    for spread in variation.fields:
        if law_parameter(spread.name) is not None:
            continue  # a law's parameter: its factory says what it takes
        kind = typed.split_optional(field_type(spread.name))[1]
        if kind is not float:
            raise ParameterError(f"--vary {spread.name}={spread.text()}: {spread.name} does "
                                 f"not hold a real number; a spread draws real numbers")


def law_parameter_kind(name: str) -> type:
    """The type a swept law parameter takes: ``int`` where a built-in law's factory annotates
    it so (the Legendre law's ``seed``), else ``float``."""
    import typing

    from lcp_control.control.registry import LAWS, resolve_law

    for law in LAWS:
        hints = typing.get_type_hints(resolve_law(law).factory)
        if hints.get(name) is int:
            return int
    return float


def law_parameters(point: dict[str, float | int]) -> dict[str, float | int]:
    """The laws' parameters a point of a sweep sets: ``{"law.k": 2.0}`` → ``{"k": 2.0}``."""
    return {law_parameter(k): v for k, v in point.items() if law_parameter(k) is not None}


def _value(label: str, field: str, text: str, kind: type) -> float | int:
    value = parse_number(label, text)
    if kind is int:
        if value != round(value):
            raise ParameterError(f"{label}: {text!r} is not a whole number "
                                 f"({field} is a whole number)")
        return int(round(value))
    return value


def parse_values(field: str, spec: str, option: str | None = None) -> tuple[float | int, ...]:
    """The values of one ``FIELD=SPEC`` (module docstring), checked against the field's type;
    messages name ``option`` (default ``--sweep FIELD``)."""
    label = option or f"--sweep {field}"
    if field in ("law.terms", "law.parameters.terms"):
        raise ParameterError(f"{label}: the basis sizes are the study's own dimension; "
                             f"give them with --sizes")
    if field.startswith(PATH_OPTION):
        if field not in PATH_OPTIONS:
            raise ParameterError(f"{label}: not an option of a path's text that a sweep sets; "
                                 f"options: {', '.join(PATH_OPTIONS)}")
        fields = {field: float}
    elif law_parameter(field) is not None:
        if not law_parameter(field).isidentifier():
            raise ParameterError(f"{label}: expected law.NAME with NAME a parameter of a "
                                 f"law (a Python identifier)")
        fields = {field: law_parameter_kind(law_parameter(field))}
    else:
        fields = numeric_fields()
        if field not in fields:
            field_type(field)  # an unknown field: "did you mean", or where it moved
            raise ParameterError(f"{label}: {field} holds no number; numeric fields: "
                                 f"{', '.join(sorted(fields))}")
    kind = fields[field]
    spec = spec.strip()
    parts = spec.split(":")
    if len(parts) == 1:
        words = [w for w in re.split(r"[,\s]+", spec) if w]
        if not words:
            raise ParameterError(f"{label}: empty list of values")
        values = [_value(label, field, w, kind) for w in words]
    elif len(parts) == 4 and parts[2] in ("lin", "log"):
        lo, hi = (_value(label, field, p, float) for p in parts[:2])
        try:
            count = int(parts[3])
        except ValueError:
            raise ParameterError(f"{label}={spec}: the count {parts[3]!r} is not a "
                                 f"whole number") from None
        if count < 1:
            raise ParameterError(f"{label}={spec}: empty range (count {count} < 1)")
        if hi < lo:
            raise ParameterError(f"{label}={spec}: empty range (LO {lo:g} > HI {hi:g})")
        if parts[2] == "log":
            if lo <= 0:
                raise ParameterError(f"{label}={spec}: a log range needs bounds > 0, "
                                     f"got {lo:g}")
            grid = np.geomspace(lo, hi, count)
        else:
            grid = np.linspace(lo, hi, count)
        values = [_value(label, field, repr(float(v)), kind) for v in grid]
    else:
        raise ParameterError(f"{label}={spec}: expected a list v1,v2,... or a range "
                             f"LO:HI:lin:N or LO:HI:log:N")
    return tuple(dict.fromkeys(values))


def parse_sweep(tokens: Iterable[str]) -> Sweep:
    """``FIELD=SPEC`` tokens → the sweep; a field given twice is refused."""
    sweep: dict[str, tuple] = {}
    for token in tokens:
        field, sep, spec = str(token).partition("=")
        if not sep or not field:
            raise ParameterError(f"--sweep {token!r}: expected FIELD=VALUES, e.g. "
                                 f"law.gamma=1e3:1e5:log:3 or sensing.i.noise=0,0.01")
        if field in sweep:
            raise ParameterError(f"--sweep {field}: given twice")
        sweep[field] = parse_values(field, spec)
    return tuple(sweep.items())


def points(sweep: Sweep) -> list[dict[str, float | int]]:
    """Every combination of the sweep's values (one empty point for no sweep)."""
    names = [name for name, _ in sweep]
    return [dict(zip(names, combo, strict=True))
            for combo in itertools.product(*(values for _, values in sweep))]


def label(point: dict[str, float | int]) -> str:
    """A file-name-safe label of a point, exact for every value (shortest repr of a float):
    ``sensing.i.noise=0.01-sensing.seed=3``."""
    return "-".join(f"{k}={v!r}" for k, v in point.items())


def merge(first: Sweep, second: Sweep) -> Sweep:
    """Two sweeps as one; a field in both is refused."""
    both = sorted({n for n, _ in first} & {n for n, _ in second})
    if both:
        raise ParameterError(f"{', '.join(both)} swept twice (by an option and by --sweep)")
    return (*first, *second)


def fields_of(sweep: Sequence[tuple[str, tuple]]) -> list[str]:
    return [name for name, _ in sweep]
