"""A run saved to HDF5 and loaded again is the same run, bit for bit; metrics and figures work on
it; a file that is not a result is refused in one line naming it; the result as a DataFrame."""

from __future__ import annotations

import dataclasses
import json
import math
import struct
import subprocess
import sys

import h5py
import numpy as np
import pytest
from custom_laws import NaNAfter  # tests/custom_laws.py

import lcp_control as lc
from lcp_control.core.exceptions import OptionalDependencyError, ResultFileError
from lcp_control.core.imports import source_sha256
from lcp_control.experiment import scenarios
from lcp_control.present import plots as plotting
from lcp_control.sim import result_file
from lcp_control.sim.engine import ClosedLoop, simulate_loops

SHORT = scenarios.Experiment().replace({"sim.duration": 0.3})
FRICTION = {"plant.drive.friction.coulomb": 0.46, "plant.drive.friction.static": 0.6,
            "plant.drive.friction.stribeck_velocity": 1.0,
            "plant.drive.friction.smoothing": 0.5, "plant.drive.friction.side": "motor"}
FLEXIBLE = {"plant.drive.flexibility.stiffness": 43.0, "plant.drive.flexibility.damping": 0.005}

#: Every kind of run whose result carries something of its own: P̂ (adaptive), a chattering
#: voltage and the conventional bound, measured signals (noise, sensor bandwidth, a dirty
#: derivative), digital control (rate, delay), the drive's states with the energy terms, and a
#: decimated long recording.
CASES = {
    "adaptive": (SHORT, "nominal"),
    "chattering": (SHORT, "uncertain-conventional"),
    "sensing": (SHORT.replace({"sensing.x.noise": 1e-4, "sensing.i.noise": 0.1,
                               "sensing.i.bandwidth": 200.0, "sensing.estimator": "dirty"}),
                "conventional"),
    "digital": (SHORT.replace({"sampling.rate": 500.0, "sim.dt": 5e-4, "sampling.delay": 2}),
                "nominal"),
    "drive": (SHORT.replace({"sim.duration": 0.2, "sim.dt": 2.5e-4, "plant.drive.energy": True,
                             **FRICTION, **FLEXIBLE}), "uncertain"),
    "decimated": (SHORT.replace({"sim.duration": 2.0, "sim.record_every": 7}), "uncertain"),
}


@pytest.fixture(scope="module")
def runs():
    """Each case's run (its plant too, for the energy balance) and its result."""
    out = {}
    for case, (experiment, scenario) in CASES.items():
        run = scenarios.build_run(experiment.with_scenario(scenario))
        out[case] = (run, run.simulate())
    return out


def assert_identical(a, b, where: str = "") -> None:
    """a and b are the same value: arrays of one dtype, shape and bytes; floats bit for bit
    (NaN included); containers of one kind, element by element; None only as None."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        assert isinstance(a, np.ndarray) and isinstance(b, np.ndarray), where
        assert a.dtype == b.dtype and a.shape == b.shape, (where, a.dtype, b.dtype,
                                                          a.shape, b.shape)
        assert a.tobytes() == b.tobytes(), where
    elif isinstance(a, dict):
        assert isinstance(b, dict) and list(a) == list(b), (where, a.keys(), b.keys())
        for key in a:
            assert_identical(a[key], b[key], f"{where}/{key}")
    elif isinstance(a, list | tuple):
        assert type(a) is type(b) and len(a) == len(b), (where, a, b)
        for k, (x, y) in enumerate(zip(a, b, strict=True)):
            assert_identical(x, y, f"{where}[{k}]")
    elif isinstance(a, float):
        assert isinstance(b, float), (where, a, b)
        assert struct.pack("<d", a) == struct.pack("<d", b), (where, a, b)
    else:
        assert type(a) is type(b) and a == b, (where, a, b)


def test_the_comparison_sees_one_ulp_a_dtype_and_none_against_empty():
    """assert_identical fails on each difference a faulty save or load could make."""
    x = np.linspace(0.0, 1.0, 5)
    for other in (np.nextafter(x, 2.0), x.astype(np.float32), x.reshape(5, 1), None):
        with pytest.raises(AssertionError):
            assert_identical(x, other)
    with pytest.raises(AssertionError):
        assert_identical({"a": (1, 2)}, {"a": [1, 2]})
    with pytest.raises(AssertionError):
        assert_identical(math.nan, -math.nan)
    assert_identical({"a": [math.nan, None]}, {"a": [math.nan, None]})


def _fields(result) -> dict:
    return {f.name: getattr(result, f.name) for f in dataclasses.fields(result)}


@pytest.mark.parametrize("case", list(CASES))
def test_a_saved_run_loads_bit_for_bit(case, runs, tmp_path):
    run, result = runs[case]
    result.provenance = {"experiment": '[law]\nname = "legendre"\n', "case": case}
    path = result.save(tmp_path / f"{case}.h5")
    loaded = lc.load_result(path)
    for name, value in _fields(result).items():
        assert_identical(value, getattr(loaded, name), name)
    # what each case is there for is present, not None or empty
    if case == "adaptive":
        assert loaded.coefficients.shape[1] == 11
    if case in ("sensing", "digital"):
        assert loaded.measured and loaded.t_sample.size
    if case == "drive":
        assert [n for n, _ in loaded.drive_state_columns][-4:] == list(lc.model.drive.ENERGY_TERMS)
        assert_identical(run.plant.energy_balance(result), run.plant.energy_balance(loaded))
    if case == "decimated":
        assert loaded.record_every == 7 and len(loaded.t) == 1000 // 7 + 1  # 2 s of 2 ms
    # the metrics of every step (streamed by the engine) and of the samples, as before
    assert_identical(result.summary(), loaded.summary())
    assert_identical(result.metrics(), loaded.metrics())
    assert loaded.summary()["C_f_mm"] > 0


@pytest.mark.parametrize("case", ["adaptive", "chattering"])
def test_figures_of_a_loaded_run_draw_the_same_data(case, runs, tmp_path):
    _, result = runs[case]
    loaded = lc.load_result(result.save(tmp_path / "run.h5"))
    draws = [plotting.plot_voltage, plotting.plot_error, plotting.plot_overview,
             plotting.plot_plane]
    if case == "adaptive":  # the conventional law has no coefficients to draw
        draws.append(plotting.plot_coefficients)
    for draw in draws:
        before, after = draw(result), draw(loaded)
        assert len(before.axes) == len(after.axes)
        for ax_a, ax_b in zip(before.axes, after.axes, strict=True):
            lines_a, lines_b = ax_a.get_lines(), ax_b.get_lines()
            assert len(lines_a) == len(lines_b)
            for la, lb in zip(lines_a, lines_b, strict=True):
                np.testing.assert_array_equal(la.get_xydata(), lb.get_xydata())
                assert la.get_label() == lb.get_label()


def test_every_array_of_the_file_carries_its_unit_and_the_law_and_versions(runs, tmp_path):
    _, result = runs["sensing"]
    path = result.save(tmp_path / "run.h5")
    with h5py.File(path, "r") as handle:
        seen = []
        handle.visititems(lambda name, item: seen.append((name, item))
                          if isinstance(item, h5py.Dataset) else None)
        assert {"t", "q", "voltage", "measured/x"} <= {name for name, _ in seen}
        for name, dataset in seen:
            assert "unit" in dataset.attrs, name
        assert list(handle["q"].attrs["unit"]) == ["rad", "rad", "m"]  # the quill slides
        assert handle["t"].attrs["unit"] == "s"
        np.testing.assert_array_equal(handle["voltage"][()], result.voltage)
        law = json.loads(handle.attrs["document:law"])
        versions = json.loads(handle.attrs["document:versions"])
        assert handle.attrs["dt"] == result.dt
    assert law["name"] == "conventional" and law["parameters"] == result.controller
    assert law["source_sha256"] == result.law_sha256 and len(law["source_sha256"]) == 64
    assert versions["lcp_control"] == lc.__version__
    assert versions["numpy"] == np.__version__ and versions["h5py"] == h5py.__version__
    assert versions["pin"]


def _one_line(error: pytest.ExceptionInfo, path) -> None:
    text = str(error.value)
    assert "\n" not in text and str(path) in text


def test_a_file_that_is_not_a_result_is_refused_in_one_line_naming_it(runs, tmp_path):
    _, result = runs["adaptive"]
    good = result.save(tmp_path / "good.h5")
    raw = good.read_bytes()
    cases = {}
    cases["truncated"] = tmp_path / "truncated.h5"
    cases["truncated"].write_bytes(raw[:len(raw) // 2])
    cases["text"] = tmp_path / "notes.h5"
    cases["text"].write_text("t,x\n0,1\n")
    cases["foreign"] = tmp_path / "foreign.h5"
    with h5py.File(cases["foreign"], "w") as handle:
        handle["data"] = np.arange(3)
    cases["newer"] = tmp_path / "newer.h5"
    cases["newer"].write_bytes(raw)
    with h5py.File(cases["newer"], "r+") as handle:
        handle.attrs["format_version"] = result_file.FORMAT_VERSION + 1
    cases["missing"] = tmp_path / "missing.h5"
    expected = {"truncated": "truncated or damaged", "text": "not an HDF5 file",
                "foreign": "not an lcp-control result", "newer": "newer than this",
                "missing": "no such result file"}
    for case, path in cases.items():
        with pytest.raises(ResultFileError, match=expected[case]) as error:
            lc.load_result(path)
        _one_line(error, path)
    lc.load_result(good)  # the untouched file still loads


def test_a_result_file_without_a_part_of_a_result_is_refused(runs, tmp_path):
    _, result = runs["adaptive"]
    path = result.save(tmp_path / "part.h5")
    with h5py.File(path, "r+") as handle:
        del handle["current"]
    with pytest.raises(ResultFileError, match="'current' is missing") as error:
        lc.load_result(path)
    _one_line(error, path)


def test_to_dataframe_names_each_column_with_its_unit(runs):
    _, result = runs["drive"]
    frame = result.to_dataframe()
    assert frame.index.name == "t [s]"
    np.testing.assert_array_equal(frame.index.to_numpy(), result.t)
    names = result.dof_names
    assert names == ("shoulder", "elbow", "quill")
    np.testing.assert_array_equal(frame["q[quill] [m]"], result.q[:, 2])
    np.testing.assert_array_equal(frame["q_dot[elbow] [rad/s]"], result.q_dot[:, 1])
    np.testing.assert_array_equal(frame["voltage[shoulder] [V]"], result.voltage[:, 0])
    np.testing.assert_array_equal(frame["xd_dot[y] [m/s]"], result.xd_dot[:, 1])
    np.testing.assert_array_equal(frame["error [m]"], result.error)
    np.testing.assert_array_equal(frame["drive_state[input_J] [J]"], result.drive_state[:, -4])
    np.testing.assert_array_equal(frame["drive_state[theta[quill]] [rad]"],
                                  result.drive_state[:, 2])
    assert all(column.endswith("]") and " [" in column for column in frame.columns)
    width = sum(a.shape[1] for a in (result.q, result.q_dot, result.current, result.voltage,
                                     result.voltage_command, result.x, result.xd,
                                     result.xd_dot, result.coefficients, result.drive_state))
    assert frame.shape == (len(result.t), width + 4)  # error, bound, ‖u_r‖, near_singular


def test_to_dataframe_without_pandas_says_which_extra_to_install(runs, monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)  # import pandas raises ImportError
    with pytest.raises(OptionalDependencyError, match=r"lcp-control\[tables\]") as error:
        runs["adaptive"][1].to_dataframe()
    assert "\n" not in str(error.value)


def test_importing_the_toolkit_needs_neither_pandas_nor_h5py():
    code = ("import sys, lcp_control; "
            "print(sorted(m for m in ('pandas', 'h5py') if m in sys.modules))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True)
    assert done.stdout.strip() == "[]"


def test_a_result_and_the_toolkits_objects_say_what_they_are_in_one_short_line():
    """A 0.5 s SCARA run's repr once printed its arrays whole (124,482 characters)."""
    run = scenarios.build_run(scenarios.Experiment().replace({"sim.duration": 0.5}))
    result = run.simulate()
    text = repr(result)
    assert len(text) < 500 and "\n" not in text
    cost = result.metrics()["C_f_mm"]
    for part in ("'scara'", "'legendre'", "0.5 s", f"{len(result.t)} samples", "not diverged",
                 f"C_f={cost:.4g} mm"):
        assert part in text
    html = result._repr_html_()
    assert html.startswith("<table>") and "scara" in html and f"{cost:.4g} mm" in html
    conventional = scenarios.build_run(
        scenarios.Experiment().replace({"sim.duration": 0.5}).with_scenario("conventional"))
    objects = [run.robot, run.plant, run.controller, run.controller.nominal,
               conventional.controller,
               scenarios.build_run(SHORT.with_scenario("no-robust")).controller]
    for obj in objects:
        text = repr(obj)
        assert len(text) < 500 and "\n" not in text, text
        assert text.startswith(type(obj).__name__ + "("), text
    assert "gamma=30000" in repr(run.controller) and "terms=11" in repr(run.controller)
    assert "v_max=[40., 40., 40.] V" in repr(run.plant)


def test_a_ur5_runs_repr_is_one_short_line(ur5):
    robot = ur5
    experiment = scenarios.arm_experiment(robot, changes={"sim.duration": 0.5})
    result = scenarios.build_run(experiment, robot=robot).simulate()
    text = repr(result)
    assert len(text) < 500 and "\n" not in text and "'ur5'" in text
    assert repr(result.to_dataframe().columns[0]) == "'q[shoulder_pan_joint] [rad]'"


def test_a_diverged_run_of_a_python_law_and_a_hand_built_result_load_bit_for_bit(tmp_path):
    run = scenarios.build_run(SHORT)
    loop = ClosedLoop(run.plant, NaNAfter(0.1005), run.trajectory, run.q0)
    [bad] = simulate_loops([loop], SHORT.sim.duration, SHORT.sim.dt)
    assert bad.diverged and bad.law_state.shape == (51, 0)
    assert bad.law_sha256 == source_sha256(NaNAfter)  # tests/custom_laws.py
    by_hand = lc.SimulationResult(
        **{name: getattr(bad, name) for name in ("t", "q", "q_dot", "current",
                                                 "voltage_command", "law_state", "bound",
                                                 "robust_voltage", "near_singular", "x", "xd",
                                                 "xd_dot", "v_max", "task_axes")},
        dt=bad.dt, feedback=bad.feedback, controller={"controller": "by hand"})
    assert by_hand.robot == "" and by_hand.totals is None and by_hand.prismatic is None
    for result in (bad, by_hand):
        loaded = lc.load_result(result.save(tmp_path / "run.h5"))
        for name, value in _fields(result).items():
            assert_identical(value, getattr(loaded, name), name)
        assert_identical(result.summary(), loaded.summary())
    assert "diverged: simulation diverged at t = 0.101 s" in repr(bad)
