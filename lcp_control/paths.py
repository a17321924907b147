"""Desired paths from text, CSV files and user functions; the text form of every path.

Every path is a :class:`~lcp_control.trajectories.TaskPath`: X_d(t) [m] and Ẋ_d(t) [m/s] in
the world frame on a 1-D array of times [s], ``describe()`` (its kind and the parameters that
rebuild it, JSON-ready, for result rows) and ``check_span(duration)`` (the run calls it).

=================  ===========================================================================
kind               class
=================  ===========================================================================
``circle``         :class:`~lcp_control.trajectories.Circle`
``figure-eight``   :class:`~lcp_control.trajectories.FigureEight`
``waypoints``      :class:`~lcp_control.trajectories.Waypoints` (quintic rest-to-rest segments)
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
import hashlib
import inspect
import re
from collections.abc import Callable, Mapping
from os import PathLike
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike
from scipy.interpolate import CubicSpline

from .exceptions import ParameterError, _listing
from .import_paths import import_callable, is_import_path, source_sha256
from .text_numbers import parse_number
from .trajectories import Circle, FigureEight, TaskPath, Waypoints

#: The largest path file read [bytes]: 50 MiB, about 7·10⁵ rows of t, x, y, z written with 17
#: digits (about 2 s to read).
MAX_PATH_FILE_BYTES = 50 * 1024**2
#: The columns of a path file, in order; a header line, if any, names them (units in brackets or
#: parentheses may follow a name: ``t [s], x [m], y [m], z [m]``).
CSV_COLUMNS = ("t", "x", "y", "z")
#: Fewest data rows of a path file: with 4 the not-a-knot spline is the one cubic through
#: them; fewer rows cannot set a cubic's 4 coefficients.
MIN_CSV_ROWS = 4
#: Boundary conditions of :class:`CsvPath`'s spline (scipy's ``bc_type``): "not-a-knot" (the
#: third derivative is continuous at the second and next-to-last times; nothing is imposed on
#: the data) or "clamped" (Ẋ_d = 0 at the first and last times: the path starts and ends at rest).
CSV_BOUNDARIES = ("not-a-knot", "clamped")

_CURVES: dict[str, type[Circle] | type[FigureEight]] = {"circle": Circle,
                                                        "figure-eight": FigureEight}
#: The kinds that are closed curves about a center (which a setup may place for an arm).
CURVES = tuple(_CURVES)
#: The kinds of path, as ``describe()["kind"]`` names them.
PATH_KINDS = (*_CURVES, "waypoints", "csv", "function")
_UNIT = re.compile(r"\s*(\[[^\]]*\]|\([^)]*\))$")
_EXPECTED = ("circle, figure-eight, waypoints:X,Y,Z;X,Y,Z...@v=V,a=A (or @T=T1;T2...), "
             "csv:FILE or MODULE:FUNCTION")


class PathFileError(ParameterError):
    """A path file that is missing, too large or malformed: the message names the file, the line
    (1-based, when one is at fault) and the problem, on one line."""

    def __init__(self, file: str | PathLike[str], problem: str, line: int | None = None) -> None:
        self.file, self.problem, self.line = str(file), problem, line
        where = "" if line is None else f", line {line}"
        super().__init__(f"path file {self.file!r}{where}: {problem}")


# --- CSV files ------------------------------------------------------------------------------------
class CsvPath(TaskPath):
    """X_d(t) [m] through the rows t [s], x, y, z [m] (world frame) of a CSV file.

    The file: one row per time, 4 comma-separated numbers t, x, y, z, t strictly increasing, at
    least :data:`MIN_CSV_ROWS` rows, at most :data:`MAX_PATH_FILE_BYTES` bytes of UTF-8 text;
    optionally one header line first (:data:`CSV_COLUMNS`); blank lines are skipped. Its times
    are the run's times: the path is defined on [t_first, t_last] only, and :meth:`check_span`
    refuses a run outside it.

    X_d is the interpolating cubic spline (``scipy.interpolate.CubicSpline``, no smoothing:
    it passes through every row) with the ``boundary`` condition of :data:`CSV_BOUNDARIES`
    (default "not-a-knot"); Ẋ_d is that spline's derivative: X_d is C², so Ẋ_d is continuous
    (C¹) and exactly the derivative of X_d.

    Attributes:
        file: The file as given. ``sha256``: the hex SHA-256 of its bytes, for result files.
        times, positions: The rows, (n,) [s] and (n, 3) [m]; ``lines``: their 1-based line
            numbers in the file. ``start``, ``end``: the first and last time [s].

    Raises:
        PathFileError: one line naming the file, the line and the problem (missing file,
            too large, not UTF-8, wrong number of columns, text or NaN in a number column,
            t not increasing, too few rows).
    """

    kind = "csv"

    def __init__(self, file: str | PathLike[str], boundary: str = "not-a-knot") -> None:
        if boundary not in CSV_BOUNDARIES:
            raise ParameterError(f"boundary={boundary!r}: expected one of {list(CSV_BOUNDARIES)}")
        self.file = file
        self.boundary = boundary
        raw = _read_path_file(Path(file))
        self.sha256 = hashlib.sha256(raw).hexdigest()
        self.times, self.positions, self.lines = _parse_rows(file, raw)
        self.start, self.end = float(self.times[0]), float(self.times[-1])
        self._spline = CubicSpline(self.times, self.positions, axis=0, bc_type=boundary)

    def _tolerance(self) -> float:
        """How far past its ends [s] the path is still sampled (a time grid's rounding)."""
        return 1e-9 * max(1.0, abs(self.start), abs(self.end))

    def check_span(self, duration: float, start: float = 0.0) -> None:
        """Raise :class:`PathFileError` unless the file's times cover [start, start +
        duration] [s]; the message names the first or last data line."""
        super().check_span(duration, start)
        tol = self._tolerance()
        if self.start > start + tol:
            raise PathFileError(self.file, f"the path starts at t = {self.start:g} s, after the "
                                           f"run's start at t = {start:g} s", int(self.lines[0]))
        if self.end < start + duration - tol:
            raise PathFileError(self.file, f"the path ends at t = {self.end:g} s, before the "
                                           f"run's end at t = {start + duration:g} s",
                                int(self.lines[-1]))

    def _sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        tol = self._tolerance()
        outside = np.flatnonzero((t < self.start - tol) | (t > self.end + tol))
        if outside.size:
            when = float(t[outside[0]])
            line = int(self.lines[0] if when < self.start else self.lines[-1])
            raise PathFileError(self.file, f"t = {when:g} s is outside the file's times "
                                           f"[{self.start:g}, {self.end:g}] s", line)
        t = np.clip(t, self.start, self.end)
        return self._spline(t), self._spline(t, 1)

    def describe(self) -> dict:
        """``kind``, the file as given, its SHA-256, rows, first and last time [s], boundary."""
        return {"kind": self.kind, "file": str(self.file), "sha256": self.sha256,
                "rows": int(self.times.size), "start": self.start, "end": self.end,
                "boundary": self.boundary}

    def __repr__(self) -> str:
        return f"CsvPath({str(self.file)!r}, boundary={self.boundary!r})"


def _read_path_file(file: Path) -> bytes:
    """The bytes of ``file``, at most :data:`MAX_PATH_FILE_BYTES` of them."""
    limit = f"over the limit of {MAX_PATH_FILE_BYTES:,} bytes for a path file"
    try:
        size = file.stat().st_size
        if not file.is_file():
            raise PathFileError(file, "is not a file")
        if size > MAX_PATH_FILE_BYTES:
            raise PathFileError(file, f"its {size:,} bytes are {limit}")
        with open(file, "rb") as handle:
            raw = handle.read(MAX_PATH_FILE_BYTES + 1)
    except FileNotFoundError:
        raise PathFileError(file, f"does not exist{_nearby_files(file)}") from None
    except OSError as exc:
        raise PathFileError(file, f"cannot be read ({exc.strerror or exc})") from None
    if len(raw) > MAX_PATH_FILE_BYTES:
        raise PathFileError(file, f"has grown {limit}")
    return raw


def _nearby_files(file: Path) -> str:
    """What the folder of a missing ``file`` holds instead: its CSV files."""
    folder = file.parent
    if not folder.is_dir():
        return f" (nor does its folder {str(folder)!r})"
    return f"; CSV files in {str(folder)!r}: {_listing(p.name for p in folder.glob('*.csv'))}"


def _parse_rows(file: str | PathLike[str], raw: bytes) -> tuple[np.ndarray, ...]:
    """(times (n,), positions (n, 3), 1-based line numbers (n,)) of the data rows of ``raw``.

    The rows are read by ``np.loadtxt``; only when it refuses them are they read again one by
    one, to name the line at fault (the same rule either way: 4 cells that ``float`` reads).
    """
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise PathFileError(file, f"byte {raw[exc.start]:#04x} is not UTF-8 text", line) from None
    lines = text.split("\n")
    content = [(number, line) for number, line in enumerate(lines, start=1) if line.strip()]
    if content:  # the first line may name the columns
        number, line = content[0]
        cells = line.split(",")
        if len(cells) == len(CSV_COLUMNS) and not any(map(_is_number, cells)):
            _check_header(file, cells, number)
            content = content[1:]
    values = _table([line for _, line in content])
    if values is None:
        values = np.array([_row(file, number, line) for number, line in content])
    data_lines = np.array([number for number, _ in content], dtype=int)
    if len(values) < MIN_CSV_ROWS:
        raise PathFileError(file, f"the file ends after {len(values)} data rows; a cubic spline "
                                  f"needs at least {MIN_CSV_ROWS}", len(lines))
    bad = np.argwhere(~np.isfinite(values))
    if bad.size:
        row, column = bad[0]
        value = float(values[row, column])
        raise PathFileError(file, f"column {CSV_COLUMNS[column]}: {value!r} is not a finite "
                                  f"number", int(data_lines[row]))
    t = values[:, 0]
    steps = np.flatnonzero(np.diff(t) <= 0.0)
    if steps.size:
        k = int(steps[0])
        before, after = float(t[k]), float(t[k + 1])
        raise PathFileError(file, f"t = {after!r} s does not increase from t = {before!r} s on "
                                  f"line {data_lines[k]}: t must increase strictly",
                            int(data_lines[k + 1]))
    return t, values[:, 1:], data_lines


def _table(lines: list[str]) -> np.ndarray | None:
    """The rows of ``lines`` as an (n, 4) array, or None when one of them is not 4 numbers."""
    if not lines:
        return np.empty((0, len(CSV_COLUMNS)))
    try:
        values = np.loadtxt(lines, delimiter=",", comments=None, ndmin=2, dtype=float)
    except ValueError:
        return None
    return values if values.shape[1] == len(CSV_COLUMNS) else None


def _row(file: str | PathLike[str], number: int, line: str) -> list[float]:
    """Line ``number`` as 4 numbers, or the :class:`PathFileError` that says why not."""
    cells = line.split(",")
    if len(cells) != len(CSV_COLUMNS):
        raise PathFileError(file, f"{len(cells)} columns in {line.strip()[:60]!r}: expected "
                                  f"{len(CSV_COLUMNS)}, {', '.join(CSV_COLUMNS)}, separated by "
                                  f"commas", number)
    row = _numbers_of(cells)
    if row is None:
        column = next(i for i, cell in enumerate(cells) if not _is_number(cell))
        raise PathFileError(file, f"column {CSV_COLUMNS[column]}: {cells[column].strip()[:40]!r} "
                                  f"is not a number", number)
    return row


def _numbers_of(cells: list[str]) -> list[float] | None:
    """The cells as floats (white space around them, NaN and ±inf allowed), or None when one
    is not a number."""
    try:
        return [float(cell) for cell in cells]
    except ValueError:
        return None


def _is_number(cell: str) -> bool:
    return _numbers_of([cell]) is not None


def _check_header(file: str | PathLike[str], cells: list[str], number: int) -> None:
    names = [_UNIT.sub("", cell.strip().strip("\"'").strip()).lower() for cell in cells]
    if tuple(names) != CSV_COLUMNS:
        raise PathFileError(file, f"header {[c.strip() for c in cells]}: expected the columns "
                                  f"{', '.join(CSV_COLUMNS)} (a unit may follow, e.g. 't [s]')",
                            number)


# --- functions ------------------------------------------------------------------------------------
class FunctionPath(TaskPath):
    """X_d(t) [m], Ẋ_d(t) [m/s] (world frame) from a function of the user's.

    ``function(t)`` takes a 1-D array of times [s] (a copy) and returns (X_d, Ẋ_d), each of
    shape (len(t), 3) and finite; every call is checked, and a wrong result raises
    :class:`ParameterError` naming the function. It is given as a callable or by its import
    path ``"module:function"`` (a dotted attribute, e.g. ``"module:Class.method"``, works too).
    The path is defined for every t ≥ 0 as far as :meth:`check_span` knows. Ẋ_d must be the
    derivative of X_d; that is the function's promise, not checked here.

    Attributes:
        name: ``"module:function"``. ``source_sha256``: the hex SHA-256 of the module's source
            file (None when it has none), for result files.
    """

    kind = "function"

    def __init__(
        self, function: str | Callable[[np.ndarray], tuple[ArrayLike, ArrayLike]]
    ) -> None:
        if isinstance(function, str):
            self.name = function.strip()
            self.function = import_function(self.name)
        elif callable(function):
            self.function = function
            module = getattr(function, "__module__", type(function).__module__)
            self.name = f"{module}:{getattr(function, '__qualname__', type(function).__qualname__)}"
        else:
            raise ParameterError(f"path function {function!r}: expected a callable or its "
                                 f"import path 'module:function'")
        self.source_sha256 = source_sha256(self.function)

    def _sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        out = self.function(t.copy())
        try:
            xd, vd = out
        except (TypeError, ValueError):
            raise ParameterError(f"path function {self.name!r} returned a "
                                 f"{type(out).__name__}: expected a pair (X_d, Ẋ_d) of arrays "
                                 f"of shape ({t.size}, 3)") from None
        return self._checked("X_d", xd, t), self._checked("Ẋ_d", vd, t)

    def _checked(self, label: str, value: object, t: np.ndarray) -> np.ndarray:
        try:
            array = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise ParameterError(f"path function {self.name!r} returned a {label} that is not "
                                 f"an array of numbers: {type(value).__name__}") from None
        if array.shape != (t.size, 3):
            raise ParameterError(f"path function {self.name!r} returned {label} of shape "
                                 f"{array.shape} for {t.size} times: expected ({t.size}, 3)")
        bad = np.flatnonzero(~np.isfinite(array).all(axis=1))
        if bad.size:
            k = int(bad[0])
            raise ParameterError(f"path function {self.name!r} returned {label} = "
                                 f"{array[k].tolist()} at t = {t[k]:g} s: expected finite values")
        return array

    def describe(self) -> dict:
        """``kind``, the import path ``function`` and ``source_sha256``."""
        return {"kind": self.kind, "function": self.name, "source_sha256": self.source_sha256}

    def __repr__(self) -> str:
        return f"FunctionPath({self.name!r})"


def import_function(name: str) -> Callable:
    """The callable that the import path ``"module:function"`` names.

    Raises:
        ParameterError: a malformed name, a module that does not exist or fails to import, a
            missing attribute (listing the module's public callables) or one that is not
            callable (:func:`lcp_control.import_paths.import_callable`).
    """
    return import_callable(name, "path function", expected="a function",
                           example="mypaths:spiral")


# --- text form ------------------------------------------------------------------------------------
def parse_path(text: str, **circle_defaults: object) -> TaskPath:
    """The path that ``text`` describes (the module docstring's grammar).

    ``circle_defaults`` are the keywords of :class:`~lcp_control.trajectories.Circle`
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
