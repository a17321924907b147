"""Paths of one's own in runs and studies: path.shape through the stages, the checks before the
run, lcp-bench, sweeps, Monte-Carlo, resume and the figures, each against an independent
computation (a Circle's own samples, hand-computed times and distances, the file's bytes)."""

from __future__ import annotations

import hashlib
import json
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from unit_keys import missing_units  # tests/unit_keys.py

import lcp_control as lc
from lcp_control import paths, study
from lcp_control.cli import bench
from lcp_control.core.exceptions import StudyFolderError
from lcp_control.core.time_grid import stage_times
from lcp_control.experiment import stages
from lcp_control.experiment.scenarios import Experiment, build_run, record
from lcp_control.model.variations import VariationSpec
from lcp_control.paths.curves import Circle, Waypoints
from lcp_control.present import plots as plotting

#: The paper circle's start on the SCARA, and a pick-and-place cycle from it (dwell 0.3 s).
START = (0.55, 0.15, 0.37)
CYCLE = "waypoints:0.55,0.15,0.37/0.3;0.4,0.3,0.3/0.3;0.55,0.15,0.37@v=0.2,a=1"
#: The SCARA's reach in the horizontal plane: l1 + l2 [m], about the base's axis at x = y = 0.
REACH = 0.7


def run_cli(capsys, *args) -> tuple[int, str, str]:
    code = bench.main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


def write_csv(file: Path, t: np.ndarray, x: np.ndarray, header: bool = True) -> Path:
    lines = ["t [s], x [m], y [m], z [m]"] if header else []
    lines += [",".join(repr(float(v)) for v in (ti, *xi)) for ti, xi in zip(t, x, strict=True)]
    file.write_text("\n".join(lines) + "\n")
    return file


# --- the default path -----------------------------------------------------------------------------
def test_the_default_path_is_the_papers_circle_sample_for_sample(scara):
    """path.shape = "circle" is Circle(center, radius, period, plane, ramp) of the path, to the
    last bit on the engine's stage-time grid, and its row records it with its parameters."""
    experiment = Experiment().replace({"sim.duration": 0.5})
    run = build_run(experiment, robot=scara)
    path = experiment.path
    own = Circle(path.center, path.radius, path.period, path.plane, path.ramp)
    times = stage_times(0.0, experiment.sim.dt, 0, 250)
    for mine, theirs in zip(run.trajectory.sample(times), own.sample(times), strict=True):
        np.testing.assert_array_equal(mine, theirs)
    row = json.loads(json.dumps(record(run, run.simulate())))
    assert row["path"] == {"kind": "circle", "center": [0.45, 0.15, 0.37], "radius": 0.1,
                           "period": 5.0, "plane": "xy", "ramp": 0.5, "phase": 0.0,
                           "grow": False}
    assert not missing_units(row)


def test_a_circle_written_as_csv_reproduces_the_circle_run(tmp_path, scara):
    """The paper's nominal run on the circle sampled every 2 ms into a CSV file: C_f within
    1e-6 relative of the circle's own; the row names the file and the SHA-256 of its bytes."""
    experiment = Experiment().replace({"sim.duration": 4.0})
    circle = build_run(experiment, robot=scara)
    t = np.arange(0.0, 4.0 + 1e-9, 2e-3)
    file = write_csv(tmp_path / "circle.csv", t, circle.trajectory.sample(t)[0])
    csv_run = build_run(experiment.replace({"path.shape": f"csv:{file}"}), robot=scara)
    np.testing.assert_allclose(csv_run.q0, circle.q0, atol=1e-9)  # the same start, by IK
    expected = record(circle, circle.simulate())["C_f_mm"]
    row = record(csv_run, csv_run.simulate())
    assert row["C_f_mm"] == pytest.approx(expected, rel=1e-6)
    assert row["path"]["kind"] == "csv" and row["path"]["file"] == str(file)
    assert row["path"]["sha256"] == hashlib.sha256(file.read_bytes()).hexdigest()
    assert row["path"]["rows"] == t.size
    assert not missing_units(json.loads(json.dumps(row)))


# --- the checks before the run --------------------------------------------------------------------
@pytest.mark.slow
def test_an_unreachable_waypoint_is_refused_with_its_time_and_point(scara):
    """A waypoint at (0.8, 0.15) m, beyond the 0.7 m reach, held for 0.5 s: it is reached after
    the 0.25 m segment, which takes 15/8 · 0.25 / 0.2 = 2.34375 s (speed binds; acceleration
    alone would need √(10/√3 · 0.25) = 1.20 s). The refusal names the arrival there, the
    point, and its distance |(0.8, 0.15)| − 0.7 m from the reach."""
    path = "waypoints:0.55,0.15,0.37;0.8,0.15,0.37/0.5;0.55,0.15,0.37@v=0.2,a=1"
    with pytest.raises(lc.TrajectoryError) as refused:
        build_run(Experiment().replace({"path.shape": path, "sim.duration": 6.0}), robot=scara)
    found = re.search(r"leaves the workspace of 'scara': at t = (\d\.\d\d) s the path point "
                      r"\(([^)]*)\) m is (\d+\.\d) mm outside it", str(refused.value))
    assert found, str(refused.value)
    assert found.group(1) == f"{15 / 8 * 0.25 / 0.2:.2f}"
    assert found.group(2) == "0.8, 0.15, 0.37"
    assert float(found.group(3)) == pytest.approx((math.hypot(0.8, 0.15) - REACH) * 1e3,
                                                  abs=0.051)


def test_a_path_the_motors_cannot_drive_is_refused_with_joint_time_and_point(scara):
    """At 3 m/s and 50 m/s² the segment's peak acceleration needs more than ±40 V; the message
    names the joint, the time and the path point there (the path at that time, independently
    sampled)."""
    text = "waypoints:0.55,0.15,0.37;0.3,0.3,0.37@v=3,a=50"
    with pytest.raises(lc.TrajectoryError) as refused:
        build_run(Experiment().replace({"path.shape": text, "sim.duration": 2.0}), robot=scara)
    message = str(refused.value)
    found = re.search(r"joint '(\w+)' would need (-?\d+\.\d) V at t = (\d\.\d+) s "
                                    r"to follow the path, at the path point \(([^)]*)\) m", message)
    assert found, message
    assert found.group(1) in scara.dof_names and abs(float(found.group(2))) > 40.0
    when = float(found.group(3))
    point = paths.parse_path(text).sample(when)[0][0]
    np.testing.assert_allclose([float(c) for c in found.group(4).split(",")], point, atol=1e-4)


def test_a_start_off_the_path_is_refused_with_the_distance(scara):
    """start.q0 puts the tip elsewhere than the circle's start: refused, with the distance
    between the tip at q0 and the start (both computed here)."""
    q0 = (0.3, 1.2, 0.1)
    miss = np.linalg.norm(scara.tip_position(np.array(q0)) - START) * 1e3
    with pytest.raises(lc.TrajectoryError,
                       match=rf"does not start on the path: at t = 0 s .* {miss:.1f} mm from "
                             r"the path's start \(0\.55, 0\.15, 0\.37\) m"):
        stages.plan_path(Experiment().replace({"start.q0": q0}), scara, check=False)
    # q0 on the path's start plus the stated offset passes
    on_path, _ = scara.inverse_kinematics(np.add(START, [0.003, 0.0, 0.0]), np.array(q0))
    stages.plan_path(Experiment().replace({"start.q0": tuple(on_path), "start.offset": 0.003}),
                     scara, check=False)


def test_a_path_on_an_arm_is_in_world_coordinates_and_starts_on_it():
    """On an arm of arm_experiment, a waypoint path keeps its world coordinates: the arm starts
    with its tip on the path's first point (inverse kinematics from the placement's pose)."""
    robot = lc.load_robot(Path(__file__).parent / "robots" / "planar2.urdf")
    placed = lc.experiment.scenarios.arm_experiment(robot, changes={"sim.duration": 1.0})
    tip = robot.tip_position(np.array(placed.start.q0))
    first, second = tip, tip + np.array([-0.02, 0.01, 0.0])
    text = (f"waypoints:{','.join(map(repr, first.tolist()))};"
            f"{','.join(map(repr, second.tolist()))}@v=0.05,a=0.5")
    experiment = lc.experiment.scenarios.arm_experiment(robot, changes={"sim.duration": 1.0,
                                                             "path.shape": text})
    assert experiment.start.q0 is None and experiment.start.guess == placed.start.q0
    run = build_run(experiment, robot=robot)
    np.testing.assert_allclose(robot.tip_position(run.q0)[list(run.robot.task_axes)],
                               first[list(run.robot.task_axes)], atol=1e-6)
    assert run.simulate().diverged is None


# --- lcp-bench: every bad path and file in one line -----------------------------------------------
BAD_FILES = {
    "decreasing.csv": ("0,0.55,0.15,0.37\n1,0.55,0.15,0.37\n0.5,0.55,0.15,0.37\n"
                       "2,0.55,0.15,0.37\n3,0.55,0.15,0.37\n", "line 3: t = 0.5 s does not "
                                                                "increase"),
    "nan.csv": ("0,0.55,0.15,0.37\n1,0.55,nan,0.37\n2,0.55,0.15,0.37\n3,0.55,0.15,0.37\n",
                "line 2: column y: nan is not a finite number"),
    "text.csv": ("0,0.55,0.15,0.37\n1,0.55,abc,0.37\n2,0.55,0.15,0.37\n3,0.55,0.15,0.37\n",
                 "line 2: column y: 'abc' is not a number"),
    "columns.csv": ("0,0.55,0.15,0.37\n1,0.55,0.15\n2,0.55,0.15,0.37\n3,0.55,0.15,0.37\n",
                    "line 2: 3 columns"),
    "short.csv": ("0,0.55,0.15,0.37\n1,0.55,0.15,0.37\n2,0.55,0.15,0.37\n",
                  "needs at least 4"),
    "span.csv": ("0,0.55,0.15,0.37\n0.5,0.55,0.15,0.37\n1,0.55,0.15,0.37\n1.5,0.55,0.15,0.37\n",
                 "line 4: the path ends at t = 1.5 s, before the run's end at t = 2 s"),
}


@pytest.mark.parametrize(
    ("path", "message"),
    [
        ("spiral", "path 'spiral': unknown kind 'spiral'"),
        ("waypoints:0.55,0.15,0.37;0.5,0.2,0.37", "expected waypoints:X,Y,Z"),
        ("waypoints:0.55,0.15,0.37;0.5,0.2@v=0.2,a=1", "point 2 [m] '0.5,0.2'"),
        ("waypoints:0.55,0.15,0.37;0.55,0.15,0.37@v=0.2,a=1", "coincide"),
        ("waypoints:0.55,0.15,0.37;0.5,0.2,0.37@v=0,a=1", "v_max=0.0"),
        ("circle@radius=-1", "radius=-1.0"),
        ("csv:missing.csv", "path file 'missing.csv': does not exist; CSV files in '.': "),
        ("nosuchmodule_lcp:path", "no module named 'nosuchmodule_lcp'"),
        ("lcp_control.paths:nosuch", "has no 'nosuch'"),
        # reached at √(10/√3 · 0.35) = 1.42 s, inside the 2 s run
        pytest.param("waypoints:0.55,0.15,0.37;0.9,0.15,0.37/1@v=1,a=1",
                     "s the path point (0.9, 0.15, 0.37) m", marks=pytest.mark.slow),
        *((f"csv:{name}", message) for name, (_, message) in BAD_FILES.items()),
    ],
)
def test_every_bad_path_is_one_line_through_lcp_bench(tmp_path, capsys, monkeypatch, path,
                                                      message):
    for name, (content, _) in BAD_FILES.items():
        (tmp_path / name).write_text(content)
    monkeypatch.chdir(tmp_path)
    code, out, err = run_cli(capsys, "--set", f"path.shape={path}", "--sizes", "11",
                             "--scenarios", "nominal", "--duration", "2",
                             "--out", tmp_path / "out")
    assert code == 2 and out == ""
    assert err.startswith("lcp-bench: error: ") and err.count("\n") == 1, err
    assert message in err
    assert not (tmp_path / "out").exists()


def test_a_path_file_over_the_size_limit_is_one_line_through_lcp_bench(tmp_path, capsys,
                                                                        monkeypatch):
    file = tmp_path / "big.csv"
    file.write_text("0,0.55,0.15,0.37\n" * 10)
    monkeypatch.setattr(paths.csv_path, "MAX_PATH_FILE_BYTES", 100)
    code, _, err = run_cli(capsys, "--set", f"path.shape=csv:{file}", "--out", tmp_path / "out")
    assert code == 2 and err.count("\n") == 1
    assert f"path file '{file}': its 170 bytes are over the limit of 100 bytes" in err


# --- studies --------------------------------------------------------------------------------------
def test_lcp_bench_runs_a_waypoint_path_and_records_it(tmp_path, capsys):
    code, _, _ = run_cli(capsys, "--set", f"path.shape={CYCLE}", "--sizes", "11",
                         "--scenarios", "nominal", "conventional", "--duration", "3",
                         "--out", tmp_path)
    assert code == 0
    document = json.loads((tmp_path / "results.json").read_text())
    assert document["experiment"]["path"]["shape"] == CYCLE
    assert not missing_units(document)
    expected = Waypoints([START, (0.4, 0.3, 0.3), START], v_max=0.2, a_max=1.0,
                         dwell=[0.3, 0.3, 0.0]).describe()
    for row in document["rows"]:
        assert row["path"].keys() == expected.keys() and row["path"]["kind"] == "waypoints"
        for key in ("points", "dwell", "durations", "v_max", "a_max", "arrival_times"):
            np.testing.assert_allclose(row["path"][key], expected[key], rtol=1e-15)
        assert row["final_error_mm"] < 1.0


def test_a_sweep_over_the_speed_limit_of_a_waypoint_path(tmp_path, capsys):
    """path.shape.v sets the limit in the path's text: each point's row carries it, and its
    segment times are the speed-bound ones, 15/8 · L / v (L = 0.2345 m, a = 10 m/s² never
    binds)."""
    text = "waypoints:0.55,0.15,0.37;0.4,0.3,0.3@v=0.2,a=10"
    options = ["--set", f"path.shape={text}", "--sizes", "11", "--scenarios", "nominal",
               "--duration", "4", "--sweep", "path.shape.v=0.1,0.2", "--out", tmp_path]
    code, out, _ = run_cli(capsys, *options)
    assert code == 0 and "path.shape.v" in out.splitlines()[0]
    rows = json.loads((tmp_path / "results.json").read_text())["rows"]
    length = math.dist(START, (0.4, 0.3, 0.3))
    assert sorted(r["path.shape.v"] for r in rows) == [0.1, 0.2]
    for row in rows:
        assert row["path"]["v_max"] == row["path.shape.v"]
        assert row["path"]["durations"] == pytest.approx([15 / 8 * length / row["path.shape.v"]])
    assert rows[0]["C_f_mm"] != rows[1]["C_f_mm"]
    code, out, _ = run_cli(capsys, *options)
    assert code == 0 and "0 runs simulated, 2 reused" in out


def test_a_sweep_over_an_option_the_path_has_not_is_refused(tmp_path, capsys):
    code, _, err = run_cli(capsys, "--set", f"path.shape={CYCLE}",
                           "--sweep", "path.shape.radius=0.05,0.1", "--out", tmp_path / "out")
    assert code == 2 and err.count("\n") == 1
    assert "a waypoints path has no option 'radius' to sweep; options to sweep: ['v', 'a']" in err


def test_monte_carlo_with_a_waypoint_path_runs_and_resumes(tmp_path, scara):
    experiment = Experiment().replace({"path.shape": CYCLE, "sim.duration": 3.0})
    plan = study.plan_monte_carlo(experiment, ["nominal"], 3, VariationSpec.parse(["mass=30%"]),
                                  robot=scara)
    result = study.run_study(plan, tmp_path)
    assert [r["index"] for r in result.rows] == [0, 1, 2]
    assert all(r["path"]["kind"] == "waypoints" and r["diverged"] is None for r in result.rows)
    assert len({r["C_f_mm"] for r in result.rows}) == 3  # three plants, three costs
    nominal = record(run := build_run(experiment, robot=scara), run.simulate())["C_f_mm"]
    assert nominal not in {r["C_f_mm"] for r in result.rows}
    again = study.run_study(plan, tmp_path)
    assert again.simulated == 0 and again.reused == 3


def test_a_csv_file_whose_content_changed_is_not_resumed(tmp_path, scara):
    """The runs of a CSV path are reused only while the file's bytes are the same."""
    t = np.linspace(0.0, 1.0, 11)
    seam = np.tile(START, (t.size, 1))
    file = write_csv(tmp_path / "seam.csv", t, seam + np.outer(t, [0, 0.01, 0]))
    experiment = Experiment().replace({"path.shape": f"csv:{file}", "sim.duration": 1.0})
    plan = study.plan_runs(experiment, [("nominal", 11)], robot=scara)
    study.run_study(plan, tmp_path / "out")
    assert study.run_study(plan, tmp_path / "out").reused == 1
    write_csv(file, t, seam + np.outer(t, [0, 0.02, 0]))
    with pytest.raises(StudyFolderError, match="path_content"):
        study.run_study(study.plan_runs(experiment, [("nominal", 11)], robot=scara),
                        tmp_path / "out")


# --- figures --------------------------------------------------------------------------------------
def test_figure_one_draws_the_path_in_its_plane_or_in_3d(scara):
    """A path in the xz plane is drawn in xz, a spatial one on 3-D axes, the circle in xy."""
    flat = "waypoints:0.55,0.15,0.37;0.5,0.15,0.32@v=0.2,a=1"
    one_second = Experiment().replace({"sim.duration": 1.0})
    result = build_run(one_second.replace({"path.shape": flat}), robot=scara).simulate()
    assert plotting.path_plane(result.xd) == "xz"
    ax = plotting.plot_plane(result).axes[0]
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("x [m]", "z [m]")
    spatial = build_run(one_second.replace({"path.shape": CYCLE}), robot=scara).simulate()
    assert plotting.path_plane(spatial.xd) is None
    assert plotting.plot_plane(spatial).axes[0].name == "3d"
    circle = build_run(one_second, robot=scara).simulate()
    assert plotting.path_plane(circle.xd) == "xy"


LISSAJOUS = '''
import numpy as np

def figure(t):
    """A 1 cm Lissajous figure about the paper circle's start, 1:2 in x and y [m, m/s]."""
    w = 2 * np.pi / 4.0
    x = np.column_stack([0.55 + 0.01 * np.sin(w * t), 0.15 + 0.01 * np.sin(2 * w * t),
                         0.37 + 0 * t])
    v = np.column_stack([0.01 * w * np.cos(w * t), 0.02 * w * np.cos(2 * w * t), 0 * t])
    return x, v
'''


def test_the_lcp_bench_script_runs_a_function_of_a_module_in_the_current_folder(tmp_path):
    """The console script (not python -m, whose folder is on sys.path anyway) imports
    MODULE:FUNCTION from the folder it runs in; the row names the function and hashes its
    module's source."""
    script = Path(sys.executable).with_name("lcp-bench")
    if not script.exists():
        pytest.skip("the lcp-bench script is not installed beside this interpreter")
    module = tmp_path / "lissajous.py"
    module.write_text(LISSAJOUS)
    done = subprocess.run([str(script), "--set", "path.shape=lissajous:figure", "--sizes", "11",
                           "--scenarios", "nominal", "--duration", "1", "--out", "out"],
                          cwd=tmp_path, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    [row] = json.loads((tmp_path / "out" / "results.json").read_text())["rows"]
    assert row["path"] == {"kind": "function", "function": "lissajous:figure",
                           "source_sha256": hashlib.sha256(module.read_bytes()).hexdigest()}
    assert row["final_error_mm"] < 1.0


@pytest.mark.parametrize("kind", ["csv", "function"])
def test_lcp_bench_monte_carlo_runs_a_csv_and_a_function_path(tmp_path, capsys, monkeypatch,
                                                               kind):
    """--monte-carlo with path.shape=csv:FILE and MODULE:FUNCTION: every drawn plant tracks
    the given path (its rows record it), and the plants give different costs."""
    monkeypatch.chdir(tmp_path)
    if kind == "csv":
        t = np.linspace(0.0, 1.0, 101)
        file = write_csv(tmp_path / "seam.csv", t,
                         np.tile(START, (t.size, 1)) + np.outer(t, [0, 0.01, 0]))
        path = f"csv:{file}"
    else:
        (tmp_path / "lissajous_mc.py").write_text(LISSAJOUS)
        monkeypatch.syspath_prepend(str(tmp_path))
        path = "lissajous_mc:figure"
    code, _, err = run_cli(capsys, "--set", f"path.shape={path}", "--sizes", "11",
                           "--scenarios", "nominal", "--duration", "1", "--monte-carlo", "3",
                           "--vary", "mass=30%",
                           "--out", tmp_path / "out")
    assert code == 0, err
    rows = json.loads((tmp_path / "out" / "results.json").read_text())["rows"]
    assert [r["index"] for r in rows] == [0, 1, 2]
    assert {r["path"]["kind"] for r in rows} == {kind}
    assert len({r["C_f_mm"] for r in rows}) == 3 and all(r["diverged"] is None for r in rows)
