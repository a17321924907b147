"""Desired paths from CSV files: a cubic spline through the rows t, x, y, z of a file."""

from __future__ import annotations

import hashlib
import re
from os import PathLike
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline

from lcp_control.core.exceptions import ParameterError, _listing
from lcp_control.paths.curves import TaskPath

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
_UNIT = re.compile(r"\s*(\[[^\]]*\]|\([^)]*\))$")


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
