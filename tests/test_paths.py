"""Paths of waypoints, CSV files and functions, and their text form, against independent
computations: finite differences of positions, hand-computed times, a Circle's own samples."""

from __future__ import annotations

import hashlib
import json
import math

import numpy as np
import pytest

from lcp_control.core.exceptions import ParameterError
from lcp_control.paths import CsvPath, FunctionPath, PathFileError, format_path, parse_path
from lcp_control.paths.csv_path import MAX_PATH_FILE_BYTES
from lcp_control.paths.curves import Circle, FigureEight, Waypoints

PICK_AND_PLACE = np.array([[0.50, 0.10, 0.30], [0.40, 0.30, 0.30], [0.40, 0.30, 0.25],
                           [0.55, 0.05, 0.35], [0.50, 0.10, 0.30]])
#: The circle of the experiment's path fields (lcp_control.experiment.definition.PathSpec defaults).
PAPER_CIRCLE = {"center": (0.45, 0.15, 0.37), "radius": 0.10, "period": 5.0, "plane": "xy",
                "ramp": 0.5}


def _differences(path, start: float, stop: float, h: float):
    """Times, positions, velocities, and the central first and second differences of the
    positions on the grid start : h : stop (inner samples)."""
    t = np.arange(start, stop + h / 2, h)
    x, v = path.sample(t)
    speed = np.linalg.norm(x[2:] - x[:-2], axis=1) / (2 * h)
    accel = np.linalg.norm(x[2:] - 2 * x[1:-1] + x[:-2], axis=1) / h**2
    return t, x, v, speed, accel


# --- waypoints ------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("points", "v_max", "a_max"),
    [
        (PICK_AND_PLACE, 0.2, 1.0),     # 5–25 cm segments: both limits bind on some
        (PICK_AND_PLACE, 0.5, 0.2),     # acceleration binds everywhere
        (PICK_AND_PLACE, 0.05, 10.0),   # speed binds everywhere
    ],
)
def test_waypoint_limits_hold_at_every_sample_and_bind(points, v_max, a_max):
    """Finite differences of X_d on a 0.1 ms grid never exceed v_max or a_max, and on every
    segment one of them is reached (the time is the shortest this profile allows)."""
    path = Waypoints(points, v_max=v_max, a_max=a_max, dwell=0.3)
    t, _, _, speed, accel = _differences(path, -0.2, path.end_time + 0.2, 1e-4)
    assert speed.max() <= v_max * (1 + 1e-6)
    assert accel.max() <= a_max * (1 + 1e-6)
    inner = t[1:-1]
    for start, end in zip(path.departure_times[:-1], path.arrival_times[1:], strict=True):
        on = (inner > start) & (inner < end)
        assert max(speed[on].max() / v_max, accel[on].max() / a_max) > 0.999


def test_waypoint_segment_time_by_hand():
    """At v_max = 0.2 m/s, a_max = 1 m/s²: L = 0.1 m takes 15/8 · 0.1/0.2 = 0.9375 s (speed
    binds; acceleration alone would need 0.76 s), L = 0.01 m takes √(10/√3 · 0.01) = 0.2403 s
    (acceleration binds; speed alone would need 0.094 s)."""
    path = Waypoints([[0, 0, 0], [0.1, 0, 0], [0.1, 0.01, 0]], v_max=0.2, a_max=1.0)
    np.testing.assert_allclose(path.durations, [0.9375, math.sqrt(10 / math.sqrt(3) * 0.01)])


def test_waypoint_velocity_is_the_derivative_and_continuous():
    """Ẋ_d is the central difference of X_d, it changes by at most a_max·h from one sample to
    the next over the whole grid (joins included), and it is zero on both sides of a join."""
    a_max, h = 1.0, 1e-4
    path = Waypoints(PICK_AND_PLACE, v_max=0.2, a_max=a_max)  # no dwell: joins are instants
    t, x, v, _, _ = _differences(path, 0.0, path.end_time, h)
    fd = (x[2:] - x[:-2]) / (2 * h)
    # a central difference is off by at most h²/6 max‖X⃛_d‖, and ‖X⃛_d‖ ≤ 60 L/T³ (s‴ ≤ 60)
    lengths = np.linalg.norm(np.diff(PICK_AND_PLACE, axis=0), axis=1)
    jerk = np.max(60.0 * lengths / path.durations**3)
    assert np.abs(v[1:-1] - fd).max() <= h**2 / 6 * jerk
    assert np.abs(np.diff(v, axis=0)).max() <= a_max * h * (1 + 1e-9)
    joins = path.arrival_times[1:-1]
    _, before = path.sample(joins - 1e-9)
    _, after = path.sample(joins + 1e-9)
    np.testing.assert_allclose(before, 0.0, atol=1e-12)
    np.testing.assert_allclose(after, 0.0, atol=1e-12)


def test_waypoints_start_and_end_at_rest_and_hold_the_last_point():
    path = Waypoints(PICK_AND_PLACE, v_max=0.2, a_max=1.0, dwell=[0.0, 0.5, 0.0, 0.5, 0.0])
    x, v = path.sample(np.array([0.0, path.end_time, path.end_time + 1.0, path.end_time + 1e3]))
    np.testing.assert_allclose(x[0], PICK_AND_PLACE[0], atol=0)
    np.testing.assert_allclose(x[1:], np.tile(PICK_AND_PLACE[-1], (3, 1)), atol=1e-15)
    np.testing.assert_allclose(v, 0.0, atol=1e-15)


def test_waypoints_pass_through_every_point_at_its_stated_time():
    """Arrival times by hand: a_0 = 0, a_{i+1} = a_i + dwell_i + T_i."""
    durations, dwell = [1.0, 2.0, 1.5, 0.5], [0.2, 0.5, 0.0, 0.3, 0.1]
    path = Waypoints(PICK_AND_PLACE, durations=durations, dwell=dwell)
    arrivals = [0.0, 1.2, 3.7, 5.2, 6.0]
    np.testing.assert_allclose(path.arrival_times, arrivals, rtol=1e-15)
    x, v = path.sample(np.array(arrivals))
    np.testing.assert_allclose(x, PICK_AND_PLACE, atol=1e-15)
    np.testing.assert_allclose(v, 0.0, atol=1e-12)
    assert path.end_time == pytest.approx(6.1)


def test_dwell_holds_still():
    dwell = [0.4, 0.0, 0.7, 0.0, 0.0]
    path = Waypoints(PICK_AND_PLACE, v_max=0.2, a_max=1.0, dwell=dwell)
    for i in (0, 2):
        t = np.linspace(path.arrival_times[i], path.arrival_times[i] + dwell[i], 101)
        x, v = path.sample(t)
        np.testing.assert_allclose(x, np.tile(PICK_AND_PLACE[i], (t.size, 1)), atol=1e-15)
        np.testing.assert_allclose(v, 0.0, atol=0)
    assert path.departure_times[2] - path.arrival_times[2] == pytest.approx(0.7)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"points": [[0, 0, 0]], "durations": []}, r"expected k ≥ 2 rows of 3"),
        ({"points": [[0, 0, 0], [0, 0, 0]], "durations": [1]},
         r"points\[0\] and points\[1\] coincide"),
        ({"points": [[0, 0, 0], [1, 0, 0]]}, r"give either durations .* or both v_max"),
        ({"points": [[0, 0, 0], [1, 0, 0]], "durations": [1], "v_max": 1},
         r"give either durations"),
        ({"points": [[0, 0, 0], [1, 0, 0]], "v_max": 1}, r"a_max=None: expected a finite"),
        ({"points": [[0, 0, 0], [1, 0, 0]], "durations": [0.0]}, r"expected 1 finite times > 0"),
        ({"points": [[0, 0, 0], [1, 0, 0]], "durations": [1, 2]}, r"expected 1 finite times"),
        ({"points": [[0, 0, 0], [1, 0, 0]], "durations": [1], "dwell": [0, -1]},
         r"dwell=\[0.0, -1.0\]: expected one finite time ≥ 0"),
        ({"points": [[0, 0, math.nan], [1, 0, 0]], "durations": [1]}, r"finite coordinates"),
    ],
)
def test_bad_waypoints(kwargs, message):
    with pytest.raises(ParameterError, match=message):
        Waypoints(**kwargs)


# --- CSV files ------------------------------------------------------------------------------------
def _write_csv(path, t, x, header="t,x,y,z"):
    np.savetxt(path, np.column_stack([t, x]), delimiter=",", header=header, comments="",
               fmt="%.17g")
    return path


def test_spline_derivative_matches_central_differences(tmp_path):
    rng = np.random.default_rng(3)
    t = np.cumsum(rng.uniform(0.05, 0.3, 30))
    path = CsvPath(_write_csv(tmp_path / "random.csv", t, rng.normal(size=(30, 3))))
    h = 1e-6
    grid = np.linspace(t[0] + h, t[-1] - h, 5001)
    (x_plus, _), (x_minus, _), (_, v) = (path.sample(grid + h), path.sample(grid - h),
                                         path.sample(grid))
    np.testing.assert_allclose(v, (x_plus - x_minus) / (2 * h), atol=1e-6 * np.abs(v).max())
    x_rows, _ = path.sample(t)  # interpolating, not smoothing: it passes through every row
    np.testing.assert_allclose(x_rows, path.positions, atol=1e-12)


@pytest.mark.parametrize(("step", "position_tol", "velocity_tol"),
                         [(1e-3, 1e-11, 1e-7), (1e-2, 1e-7, 5e-5)])
def test_csv_of_a_circle_reproduces_the_circle(tmp_path, step, position_tol, velocity_tol):
    """The Circle sampled every ``step`` seconds over 10 s, read back with the not-a-knot
    spline, at 100 003 times between the rows. Measured: 1.7e-12 m and 1.1e-8 m/s at 1 ms,
    1.5e-8 m and 9.6e-6 m/s at 10 ms (the velocity's largest error is at the two ends)."""
    circle = Circle(PAPER_CIRCLE["center"], 0.1, 5.0, ramp=0.5)
    t = np.arange(0.0, 10.0 + step / 2, step)
    path = CsvPath(_write_csv(tmp_path / "circle.csv", t, circle.sample(t)[0]))
    grid = np.linspace(0.0, 10.0, 100003)
    (x, v), (xs, vs) = circle.sample(grid), path.sample(grid)
    assert np.abs(xs - x).max() < position_tol
    assert np.abs(vs - v).max() < velocity_tol


def test_clamped_spline_starts_and_ends_at_rest(tmp_path):
    t = np.linspace(0.0, 2.0, 9)
    x = np.column_stack([np.sin(t), np.cos(t), t])
    path = CsvPath(_write_csv(tmp_path / "c.csv", t, x), boundary="clamped")
    _, v = path.sample(np.array([0.0, 2.0]))
    np.testing.assert_allclose(v, 0.0, atol=1e-12)
    assert path.describe()["boundary"] == "clamped"


def test_csv_hash_identifies_the_content(tmp_path):
    t = np.linspace(0.0, 1.0, 5)
    file = _write_csv(tmp_path / "p.csv", t, np.zeros((5, 3)))
    first = CsvPath(file)
    assert first.sha256 == hashlib.sha256(file.read_bytes()).hexdigest()
    assert first.describe() == {"kind": "csv", "file": str(file), "sha256": first.sha256,
                                "rows": 5, "start": 0.0, "end": 1.0, "boundary": "not-a-knot"}
    _write_csv(file, t, np.ones((5, 3)))
    assert CsvPath(file).sha256 != first.sha256


def test_csv_header_is_optional_and_may_carry_units(tmp_path):
    rows = "0,0,0,0\n1,1,0,0\n2,2,0,0\n3,3,0,0\n"
    plain, units = tmp_path / "plain.csv", tmp_path / "units.csv"
    plain.write_text(rows)
    units.write_bytes(('"t [s]", x [m] ,y (m),Z\n\n' + rows + "\n").replace("\n", "\r\n")
                      .encode("utf-8-sig"))  # a spreadsheet's CSV: BOM, CRLF
    a, b = CsvPath(plain), CsvPath(units)
    np.testing.assert_array_equal(a.positions, b.positions)
    assert b.lines.tolist() == [3, 4, 5, 6]


def test_check_span_and_sampling_outside_the_file(tmp_path):
    file = tmp_path / "span.csv"
    file.write_text("t,x,y,z\n0.5,0,0,0\n1,1,0,0\n2,2,0,0\n5,3,0,0\n")
    path = CsvPath(file)
    path.check_span(4.5, start=0.5)
    with pytest.raises(PathFileError, match=r"line 5: the path ends at t = 5 s, before the "
                                            r"run's end at t = 10 s"):
        path.check_span(9.5, start=0.5)
    with pytest.raises(PathFileError, match=r"line 2: the path starts at t = 0.5 s, after the "
                                            r"run's start at t = 0 s"):
        path.check_span(4.0)
    with pytest.raises(PathFileError, match=r"line 5: t = 5.1 s is outside the file's times"):
        path.sample(np.array([1.0, 5.1]))
    path.sample(np.array([0.5 - 1e-12, 5.0 + 1e-12]))  # a grid's rounding is not refused
    with pytest.raises(ParameterError, match="finite duration"):
        path.check_span(math.nan)


BAD_FILES = [
    ("t,x,y,z\n0,0,0,0\n1,0,0,0\n1,1,1,1\n2,0,0,0\n", 4,
     "t = 1.0 s does not increase from t = 1.0 s on line 3: t must increase strictly"),
    ("0,0,0,0\n2,0,0,0\n1,1,1,1\n3,0,0,0\n", 3, "t = 1.0 s does not increase from t = 2.0 s"),
    ("t,x,y,z\n\n0,0,0,0\n\n1,0,0,0\n0.5,0,0,0\n2,0,0,0\n", 6,  # blank lines still count
     "t = 0.5 s does not increase from t = 1.0 s on line 5"),
    (b"t,x,y,z\r\n0,0,0,0\r\n1,1,0,0\r\n2,2,0\r\n3,3,0,0\r\n", 4, "3 columns in '2,2,0'"),
    ("t,x,y,z\n0,0,0,0\n1,nan,0,0\n2,0,0,0\n3,0,0,0\n", 3, "column x: nan is not a finite"),
    ("t,x,y,z\n0,0,0,0\n1,0,0,inf\n2,0,0,0\n3,0,0,0\n", 3, "column z: inf is not a finite"),
    ("t,x,y,z\n0,0,0,0\n1,abc,0,0\n2,0,0,0\n3,0,0,0\n", 3, "column x: 'abc' is not a number"),
    ("t,x,y,z\n0,0,0,0\nt,x,y,z\n2,0,0,0\n3,0,0,0\n", 3, "column t: 't' is not a number"),
    ("0,0,0,0\n1,0,0\n2,0,0,0\n3,0,0,0\n", 2, "3 columns in '1,0,0': expected 4, t, x, y, z"),
    ("t;x;y;z\n0;0;0;0\n", 1, "1 columns in 't;x;y;z': expected 4"),
    ("0,0,0,0,0\n", 1, "5 columns"),
    ("t,x,y,z\n0,0,0,0\n1,0,0,0\n2,0,0,0\n", 5,
     "the file ends after 3 data rows; a cubic spline needs at least 4"),
    ("", 1, "the file ends after 0 data rows"),
    ("time,x,y,z\n0,0,0,0\n1,0,0,0\n2,0,0,0\n3,0,0,0\n", 1,
     "header ['time', 'x', 'y', 'z']: expected the columns t, x, y, z"),
    (b"t,x,y,z\n0,0,0,0\n1,\xff,0,0\n", 3, "byte 0xff is not UTF-8 text"),
]


@pytest.mark.parametrize(("content", "line", "problem"), BAD_FILES)
def test_bad_csv_file_gives_one_line_naming_file_and_line(tmp_path, content, line, problem):
    file = tmp_path / "bad path.csv"
    file.write_bytes(content if isinstance(content, bytes) else content.encode())
    with pytest.raises(PathFileError) as caught:
        CsvPath(file)
    message = str(caught.value)
    assert "\n" not in message
    assert message.startswith(f"path file {str(file)!r}, line {line}: ")
    assert problem in message
    assert (caught.value.file, caught.value.line) == (str(file), line)
    error = caught.value  # and no chained error above it in a traceback
    assert error.__cause__ is None and (error.__context__ is None or error.__suppress_context__)


def test_missing_file_lists_the_csv_files_beside_it(tmp_path):
    (tmp_path / "circle.csv").write_text("")
    with pytest.raises(PathFileError, match=r"'.*circel\.csv': does not exist; CSV files in "
                                            r".*: \['circle.csv'\]"):
        CsvPath(tmp_path / "circel.csv")
    with pytest.raises(PathFileError, match=r"does not exist \(nor does its folder"):
        CsvPath(tmp_path / "no" / "such.csv")
    with pytest.raises(PathFileError, match=r"is not a file"):
        CsvPath(tmp_path)


def test_a_file_over_the_size_limit_is_refused_before_it_is_read(tmp_path):
    file = tmp_path / "huge.csv"
    with open(file, "wb") as handle:  # sparse: no 50 MiB written
        handle.truncate(MAX_PATH_FILE_BYTES + 1)
    with pytest.raises(PathFileError, match=r"huge.csv': its 52,428,801 bytes are over the "
                                            r"limit of 52,428,800 bytes for a path file"):
        CsvPath(file)


# --- functions ------------------------------------------------------------------------------------
MODULE = '''
import numpy as np

def line(t):
    x = np.column_stack([0.1 * t, 0.2 + 0 * t, 0.3 + 0 * t])
    v = np.column_stack([0.1 + 0 * t, 0 * t, 0 * t])
    return x, v

def flat(t):
    return np.zeros((t.size, 2)), np.zeros((t.size, 3))

def blows_up(t):
    x = np.zeros((t.size, 3))
    x[t > 1.0] = np.nan
    return x, np.zeros((t.size, 3))

def single(t):
    return np.zeros((t.size, 3))

CONSTANT = 3.0
'''


@pytest.fixture
def user_module(tmp_path, monkeypatch):
    (tmp_path / "user_paths.py").write_text(MODULE)
    monkeypatch.syspath_prepend(str(tmp_path))
    return tmp_path / "user_paths.py"


def test_function_path_by_import_path(user_module):
    path = parse_path("user_paths:line")
    assert isinstance(path, FunctionPath)
    t = np.linspace(0.0, 2.0, 7)
    x, v = path.sample(t)
    np.testing.assert_allclose(x[:, 0], 0.1 * t)
    np.testing.assert_allclose(v, np.tile([0.1, 0.0, 0.0], (7, 1)))
    assert path.describe() == {
        "kind": "function", "function": "user_paths:line",
        "source_sha256": hashlib.sha256(user_module.read_bytes()).hexdigest()}


@pytest.mark.parametrize(
    ("name", "message"),
    [
        ("user_paths:flat", r"'user_paths:flat' returned X_d of shape \(4, 2\) for 4 times: "
                            r"expected \(4, 3\)"),
        ("user_paths:blows_up", r"'user_paths:blows_up' returned X_d = \[nan, nan, nan\] at "
                                r"t = 2 s: expected finite values"),
        ("user_paths:single", r"'user_paths:single' returned a ndarray: expected a pair"),
    ],
)
def test_function_path_checks_what_it_returns(user_module, name, message):
    with pytest.raises(ParameterError, match=message):
        FunctionPath(name).sample(np.array([0.0, 0.5, 1.0, 2.0]))


def test_function_path_of_a_callable_names_it():
    def spiral(t):
        return np.zeros((t.size, 3)), np.full((t.size, 3), np.inf)

    path = FunctionPath(spiral)
    assert path.name.endswith(":test_function_path_of_a_callable_names_it.<locals>.spiral")
    with pytest.raises(ParameterError, match=r"spiral' returned Ẋ_d = \[inf, inf, inf\]"):
        path.sample(np.array([0.0]))


@pytest.mark.parametrize(
    ("name", "message"),
    [
        ("no_such_module_xyz:f", r"'no_such_module_xyz:f': no module named 'no_such_module_xyz'"),
        ("user_paths:lin", r"module 'user_paths' has no 'lin'. Did you mean 'line'\? Available "
                           r"callables: \['blows_up', 'flat', 'line', 'single'\]"),
        ("user_paths:CONSTANT", r"'user_paths:CONSTANT' is a float, not a function"),
    ],
)
def test_function_import_errors(user_module, name, message):
    with pytest.raises(ParameterError, match=message):
        parse_path(name)


# --- text form ------------------------------------------------------------------------------------
TEXTS = [
    "circle",
    "circle:0.4,0.1,0.3@radius=0.05,period=4,plane=xz,grow=yes",
    "figure-eight@radius=0.05",
    " figure-eight : 0, 0.3, 0.5 @ plane=yz ",
    "waypoints:0.5,0.1,0.3/0.5;0.4,0.3,0.3/0.5;0.5,0.1,0.3@v=0.2,a=1.0",
    "waypoints:0.5,0.1,0.3;0.4,0.3,0.3;0.4,0.3,0.25/1@T=2;0.5",
]


@pytest.mark.parametrize("text", TEXTS)
def test_text_round_trips(text):
    """parse → format → parse gives the same description and the same samples, and the
    description survives JSON."""
    path = parse_path(text, **PAPER_CIRCLE)
    again = parse_path(format_path(path))
    assert again.describe() == path.describe() == json.loads(json.dumps(path.describe()))
    assert format_path(path.describe()) == format_path(again)
    t = np.linspace(0.0, 12.0, 301)
    for a, b in zip(path.sample(t), again.sample(t), strict=True):
        np.testing.assert_array_equal(a, b)


def test_csv_and_function_texts_round_trip(tmp_path, user_module):
    file = _write_csv(tmp_path / "a:b@c.csv", np.arange(5.0), np.eye(5, 3))  # : and @ in it
    for text in (f"csv:{file}", f"csv@boundary=clamped:{file}", "user_paths:line"):
        path = parse_path(text)
        assert format_path(path) == text
        assert parse_path(format_path(path)).describe() == path.describe()
    assert parse_path(f"csv: {file} ").describe()["sha256"] == CsvPath(file).sha256
    assert parse_path(f"csv @ boundary = clamped : {file}").boundary == "clamped"


def test_circle_text_takes_the_defaults_and_the_text_wins():
    circle = parse_path("circle", **PAPER_CIRCLE, grow=True)
    assert circle.describe() == Circle(**PAPER_CIRCLE, grow=True).describe()
    assert parse_path("circle@radius=0.05", **PAPER_CIRCLE).radius == 0.05
    eight = parse_path("figure-eight", **PAPER_CIRCLE, grow=True, phase=1.0)  # it takes neither
    assert eight.describe() == FigureEight(**PAPER_CIRCLE).describe()
    t = np.linspace(0, 6, 50)
    np.testing.assert_array_equal(parse_path("circle", **PAPER_CIRCLE).sample(t)[0],
                                  Circle(**PAPER_CIRCLE).sample(t)[0])


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("", r"path '': unknown kind ''; expected circle, figure-eight, waypoints"),
        ("circel", r"unknown kind 'circel' \(did you mean 'circle'\?\)"),
        ("waypoint:1,2,3;4,5,6@v=1,a=1", r"unknown kind 'waypoint' \(did you mean 'waypoints'"),
        ("circle:1,2@radius=1", r"center \[m\] '1,2': expected 3 numbers"),
        ("circle:1,2,3@radius=-1", r"'circle:1,2,3@radius=-1': radius=-1.0: expected a finite"),
        ("circle@radius", r"option 'radius': expected KEY=VALUE"),
        ("circle@radius=1,radius=2", r"option 'radius' is given twice"),
        ("circle@size=1", r"circle has no option 'size'; options: \['radius', 'period'"),
        ("circle@grow=maybe", r"grow='maybe': expected yes or no"),
        ("circle@plane=xx", r"plane='xx': expected one of"),
        ("figure-eight@phase=1", r"figure-eight has no option 'phase'"),
        ("circlex", r"unknown kind 'circlex'"),
        ("circle@period=abc", r"period: 'abc' is not a number"),
        ("circle@period=nan", r"period: 'nan' is not a finite number"),
        ("waypoints:1,2,3;4,5,6", r"expected waypoints:X,Y,Z;X,Y,Z;...@v=SPEED"),
        ("waypoints:1,2,3;4,5@v=1,a=1", r"point 2 \[m\] '4,5': expected 3 numbers"),
        ("waypoints:1,2,3;4,5,6/x@v=1,a=1", r"dwell of point 2 \[s\]: 'x' is not a number"),
        ("waypoints:1,2,3;4,5,6/-1@v=1,a=1", r"dwell=\[0.0, -1.0\]: expected one finite"),
        ("waypoints:1,2,3;4,5,6@v=1", r"timing 'v=1': expected v=SPEED,a=ACCELERATION"),
        ("waypoints:1,2,3;4,5,6@v=1,a=1,T=2", r"timing .*: expected v=SPEED"),
        ("waypoints:1,2,3;4,5,6@T=1;2", r"durations=\[1.0, 2.0\]: expected 1 finite times"),
        ("waypoints:1,2,3;4,5,6@v=-1,a=1", r"v_max=-1.0: expected a finite limit > 0"),
        ("waypoints:1,2,3@v=1,a=1", r"expected k ≥ 2 rows"),
        ("csv", r"path 'csv': expected csv:FILE"),
        ("csv:  ", r"expected csv:FILE"),
        ("csv@clamped:p.csv", r"option 'clamped': expected KEY=VALUE"),
        ("csv@smooth=1:p.csv", r"csv has no option \['smooth'\]; options: \['boundary'\]"),
        ("csv@boundary=natural:p.csv", r"boundary='natural': expected one of \['not-a-knot', "),
        ("csv:no/such/file.csv", r"path file 'no/such/file.csv': does not exist"),
        ("1:2", r"unknown kind '1'"),
    ],
)
def test_parser_refuses_bad_text_by_name(text, message):
    with pytest.raises(ParameterError, match=message):
        parse_path(text, radius=0.1, period=5.0, center=(0.0, 0.0, 0.0))


def test_parser_refuses_missing_and_unknown_defaults():
    with pytest.raises(ParameterError, match=r"path 'circle': no center, radius, period given"):
        parse_path("circle")
    with pytest.raises(ParameterError, match=r"path 'circle': no center given, in the text or"):
        parse_path("circle", **PAPER_CIRCLE | {"center": None})
    with pytest.raises(ParameterError, match=r"unknown circle defaults \['radiu'\]"):
        parse_path("circle", radiu=0.1)


def test_sample_takes_one_dimensional_times():
    path = Waypoints(PICK_AND_PLACE, v_max=0.2, a_max=1.0)
    assert path.sample(0.0)[0].shape == (1, 3)
    with pytest.raises(ParameterError, match=r"times of shape \(2, 2\): expected a 1-D array"):
        path.sample(np.zeros((2, 2)))


def test_the_engine_runs_a_pick_and_place_on_the_scara():
    """A waypoint path fits the engine's interface: the SCARA's nominal run tracks a pick and
    place (dwell 0.2 s at pick and place) that starts at the paper circle's start point."""
    import dataclasses

    from lcp_control import Experiment
    from lcp_control.experiment.scenarios import build_run

    run = build_run(Experiment().replace({"sim.duration": 2.0}))
    start = run.trajectory.sample(0.0)[0][0]
    pick = ",".join(repr(float(c)) for c in start)
    path = parse_path(f"waypoints:{pick}/0.2;0.5,0.2,0.37/0.2;{pick}@v=0.2,a=1")
    path.check_span(2.0)
    result = dataclasses.replace(run, trajectory=path).simulate()
    assert result.diverged is None
    np.testing.assert_allclose(result.xd[-1], start, atol=1e-15)
    assert np.abs(result.x - result.xd).max() < 1e-3
