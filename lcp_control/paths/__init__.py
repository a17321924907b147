"""Desired task-space paths X_d(t) [m], Ẋ_d(t) [m/s]: curves, waypoints, CSV files, functions,
their text form, and whether an arm can follow them (reach, voltage, placement).

Every path is a :class:`TaskPath`. The modules, lowest first: :mod:`.curves` (the path type and
the closed curves and waypoints), :mod:`.csv_path`, :mod:`.function_path`, :mod:`.text` (the
text form), :mod:`.feasibility` and :mod:`.placement`.
"""

from __future__ import annotations

from lcp_control.paths.csv_path import CsvPath, PathFileError
from lcp_control.paths.curves import Circle, FigureEight, TaskPath, Waypoints
from lcp_control.paths.function_path import FunctionPath
from lcp_control.paths.text import (
    CURVES,
    PATH_KINDS,
    SWEEPABLE,
    format_path,
    names_center,
    parse_path,
    path_kind,
    with_option,
)

__all__ = [
    "CURVES", "PATH_KINDS", "SWEEPABLE", "Circle", "CsvPath", "FigureEight", "FunctionPath",
    "PathFileError", "TaskPath", "Waypoints", "format_path", "names_center", "parse_path",
    "path_kind", "with_option",
]
