"""Desired paths from text, CSV files and user functions; the text form of every path.

Every path is a :class:`~lcp_control.paths.curves.TaskPath`: X_d(t) [m] and Ẋ_d(t) [m/s] in
the world frame on a 1-D array of times [s], ``describe()`` (its kind and the parameters that
rebuild it, JSON-ready, for result rows) and ``check_span(duration)`` (the run calls it).

=================  ===========================================================================
kind               class
=================  ===========================================================================
``circle``         :class:`~lcp_control.paths.curves.Circle`
``figure-eight``   :class:`~lcp_control.paths.curves.FigureEight`
``waypoints``      :class:`~lcp_control.paths.curves.Waypoints` (quintic rest-to-rest segments)
``csv``            :class:`CsvPath`: a cubic spline through the rows t, x, y, z of a CSV file
``function``       :class:`FunctionPath`: ``function(t) -> (X_d, Ẋ_d)`` of the user's
=================  ===========================================================================

Text form (:func:`parse_path` reads it, :func:`format_path` writes it)::

    circle[:X,Y,Z][@KEY=VALUE,...]          center [m]; keys radius [m], period [s], ramp [s],
                                            plane (xy, yz, ...), phase [rad], grow (yes/no)
    figure-eight[:X,Y,Z][@KEY=VALUE,...]    keys radius, period, ramp, plane
    waypoints:POINT;POINT;...@v=V,a=A       POINT = X,Y,Z[/DWELL]: [m], dwell [s] at the point;
                                            V [m/s] and A [m/s²]: speed and acceleration limits
    waypoints:POINT;POINT;...@T=T1;T2;...   the time of each segment [s] instead of limits
    csv:FILE                                everything after "csv:" is the file's name;
    csv@boundary=clamped:FILE               the spline's end condition (default not-a-knot)
    MODULE:FUNCTION                         e.g. mypaths:spiral (importable from sys.path)

``;`` separates the items of a sequence along the path (points, segment times), ``,`` the
fields of one item (coordinates, options); white space is ignored except in a file name. A
circle's or figure-eight's center and keys that the text leaves out come from the defaults given
to :func:`parse_path` (e.g. the experiment's ``path.center``, ``path.radius``, ...). Examples::

    circle                                               the defaults' circle
    circle:0.45,0.15,0.37@radius=0.05,period=4
    waypoints:0.5,0.1,0.3/0.5;0.4,0.3,0.3/0.5;0.5,0.1,0.3@v=0.2,a=1.0     pick and place
    waypoints:0.5,0.1,0.3;0.4,0.3,0.3@T=2
"""

from __future__ import annotations

import difflib
import inspect
import re
from collections.abc import Mapping

from lcp_control.core.exceptions import ParameterError
from lcp_control.core.imports import is_import_path
from lcp_control.core.numbers import parse_number
from lcp_control.paths.csv_path import CsvPath, PathFileError
from lcp_control.paths.curves import Circle, FigureEight, TaskPath, Waypoints
from lcp_control.paths.function_path import FunctionPath

_CURVES: dict[str, type[Circle] | type[FigureEight]] = {"circle": Circle,
                                                        "figure-eight": FigureEight}
#: The kinds that are closed curves about a center (which a setup may place for an arm).
CURVES = tuple(_CURVES)
#: The kinds of path, as ``describe()["kind"]`` names them.
PATH_KINDS = (*_CURVES, "waypoints", "csv", "function")
_EXPECTED = ("circle, figure-eight, waypoints:X,Y,Z;X,Y,Z...@v=V,a=A (or @T=T1;T2...), "
             "csv:FILE or MODULE:FUNCTION")



# --- text form ------------------------------------------------------------------------------------
def parse_path(text: str, **circle_defaults: object) -> TaskPath:
    """The path that ``text`` describes (the module docstring's grammar).

    ``circle_defaults`` are the keywords of :class:`~lcp_control.paths.curves.Circle`
    (``center`` [m], ``radius`` [m], ``period`` [s], ``plane``, ``ramp`` [s], ``phase`` [rad],
    ``grow``) used by ``circle`` and ``figure-eight`` where the text gives none; a default of
    None counts as not given (an experiment's ``path.center = none``), a kind ignores the
    defaults it does not take (a figure-eight takes no phase or grow), and the other kinds
    ignore them all.

    Raises:
        ParameterError: naming the text and what was expected (an unknown kind, a malformed
            part, a value out of range, an unknown default); :class:`PathFileError` for a bad
            CSV file.
    """
    known = {name for cls in _CURVES.values() for name in inspect.signature(cls).parameters}
    unknown = sorted(set(circle_defaults) - known)
    if unknown:
        raise ParameterError(f"parse_path: unknown circle defaults {unknown}; available: "
                             f"{sorted(known)}")
    text = str(text).strip()
    kind = re.match(r"[^:@]*", text)
    head, rest = kind.group().strip(), text[kind.end():]
    if head == "csv":
        return _csv(text, rest)
    compact = re.sub(r"\s+", "", text)
    rest = re.sub(r"\s+", "", rest)
    if head in _CURVES:
        return _curve(compact, head, rest, circle_defaults)
    if head == "waypoints":
        return _waypoints(compact, rest)
    if is_import_path(compact):
        return FunctionPath(compact)
    close = difflib.get_close_matches(head, (*_CURVES, "waypoints", "csv"), n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    raise ParameterError(f"path {text!r}: unknown kind {head!r}{hint}; expected {_EXPECTED}")


def path_kind(text: str) -> str:
    """The kind (:data:`PATH_KINDS`) of the path ``text`` names, from the text alone: no file
    is read and nothing imported.

    Raises:
        ParameterError: an unknown kind, as :func:`parse_path` names it.
    """
    text = str(text).strip()
    head = re.match(r"[^:@]*", text).group().strip()
    if head in (*_CURVES, "waypoints", "csv"):
        return head
    if is_import_path(re.sub(r"\s+", "", text)):
        return "function"
    close = difflib.get_close_matches(head, (*_CURVES, "waypoints", "csv"), n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    raise ParameterError(f"path {text!r}: unknown kind {head!r}{hint}; expected {_EXPECTED}")


def names_center(text: str) -> bool:
    """Whether ``text``, a circle or a figure-eight, gives its center (``circle:X,Y,Z...``);
    without one the center is a default (e.g. placed about an arm's start)."""
    text = re.sub(r"\s+", "", str(text))
    return path_kind(text) in _CURVES and text[len(path_kind(text)):].startswith(":")


#: Options of a path's text form that a sweep may set, by kind (:func:`with_option`).
SWEEPABLE = {"circle": ("radius", "period", "ramp", "phase"),
             "figure-eight": ("radius", "period", "ramp"), "waypoints": ("v", "a")}


def with_option(text: str, key: str, value: float) -> str:
    """``text`` with its option ``key`` (after ``@``) set to ``value``, added if absent: the
    path of one point of a sweep over a path parameter (``circle@radius=0.05``, a waypoint
    path's speed limit ``v``). The text is not parsed further: :func:`parse_path` checks it.

    Raises:
        ParameterError: the kind has no such option to sweep (:data:`SWEEPABLE`), or a
            waypoint path timed by ``T=...`` is given a limit.
    """
    compact = re.sub(r"\s+", "", str(text))
    kind = path_kind(compact)
    keys = SWEEPABLE.get(kind, ())
    if key not in keys:
        offer = (f"options to sweep: {list(keys)}" if keys else
                 f"only {', '.join(f'{k} {list(v)}' for k, v in SWEEPABLE.items())} have options "
                 f"to sweep")
        raise ParameterError(f"path {compact!r}: a {kind} path has no option {key!r} to "
                             f"sweep; {offer}")
    body, at, options = compact.partition("@")
    pairs = dict(_options(compact, options, at))
    if kind == "waypoints" and "T" in pairs:
        raise ParameterError(f"path {compact!r}: timed by T=...; give v=SPEED,a=ACCELERATION "
                             f"to sweep {key!r}")
    pairs[key] = _number_text(value)
    return f"{body}@{','.join(f'{k}={v}' for k, v in pairs.items())}"


def format_path(path: TaskPath | Mapping) -> str:
    """The text form of ``path`` (a path or its ``describe()``): :func:`parse_path` of it gives
    the same path again (a CSV file's, if the file is unchanged; a function's, if importable)."""
    description = path if isinstance(path, Mapping) else path.describe()
    kind = description.get("kind")
    if kind in _CURVES:
        center = ",".join(_number_text(c) for c in description["center"])
        options = ",".join(f"{key}={_option_text(value)}" for key, value in description.items()
                           if key not in ("kind", "center"))
        return f"{kind}:{center}@{options}"
    if kind == "waypoints":
        points = ";".join(",".join(_number_text(c) for c in point)
                          + (f"/{_number_text(dwell)}" if dwell else "")
                          for point, dwell in zip(description["points"], description["dwell"],
                                                  strict=True))
        if description["v_max"] is not None:
            timing = (f"v={_number_text(description['v_max'])},"
                      f"a={_number_text(description['a_max'])}")
        else:
            timing = "T=" + ";".join(_number_text(d) for d in description["durations"])
        return f"waypoints:{points}@{timing}"
    if kind == "csv":
        default = inspect.signature(CsvPath).parameters["boundary"].default
        boundary = description["boundary"]
        options = "" if boundary == default else f"@boundary={boundary}"
        return f"csv{options}:{description['file']}"
    if kind == "function":
        return str(description["function"])
    raise ParameterError(f"a path of kind {kind!r} has no text form; kinds: {list(PATH_KINDS)}")


def _curve(text: str, kind: str, rest: str, defaults: Mapping[str, object]) -> TaskPath:
    """``circle[:X,Y,Z][@KEY=VALUE,...]`` or the same for ``figure-eight``."""
    cls = _CURVES[kind]
    parameters = inspect.signature(cls).parameters
    body, at, options = rest.partition("@")
    if body and not body.startswith(":"):
        raise ParameterError(f"path {text!r}: expected {kind}[:X,Y,Z][@KEY=VALUE,...]")
    args = {name: value for name, value in defaults.items()
            if name in parameters and value is not None}
    if body:
        args["center"] = _numbers(text, "center [m]", body[1:].split(","), 3)
    keys = [name for name in parameters if name != "center"]
    for key, value in _options(text, options, at):
        if key not in keys:
            raise ParameterError(f"path {text!r}: {kind} has no option {key!r}; options: {keys}")
        if key == "plane":
            args[key] = value
        elif key == "grow":
            if value not in ("yes", "no"):
                raise ParameterError(f"path {text!r}: grow={value!r}: expected yes or no")
            args[key] = value == "yes"
        else:
            args[key] = parse_number(f"path {text!r}, {key}", value)
    missing = [name for name, p in parameters.items() if p.default is p.empty and name not in args]
    if missing:
        raise ParameterError(f"path {text!r}: no {', '.join(missing)} given, in the text or as a "
                             f"default")
    try:
        return cls(**args)
    except ParameterError as exc:
        raise ParameterError(f"path {text!r}: {exc}") from None


def _csv(text: str, rest: str) -> CsvPath:
    """``csv[@boundary=B]:FILE``: the options come first, as the file's name takes the rest."""
    options, colon, file = rest.partition(":")
    options = re.sub(r"\s+", "", options)
    if not (colon and file.strip()) or (options and not options.startswith("@")):
        raise ParameterError(f"path {text!r}: expected csv:FILE or csv@boundary=clamped:FILE, "
                             f"e.g. csv:path.csv")
    args = dict(_options(text, options[1:], options[:1]))
    if set(args) - {"boundary"}:
        raise ParameterError(f"path {text!r}: csv has no option {sorted(set(args) - {'boundary'})}"
                             f"; options: ['boundary']")
    try:
        return CsvPath(file.strip(), **args)
    except PathFileError:
        raise
    except ParameterError as exc:
        raise ParameterError(f"path {text!r}: {exc}") from None


def _waypoints(text: str, rest: str) -> Waypoints:
    """``waypoints:X,Y,Z[/DWELL];...@v=V,a=A`` or ``...@T=T1;T2;...``."""
    body, at, timing = rest.removeprefix(":").partition("@")
    if not rest.startswith(":") or not at:
        raise ParameterError(f"path {text!r}: expected waypoints:X,Y,Z;X,Y,Z;...@v=SPEED,"
                             f"a=ACCELERATION or ...@T=T1;T2;... (a time per segment), e.g. "
                             f"waypoints:0.5,0.1,0.3/0.5;0.4,0.3,0.3@v=0.2,a=1")
    points, dwell = [], []
    for i, item in enumerate(body.split(";"), start=1):
        coordinates, slash, hold = item.partition("/")
        points.append(_numbers(text, f"point {i} [m]", coordinates.split(","), 3))
        dwell.append(parse_number(f"path {text!r}, dwell of point {i} [s]", hold) if slash else 0.0)
    options = dict(_options(text, timing, at))
    try:
        if set(options) == {"v", "a"}:
            v_max = parse_number(f"path {text!r}, v [m/s]", options["v"])
            a_max = parse_number(f"path {text!r}, a [m/s²]", options["a"])
            return Waypoints(points, v_max=v_max, a_max=a_max, dwell=dwell)
        if set(options) == {"T"}:
            times = options["T"].split(";")
            durations = [parse_number(f"path {text!r}, T of segment {i} [s]", value)
                         for i, value in enumerate(times, start=1)]
            return Waypoints(points, durations=durations, dwell=dwell)
    except ParameterError as exc:
        raise ParameterError(f"path {text!r}: {exc}") from None
    raise ParameterError(f"path {text!r}: timing {timing!r}: expected v=SPEED,a=ACCELERATION "
                         f"(limits, m/s and m/s²) or T=T1;T2;... (one time per segment, s)")


def _options(text: str, options: str, at: str) -> list[tuple[str, str]]:
    """The ``KEY=VALUE`` pairs after ``@``, each key once."""
    if not at:
        return []
    pairs = []
    for item in options.split(","):
        key, equals, value = item.partition("=")
        if not (key and equals and value):
            raise ParameterError(f"path {text!r}: option {item!r}: expected KEY=VALUE")
        if key in dict(pairs):
            raise ParameterError(f"path {text!r}: option {key!r} is given twice")
        pairs.append((key, value))
    return pairs


def _numbers(text: str, label: str, parts: list[str], count: int) -> list[float]:
    if len(parts) != count:
        raise ParameterError(f"path {text!r}: {label} {','.join(parts)!r}: expected {count} "
                             f"numbers separated by commas")
    return [parse_number(f"path {text!r}, {label}", part) for part in parts]




def _number_text(value: object) -> str:
    """The shortest text that reads back as the same float."""
    return repr(float(value))


def _option_text(value: object) -> str:
    if isinstance(value, bool):
        return "yes" if value else "no"
    return value if isinstance(value, str) else _number_text(value)
