"""``lcp-bench`` and the study runner: options, files, resume after a kill, lock, exit codes,
determinism, and the process-pool and Dask paths against the serial results.

Runs are short (0.3 s of simulated time) so the file stays fast; the numbers of the full study
are printed by ``lcp-bench`` itself and ``benchmarks/``. Nothing here waits on a clock: a study
killed on purpose is stopped at a point it reports itself (see :data:`PAUSING_STUDY`).
"""

from __future__ import annotations

import csv
import importlib.metadata
import io
import json
import os
import re
import signal
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import lcp_control
from lcp_control import load_robot
from lcp_control.cli import bench
from lcp_control.core import files
from lcp_control.experiment.scenarios import (
    PAPER_TERMS,
    SCENARIOS,
    Experiment,
    build_run,
    paper_study,
)
from lcp_control.study import TIMING_KEYS, StudyFolder, parse_sizes, plan_runs, plan_study, report
from lcp_control.study.design import StudyDesign, read_design

SHORT = ["--duration", "0.3", "--sizes", "11", "13"]
EXAMPLES = Path(__file__).parent.parent / "examples"


def run_cli(capsys, *args: str) -> tuple[int, str, str]:
    code = bench.main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


def stable(rows: list[dict]) -> list[dict]:
    """Rows without the timing fields: what must be bit-identical."""
    return [{k: v for k, v in row.items() if k not in TIMING_KEYS} for row in rows]


def identity(path: Path) -> tuple[int, int]:
    """Inode and mtime of a file. A rewrite (a new file renamed over it) changes the inode even
    within one tick of a coarse file-system clock."""
    info = path.stat()
    return info.st_ino, info.st_mtime_ns


def results(out: Path) -> dict:
    return json.loads((out / "results.json").read_text())


def short(changes: dict | None = None) -> Experiment:
    """The paper's experiment for 0.3 s, with ``changes`` (dotted fields)."""
    return Experiment().replace({"sim.duration": 0.3, **(changes or {})})


def experiment_of(out: Path) -> Experiment:
    """The experiment a study's results.json records, read back."""
    return Experiment.from_data(results(out)["experiment"])


@pytest.fixture(scope="module")
def serial(tmp_path_factory) -> Path:
    """The short study of every scenario, run serially once for the whole module."""
    out = tmp_path_factory.mktemp("serial")
    assert bench.main([*SHORT, "--out", str(out)]) == 0
    return out


# --- sizes and the default study ------------------------------------------------------------------
@pytest.mark.parametrize(
    ("tokens", "sizes"),
    [
        (["11", "13"], (11, 13)),
        (["11:19:2"], (11, 13, 15, 17, 19)),
        (["11:13"], (11, 12, 13)),
        (["13,11", "11"], (11, 13)),
        (["11 13:15"], (11, 13, 14, 15)),
    ],
)
def test_sizes_lists_and_inclusive_ranges(tokens, sizes):
    assert parse_sizes(tokens) == sizes


def test_defaults_are_the_papers_study():
    args = bench.build_parser().parse_args([])
    experiment = bench.experiment_from_args(args, load_robot("scara"))
    assert experiment == Experiment() and experiment.law.parameters == {}
    assert args.sizes is None and args.scenarios is None  # the design's defaults, then
    design = StudyDesign()
    plan = plan_study(experiment, design.sizes, design.scenarios)
    assert plan.sizes == PAPER_TERMS
    assert plan.scenarios == SCENARIOS
    assert args.jobs == 1 and args.format == "table"
    assert {build_run(spec.experiment).basis for spec in plan.runs
            if spec.scenario == "nominal"} == {"legendre"}
    # 5 sizes × 6 scenarios in the table; the basis-free scenarios are simulated once each.
    assert plan.uses_basis == {"nominal": True, "uncertain": True, "no-robust": False,
                               "conventional": False, "uncertain-no-robust": False,
                               "uncertain-conventional": False}
    assert len(plan.runs) == 5 * 2 + 4
    assert [r.key for r in plan.runs[:4]] == ["no-robust", "conventional",
                                              "uncertain-no-robust", "uncertain-conventional"]


# --- the files ------------------------------------------------------------------------------------
def test_study_writes_runs_csv_json_and_plot(serial):
    runs = sorted(p.stem for p in (serial / "runs").glob("*.json"))
    assert runs == sorted(["no-robust", "conventional", "uncertain-no-robust",
                           "uncertain-conventional", "nominal-legendre-11",
                           "nominal-legendre-13", "uncertain-legendre-11", "uncertain-legendre-13"])
    doc = results(serial)
    assert doc["versions"] == {
        "lcp_control": lcp_control.__version__, "pinocchio": pin.__version__,
        "numpy": np.__version__, "python": doc["versions"]["python"],
    }
    assert doc["experiment"] == json.loads(json.dumps(short().to_data()))
    assert experiment_of(serial) == short()
    # experiment.toml: the same experiment and the study's design, to run it again
    experiment, design = read_design(serial / "experiment.toml")
    assert experiment == short()
    assert (design.sizes, design.scenarios, design.sweep) == ((11, 13), SCENARIOS, {})
    assert doc["sizes"] == [11, 13] and doc["scenarios"] == list(SCENARIOS)
    rows = doc["rows"]
    assert [(r["terms"], r["scenario"]) for r in rows] == [
        (m, s) for m in (11, 13) for s in SCENARIOS
    ]
    for row in rows:
        for key in ("C_f_mm", "iae_ms", "rms_m", "max_abs_voltage_V", "final_error_mm", "feedback",
                    "wall_s", "step_cost_us", "sim_s_per_wall_s"):
            assert key in row
        assert row["shared"] == (row["scenario"] in ("no-robust", "conventional",
                                                     "uncertain-no-robust",
                                                     "uncertain-conventional"))
        assert row["shared"] != row["uses_basis"]
    # shared rows repeat one run; each basis scenario has exactly one best size
    by = {(r["terms"], r["scenario"]): r for r in rows}
    assert stable([by[11, "conventional"]])[0] == {**stable([by[13, "conventional"]])[0],
                                                    "terms": 11}
    for scenario in ("nominal", "uncertain"):
        best = [r for r in rows if r["scenario"] == scenario and r["best"]]
        assert len(best) == 1
        assert best[0]["C_f_mm"] == min(r["C_f_mm"] for r in rows if r["scenario"] == scenario)
    assert not any(r["best"] for r in rows if r["shared"])
    # feedback: the Legendre law reads less than the conventional bound
    assert by[11, "nominal"]["feedback"] == ["x", "q"]
    assert set(by[11, "conventional"]["feedback"]) > {"x", "q"}
    with open(serial / "results.csv", newline="") as handle:
        table = list(csv.DictReader(handle))
    assert len(table) == len(rows)
    assert float(table[0]["C_f_mm"]) == rows[0]["C_f_mm"]
    assert (serial / "results.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(serial.rglob("*.tmp"))


def test_table_format_marks_best_and_shared(serial, capsys):
    code, out, err = run_cli(capsys, *SHORT, "--out", serial)
    assert code == 0
    header = out.splitlines()[0]
    for column in ("terms", "scenario", "basis", "C_f [mm]", "IAE", "RMS", "max|v|", "final",
                   "feedback", "step [µs]", "sim s/s"):
        assert column in header
    assert "wall" not in header  # a batch's share is no law's cost
    lines = out.splitlines()
    assert sum(line.rstrip().endswith(" *") for line in lines) == 2  # nominal, uncertain
    assert sum(line.rstrip().endswith(" =") for line in lines) == 2 * 4  # sizes × shared
    assert "best:" in out and "0 runs simulated, 8 reused" in out
    assert "\r" not in err  # no progress bar when stderr is not a terminal


def test_csv_and_json_formats(serial, capsys):
    code, out, _ = run_cli(capsys, *SHORT, "--out", serial, "--format", "csv")
    assert code == 0
    rows = list(csv.DictReader(io.StringIO(out)))
    assert len(rows) == 12 and rows[0]["scenario"] == "nominal"
    code, out, _ = run_cli(capsys, *SHORT, "--out", serial, "--format", "json")
    assert code == 0
    assert stable(json.loads(out)["rows"]) == stable(results(serial)["rows"])


def test_progress_bar_only_on_a_terminal():
    class Terminal(io.StringIO):
        def isatty(self) -> bool:
            return True

    row = {"key": "nominal-legendre-11", "C_f_mm": 0.15}
    tty, pipe = Terminal(), io.StringIO()
    for stream in (tty, pipe):
        progress = bench.Progress(stream)
        progress(0, 2, None)
        progress(1, 2, row)
        progress.close()
    assert "1/2" in tty.getvalue() and "nominal-legendre-11" in tty.getvalue()
    assert pipe.getvalue() == ""


def test_one_table_for_study_rows_and_plain_runs(serial):
    """The table lcp-bench prints is report.table of the study's rows; a row of a plain run
    (scenarios.record, as the arm example prints) fits the same columns, with no mark."""
    rows = results(serial)["rows"]
    printed = report.table(rows).splitlines()
    # header, rule, rows, a blank line between the two sizes, a blank and three legend lines
    assert len(printed) == 2 + len(rows) + 1 + 4
    plain = {k: v for k, v in rows[0].items() if k not in ("key", "best", "shared")}
    line = report.table([plain]).splitlines()[2]
    assert line == printed[2].removesuffix(" *")
    assert f"{rows[0]['C_f_mm']:.4f}" in line and f"{1e3 * rows[0]['iae_ms']:.4f}" in line


# --- options --------------------------------------------------------------------------------------
@pytest.mark.parametrize("basis", ["chebyshev", "fourier"])
def test_other_bases(tmp_path, capsys, basis):
    code, _, _ = run_cli(capsys, "--duration", "0.2", "--sizes", "11", "--scenarios", "nominal",
                         "--set", f"law.basis={basis}", "--out", tmp_path)
    assert code == 0
    [row] = results(tmp_path)["rows"]
    assert row["basis"] == basis and row["name"] == f"nominal-{basis}-11"
    assert row["controller_parameters"]["basis"] == basis


def test_duration_dt_and_seed(tmp_path, capsys, serial):
    base = ["--sizes", "11", "--scenarios", "nominal", "--duration", "0.3"]
    assert run_cli(capsys, *base, "--dt", "5e-4", "--out", tmp_path / "dt")[0] == 0
    doc = results(tmp_path / "dt")
    assert doc["experiment"]["sim"]["dt"] == 5e-4 and doc["experiment"]["sim"]["duration"] == 0.3
    # each option reaches the run: the CLI's row is the direct run of that experiment
    direct = build_run(short({"sim.dt": 5e-4})).simulate().metrics()
    assert doc["rows"][0]["C_f_mm"] == pytest.approx(direct["C_f_mm"], rel=1e-12)
    assert run_cli(capsys, *base, "--set", "law.seed=7", "--out", tmp_path / "seed")[0] == 0
    seeded = results(tmp_path / "seed")
    assert seeded["experiment"]["law"]["parameters"]["seed"] == 7
    direct = build_run(short({"law.seed": 7})).simulate().metrics()
    assert seeded["rows"][0]["C_f_mm"] == pytest.approx(direct["C_f_mm"], rel=1e-12)
    # and the defaults would have given another number
    assert results(serial)["rows"][0]["C_f_mm"] != pytest.approx(direct["C_f_mm"], rel=1e-6)


def test_robot_by_example_robot_data_name(tmp_path, capsys):
    code, _, err = run_cli(capsys, "--robot", "ur5", "--duration", "0.2", "--sizes", "11",
                           "--scenarios", "nominal", "--out", tmp_path)
    assert code == 0, err
    doc = results(tmp_path)
    experiment = experiment_of(tmp_path)
    assert experiment.robot.source == "ur5" and experiment.path.center is None
    assert doc["rows"][0]["robot"] == "ur5" and not doc["rows"][0]["diverged"]


def test_robot_tip_frame_option(tmp_path, capsys):
    code, _, err = run_cli(capsys, "--robot", "ur5", "--tip", "wrist_3_link", "--duration", "0.2",
                           "--sizes", "11", "--scenarios", "nominal", "--out", tmp_path)
    assert code == 0, err
    assert results(tmp_path)["experiment"]["robot"]["tip"] == "wrist_3_link"


def test_robot_from_a_urdf_path(tmp_path, capsys):
    share = importlib.metadata.distribution("example-robot-data").locate_file("cmeel.prefix/share")
    urdf = Path(share) / "example-robot-data/robots/ur_description/urdf/ur5_robot.urdf"
    if not urdf.exists():
        pytest.skip("example-robot-data has no UR5 URDF")
    code, out, err = run_cli(capsys, "--robot", urdf, "--duration", "0.2", "--sizes", "11",
                             "--scenarios", "nominal", "--out", tmp_path)
    assert code == 0, err
    doc = results(tmp_path)
    assert doc["rows"][0]["robot"] == "ur5"
    experiment = experiment_of(tmp_path)
    assert experiment.robot.source == str(urdf) and experiment.path.center is None


def test_html_page_of_the_best_run(tmp_path, capsys):
    code, _, err = run_cli(capsys, "--duration", "0.2", "--sizes", "11", "--scenarios", "nominal",
                           "no-robust", "--out", tmp_path, "--html")
    assert code == 0, err
    page = (tmp_path / "best.html").read_text()
    assert page.lstrip().lower().startswith("<!doctype html") and "C_f = " in page


# --- determinism and the parallel paths -----------------------------------------------------------
def test_deterministic_across_studies(serial, tmp_path, capsys):
    assert run_cli(capsys, *SHORT, "--out", tmp_path)[0] == 0
    assert stable(results(tmp_path)["rows"]) == stable(results(serial)["rows"])


def test_process_pool_equals_serial(serial, tmp_path, capsys):
    code, _, err = run_cli(capsys, *SHORT, "--jobs", "2", "--out", tmp_path)
    assert code == 0, err
    assert stable(results(tmp_path)["rows"]) == stable(results(serial)["rows"])


@pytest.mark.dask
@pytest.mark.slow
@pytest.mark.lowest_versions
def test_dask_cluster_equals_serial(serial, tmp_path, capsys, dask_scheduler):
    code, _, err = run_cli(capsys, *SHORT, "--scheduler", dask_scheduler, "--out", tmp_path)
    assert code == 0, err
    assert stable(results(tmp_path)["rows"]) == stable(results(serial)["rows"])


# --- resume, force, other parameters, lock --------------------------------------------------------
def test_rerun_skips_finished_runs_and_force_redoes_them(serial, tmp_path, capsys):
    out = tmp_path / "study"
    assert run_cli(capsys, *SHORT, "--out", out)[0] == 0
    stamps = {p.name: identity(p) for p in (out / "runs").glob("*.json")}
    # more sizes: the finished runs are reused, only the new size runs
    assert run_cli(capsys, "--duration", "0.3", "--sizes", "11:15:2", "--out", out)[0] == 0
    doc = results(out)
    assert (doc["runs_reused"], doc["runs_simulated"]) == (8, 2)
    assert {p.name: identity(p) for p in (out / "runs").glob("*.json")
            if p.name in stamps} == stamps
    assert run_cli(capsys, *SHORT, "--out", out, "--force")[0] == 0
    doc = results(out)
    assert (doc["runs_reused"], doc["runs_simulated"]) == (0, 8)
    assert stable(doc["rows"]) == stable(results(serial)["rows"])


def test_folder_of_other_parameters_is_refused_unless_forced(serial, tmp_path, capsys):
    out = tmp_path / "study"
    base = ["--duration", "0.3", "--sizes", "11", "--scenarios", "nominal", "--out", out]
    assert run_cli(capsys, *base)[0] == 0
    before = (out / "results.json").read_bytes()
    code, _, err = run_cli(capsys, *base, "--set", "sensing.seed=3")
    assert code == 2
    assert "lcp-bench: error:" in err and "different parameters" in err
    assert "sensing.seed: 0 -> 3" in err and "--force" in err
    assert (out / "results.json").read_bytes() == before
    assert run_cli(capsys, *base, "--set", "sensing.seed=3", "--force")[0] == 0
    assert results(out)["experiment"]["sensing"]["seed"] == 3
    # a law's parameter is no parameter of the folder: the run's file name carries it, so
    # another value is another run beside the first, which stays
    first = identity(out / "runs" / "nominal-legendre-11.json")
    code, out_text, err = run_cli(capsys, *base, "--set", "sensing.seed=3", "--set", "law.seed=3")
    assert code == 0, err
    assert "1 runs simulated, 0 reused" in out_text
    assert identity(out / "runs" / "nominal-legendre-11.json") == first
    assert (out / "runs" / "nominal-legendre-11[seed=3].json").exists()
    assert results(out)["experiment"]["law"]["parameters"]["seed"] == 3


def test_concurrent_study_is_refused(tmp_path, capsys):
    out = tmp_path / "study"
    with StudyFolder(out).locked():  # what a running study holds
        code, _, err = run_cli(capsys, *SHORT, "--out", out)
    assert code == 2
    assert "another lcp-bench is writing to" in err
    assert not list(out.rglob("*.json"))


#: ``lcp-bench`` in a child process that stops itself at a known point and reports it on stdout,
#: then blocks reading stdin, which the test never writes: it waits there until it is killed.
#: argv: mode, count, lcp-bench arguments. Modes:
#:   saved    after ``count`` runs are saved (the study runner's progress callback);
#:   writing  inside the write of run ``count + 1``: its temporary file complete, not yet renamed.
PAUSING_STUDY = """
import os, sys
from lcp_control import bench

mode, count, argv = sys.argv[1], int(sys.argv[2]), sys.argv[3:]

def pause(where):
    print(where, flush=True)
    sys.stdin.read()  # returns only if the test closed the pipe (it died): then stop
    sys.exit("stdin closed before the study was killed")

if mode == "saved":
    class PausingProgress(bench.Progress):
        def __call__(self, done, total, row):
            super().__call__(done, total, row)
            if row is not None and done == count:
                pause(f"saved {done} of {total}")
    bench.Progress = PausingProgress
else:
    replace, renamed = os.replace, []
    def pausing_replace(src, dst):
        if os.path.basename(os.path.dirname(dst)) == "runs":
            if len(renamed) == count:
                pause(f"writing {os.path.basename(dst)}")
            renamed.append(dst)
        replace(src, dst)
    os.replace = pausing_replace
bench.main(argv)
sys.exit("the study finished without pausing")
"""
#: Safety net only, against a child that hangs before it pauses: it is then killed and the test
#: fails. The test never waits for this clock; it waits for the child's own report.
HANG_S = 900


class PausedStudy:
    """A child ``lcp-bench`` paused at a known point (:data:`PAUSING_STUDY`), killed on exit."""

    def __init__(self, tmp_path: Path, mode: str, count: int, args: list[str]) -> None:
        self.stderr = open(tmp_path / f"child-{mode}.err", "w+")  # a file: a pipe could fill
        self.proc = subprocess.Popen([sys.executable, "-c", PAUSING_STUDY, mode, str(count), *args],
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=self.stderr, text=True)
        self.watchdog = threading.Timer(HANG_S, self.proc.kill)
        self.watchdog.start()

    def wait_paused(self) -> str:
        """Block until the child reports its pause (or ends: then fail with its stderr)."""
        line = self.proc.stdout.readline().strip()
        if not line:
            self.proc.wait()
            self.stderr.seek(0)
            pytest.fail(f"the study ended (status {self.proc.returncode}) before pausing:\n"
                        f"{self.stderr.read()}")
        return line

    def kill(self) -> int:
        """SIGKILL the real process; return its exit status."""
        assert self.proc.poll() is None, "the paused study ended before it was killed"
        os.kill(self.proc.pid, signal.SIGKILL)
        return self.proc.wait()

    def __enter__(self) -> PausedStudy:
        return self

    def __exit__(self, *exc) -> None:
        self.watchdog.cancel()
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()
        self.proc.stdin.close()
        self.proc.stdout.close()
        self.stderr.close()


def run_files(out: Path) -> dict[str, tuple[dict, int]]:
    """Every run file of ``out``: its row (it must be whole JSON of its key) and identity."""
    found = {}
    for path in (out / "runs").glob("*.json"):
        row = json.loads(path.read_text())
        assert row["key"] == path.stem
        found[path.stem] = (row, identity(path))
    return found


@pytest.mark.skipif(not hasattr(signal, "SIGKILL"), reason="needs POSIX signals")
def test_killed_study_keeps_finished_runs_and_resumes(tmp_path, capsys):
    out = tmp_path / "study"
    args = ["--duration", "0.5", "--sizes", "11:25:2", "--scenarios", "nominal", "--out", str(out)]
    keys = [f"nominal-legendre-{m}" for m in range(11, 26, 2)]  # the serial order of the runs
    with PausedStudy(tmp_path, "saved", 3, args) as child:
        assert child.wait_paused() == "saved 3 of 8"
        # while it holds the folder, a second study on it is refused and writes nothing
        code, _, err = run_cli(capsys, *args)
        assert code == 2 and "another lcp-bench is writing to" in err
        assert child.kill() == -signal.SIGKILL
    assert not (out / "results.json").exists()
    finished = run_files(out)
    assert sorted(finished) == sorted(keys[:3])

    # the lock died with the process; exactly the saved runs are reused, unchanged
    code, _, err = run_cli(capsys, *args)
    assert code == 0, err
    doc = results(out)
    assert (doc["runs_reused"], doc["runs_simulated"]) == (3, 5)
    after = run_files(out)
    assert sorted(after) == sorted(keys)
    assert {k: after[k] for k in finished} == finished
    assert not list(out.rglob("*.tmp"))
    # and the table is the one of a study never interrupted
    args[-1] = str(tmp_path / "serial")
    assert run_cli(capsys, *args)[0] == 0
    assert stable(doc["rows"]) == stable(results(tmp_path / "serial")["rows"])


@pytest.mark.skipif(not hasattr(signal, "SIGKILL"), reason="needs POSIX signals")
def test_study_killed_while_writing_a_run_leaves_no_partial_file(tmp_path, capsys):
    out = tmp_path / "study"
    args = ["--duration", "0.3", "--sizes", "11", "13", "--scenarios", "nominal", "--out", str(out)]
    with PausedStudy(tmp_path, "writing", 1, args) as child:
        assert child.wait_paused() == "writing nominal-legendre-13.json"
        assert child.kill() == -signal.SIGKILL
    # the run being written exists only as a complete hidden temporary file
    assert sorted(run_files(out)) == ["nominal-legendre-11"]
    [tmp] = (out / "runs").glob(files.TEMPORARY_GLOB)
    assert tmp.name.startswith(".nominal-legendre-13.json.")
    assert json.loads(tmp.read_text())["key"] == "nominal-legendre-13"
    code, _, err = run_cli(capsys, *args)
    assert code == 0, err
    assert (results(out)["runs_reused"], results(out)["runs_simulated"]) == (1, 1)
    assert not list(out.rglob("*.tmp"))


def test_failed_write_keeps_the_old_file(tmp_path, monkeypatch):
    target = files.write_json(tmp_path / "a.json", {"x": 1})

    def failing_replace(src, dst):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(files.os, "replace", failing_replace)
    with pytest.raises(OSError, match="No space left"):
        files.write_json(target, {"x": 2})
    monkeypatch.undo()
    assert json.loads(target.read_text()) == {"x": 1}
    assert [p.name for p in tmp_path.iterdir()] == ["a.json"]  # no temporary file is left


def test_modules_import_and_lock_without_fcntl(tmp_path):
    """On Windows there is no fcntl: the study runner, lcp-bench, the report and the SCARA
    example still import, and the folder lock still refuses a second holder."""
    script = """
import importlib.util, sys, warnings
sys.modules["fcntl"] = None  # `import fcntl` now raises ImportError, as on Windows
warnings.simplefilter("ignore")  # filelock says it uses its portable lock on this POSIX
import lcp_control.cli.bench, lcp_control.core.files, lcp_control.study.report
from lcp_control.core.exceptions import StudyFolderError
from lcp_control.study import StudyFolder
spec = importlib.util.spec_from_file_location("scara_tracking", sys.argv[2])
spec.loader.exec_module(importlib.util.module_from_spec(spec))
folder = sys.argv[1]
with StudyFolder(folder).locked():
    try:
        with StudyFolder(folder).locked():
            sys.exit("a second holder took the lock")
    except StudyFolderError as exc:
        print("refused:", exc)
with StudyFolder(folder).locked():
    print("taken again after release")
"""
    done = subprocess.run([sys.executable, "-c", script, str(tmp_path / "out"),
                           str(EXAMPLES / "scara_tracking.py")], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert "refused: another lcp-bench is writing to" in done.stdout
    assert "taken again after release" in done.stdout


def test_paper_runs_as_a_study():
    """The example's study: the paper's runs and the full grid, rows by size, one run per row."""
    plan = plan_runs(short(), paper_study())
    assert plan.cells == (("nominal", 11), ("uncertain", 11), ("no-robust", 11),
                          ("conventional", 11), ("uncertain-no-robust", 11),
                          ("uncertain-conventional", 11), ("nominal", 13), ("nominal", 15),
                          ("nominal", 17), ("nominal", 19))
    assert sorted(r.key for r in plan.runs) == sorted(
        ["no-robust", "conventional", "uncertain-no-robust", "uncertain-conventional",
         "uncertain-legendre-11"] + [f"nominal-legendre-{m}" for m in PAPER_TERMS])
    assert plan.sizes == PAPER_TERMS and plan.scenarios == SCENARIOS


@pytest.mark.parametrize(
    ("cells", "message"),
    [([], "no runs given"), ([("nominal", 0)], "('nominal', 0)"),
     ([("nominal", "11")], "('nominal', '11')"), ([("robust", 11)], "'robust' does not exist")],
)
def test_bad_runs_are_refused_before_any_simulation(cells, message):
    with pytest.raises(lcp_control.LcpError, match=re.escape(message)):
        plan_runs(short(), cells)


# --- bad arguments: exit 2 with a message, never a traceback --------------------------------------
@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--sizes", "0"], "size 0"),
        (["--sizes", "abc"], "size 'abc'"),
        (["--sizes", "19:11"], "is empty"),
        (["--sizes", "11:19:0"], "step must be"),
        (["--sizes", "2000"], "terms=2000"),
        (["--scenarios", "nominal", "robust"], "Scenario 'robust' does not exist"),
        (["--set", "law.basis=hermite"], "basis 'hermite' is not known"),
        (["--dt", "0"], "sim.dt=0.0"),
        (["--dt", "-0.001"], "sim.dt=-0.001"),
        (["--duration", "0"], "sim.duration=0.0"),
        (["--duration", "-2"], "sim.duration=-2.0"),
        (["--robot", "no-such-robot"], "no-such-robot"),
        (["--jobs", "0"], "--jobs 0"),
        (["--robot", "ur5", "--tip", "tool00"], "Did you mean 'tool0'?"),
        (["--set", "sensing.i.noise=-0.1"], "sensing.i.noise: SensorModel.noise=-0.1"),
        (["--set", "sensing.x.noise=x"], "sensing.x.noise = 'x': expected a number"),
        (["--set", "sampling.rate=1000"], "above the simulation's 1/dt = 500 Hz"),
        (["--set", "sampling.rate=300"], "not a whole multiple of dt"),
        (["--set", "sensing.q.counts=0"], "sensing.q.counts: SensorModel encoder counts=0"),
        (["--set", "sensing.i.bits=0"], "sensing.i.bits: SensorModel ADC bits=0"),
        (["--set", "law.disturbance_bound=-1"], "disturbance_bound=-1"),
        (["--set", "sensing.estimator=difference"], "needs digital control"),
        # a delay is digital control's: without a rate there is none
        (["--set", "sampling.delay=1"], "sampling.rate: required"),
        (["--set", "plant.disturbance=ramp:1"], "unknown kind 'ramp'"),
        (["--set", "plant.disturbance=step:1"], "expected step:AMPLITUDE@TIME"),
        (["--set", "nosuch.field=1"], "nosuch: unknown field"),
        (["--sweep", "nosuch=1,2"], "nosuch: unknown field"),
        (["--sweep", "gamma=1,2"], "gamma: this field is now 'law.gamma'"),
        (["--sweep", "robot.source=1,2"], "robot.source holds no number"),
        (["--sweep", "law.terms=11,13"], "give them with --sizes"),
        (["--sweep", "law.gamma=1e5:1e3:log:3"], "empty range"),
        (["--sweep", "law.gamma=1:2:lin:0"], "empty range"),
        (["--sweep", "law.gamma=0:1e3:log:3"], "log range needs bounds > 0"),
        (["--sweep", "law.gamma"], "expected FIELD=VALUES"),
        (["--sweep", "law.seed=0.5,1"], "not a whole number"),
        (["--sweep", "sensing.seed=0.5,1"], "not a whole number"),
        (["--sweep", "sensing.i.noise=0,0.1", "--sweep", "sensing.i.noise=0,1"], "given twice"),
    ],
)
def test_bad_arguments_exit_2_with_a_message(tmp_path, capsys, args, message):
    code, out, err = run_cli(capsys, *args, "--out", tmp_path / "out")
    assert code == 2
    assert err.startswith("lcp-bench: error:") and message in err
    assert "Traceback" not in err and out == ""
    assert not (tmp_path / "out").exists()  # nothing is written for a bad command


@pytest.mark.parametrize("args", [["--dt", "abc"], ["--jobs", "x"], ["--format", "xml"],
                                  ["--no-such-option"]])
def test_malformed_arguments_exit_2_from_argparse(capsys, args):
    with pytest.raises(SystemExit) as exit_info:
        bench.main(args)
    assert exit_info.value.code == 2
    assert "lcp-bench: error:" in capsys.readouterr().err


def test_console_entry_point_exit_code(tmp_path):
    done = subprocess.run([sys.executable, "-m", "lcp_control.cli.bench", "--sizes", "19:11",
                           "--out", str(tmp_path)], capture_output=True, text=True)
    assert done.returncode == 2
    assert "lcp-bench: error:" in done.stderr and "Traceback" not in done.stderr


def test_gamma_and_lambda_reach_the_law(tmp_path, capsys):
    base = ["--sizes", "11", "--scenarios", "nominal", "--duration", "0.3"]
    assert run_cli(capsys, *base, "--set", "law.gamma=1e4", "--set", "law.lam=1e-3",
                   "--out", tmp_path)[0] == 0
    doc = results(tmp_path)
    given = doc["experiment"]["law"]["parameters"]
    assert (given["gamma"], given["lam"]) == (1e4, 1e-3)
    row = doc["rows"][0]
    assert (row["controller_parameters"]["gamma"], row["controller_parameters"]["lambda"]) == (
        1e4, 1e-3)
    direct = build_run(short({"law.gamma": 1e4, "law.lam": 1e-3})).simulate().metrics()
    assert row["C_f_mm"] == pytest.approx(direct["C_f_mm"], rel=1e-12)


def test_bound_norm_reaches_the_conventional_law(tmp_path, capsys):
    base = ["--sizes", "11", "--scenarios", "uncertain-conventional", "--duration", "0.3"]
    assert run_cli(capsys, *base, "--set", "law.bound_norm=spectral", "--out", tmp_path)[0] == 0
    row = results(tmp_path)["rows"][0]
    assert row["controller_parameters"]["matrix_norm"] == "spectral"
    conventional = short().with_scenario("uncertain-conventional")
    direct = build_run(conventional.replace({"law.bound_norm": "spectral"})).simulate().metrics()
    frobenius = build_run(conventional).simulate().metrics()
    assert row["C_f_mm"] == pytest.approx(direct["C_f_mm"], rel=1e-12)
    assert direct["C_f_mm"] != frobenius["C_f_mm"]
    with pytest.raises(lcp_control.ParameterError, match=r"matrix_norm='max': expected one of"):
        build_run(short({"law.bound_norm": "max"}).with_scenario("conventional"))


# --- sweeps and the sensing options ---------------------------------------------------------------
def test_sweep_parsing():
    from lcp_control.study.sweeps import parse_sweep, points

    sweep = parse_sweep(["law.gamma=1e3:1e5:log:3", "sensing.i.noise=0,0.01",
                         "sensing.seed=0:4:lin:5"])
    assert sweep[0] == ("law.gamma", (1e3, 1e4, 1e5))
    assert sweep[1] == ("sensing.i.noise", (0.0, 0.01))
    assert sweep[2] == ("sensing.seed", (0, 1, 2, 3, 4))
    assert all(isinstance(v, int) for v in sweep[2][1])
    grid = points(sweep)
    assert len(grid) == 3 * 2 * 5 and grid[0] == {"law.gamma": 1e3, "sensing.i.noise": 0.0,
                                                  "sensing.seed": 0}
    assert parse_sweep(["law.lam=1e-5:1e-3:lin:3"])[0][1] == pytest.approx(
        (1e-5, 5.05e-4, 1e-3))
    assert points(()) == [{}]


@pytest.mark.slow
def test_sweep_study_runs_every_point_and_resumes(tmp_path, capsys):
    """A sweep of two noise levels × two seeds: one row per point and scenario, carrying its
    values; the same command again reuses every run; the rows equal direct runs."""
    noise, seed = "sensing.i.noise", "sensing.seed"
    args = ["--sizes", "11", "--scenarios", "nominal", "conventional", "--duration", "0.3",
            "--set", "sampling.rate=500", "--set", "sensing.estimator=dirty",
            "--sweep", f"{noise}=0,0.05", "--sweep", f"{seed}=0,1", "--out", tmp_path]
    code, out, _ = run_cli(capsys, *args)
    assert code == 0 and noise in out.splitlines()[0]
    rows = results(tmp_path)["rows"]
    assert len(rows) == 2 * 2 * 2
    assert {(r[noise], r[seed], r["scenario"]) for r in rows} == {
        (n, s, c) for n in (0.0, 0.05) for s in (0, 1) for c in ("nominal", "conventional")}
    assert len({r["key"] for r in rows}) == 8
    for row in rows:
        direct = build_run(short({"sampling.rate": 500.0, "sensing.estimator": "dirty",
                                  noise: row[noise], seed: row[seed]}
                                 ).with_scenario(row["scenario"])).simulate()
        assert row["C_f_mm"] == pytest.approx(direct.metrics()["C_f_mm"], rel=1e-12)
        assert row["sensing"]["sensors"]["i"]["noise"] == row[noise]
    noisy = {r[seed]: r["C_f_mm"] for r in rows
             if r["scenario"] == "conventional" and r[noise] > 0}
    assert noisy[0] != noisy[1]  # the seed reaches the noise
    with open(tmp_path / "results.csv", newline="") as handle:
        header = next(csv.reader(handle))
    assert noise in header and seed in header
    assert (tmp_path / "results.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"  # the maps
    code, out, _ = run_cli(capsys, *args)
    assert code == 0 and "0 runs simulated, 8 reused" in out


def test_map_grid_and_default_position():
    from lcp_control.study import maps

    axes = ("law.gamma", "law.lam")
    rows = [{"scenario": "nominal", axes[0]: g, axes[1]: lam, "C_f_mm": g * lam,
             "saturation_fraction": [0.0, float(g > 2)]}
            for g in (1.0, 2.0, 4.0) for lam in (0.1, 0.2)]
    cost = maps.grid(rows, "nominal", axes, ((1.0, 2.0, 4.0), (0.1, 0.2)), "C_f_mm")
    np.testing.assert_allclose(cost, [[0.1, 0.2, 0.4], [0.2, 0.4, 0.8]])
    saturated = maps.grid(rows, "nominal", axes, ((1.0, 2.0, 4.0), (0.1, 0.2)), "saturation")
    np.testing.assert_array_equal(saturated, [[0, 0, 1], [0, 0, 1]])
    assert maps.position(2.0 * 2**0.5, (1.0, 2.0, 4.0)) == pytest.approx(1.5)  # log axis
    assert maps.position(1.5, (1.0, 2.0, 3.0)) == pytest.approx(0.5)  # linear axis
    assert maps.position(5.0, (1.0, 2.0, 4.0)) is None


def test_sweep_plans_check_every_size_and_the_moved_path():
    """Planning a sweep checks what a plan without one checks: every basis size, and the path
    again at every point of a field that moves it."""
    gamma = (("law.gamma", (1e3, 1e4)),)
    with pytest.raises(lcp_control.ParameterError, match="terms=2000"):
        plan_study(short(), [5, 2000], ["nominal"], sweep=gamma)
    # 10 s: two whole turns
    experiment = Experiment().replace({"path.center": (0.3, 0.15, 0.37), "path.radius": 0.05})
    plan_study(experiment, [11], ["nominal"])  # the base path fits
    with pytest.raises(lcp_control.TrajectoryError, match="leaves the workspace"):
        plan_study(experiment, [11], ["nominal"], sweep=(("path.radius", (0.05, 0.15)),))


def test_sweep_file_names_keep_every_value_apart():
    from lcp_control.study.sweeps import label, parse_sweep, points

    sweep = parse_sweep(["law.gamma=1e5:1.00001e5:lin:3"])
    labels = [label(p) for p in points(sweep)]
    assert len(set(labels)) == 3 and labels[0] == "law.gamma=100000.0"
    assert float(labels[1].split("=")[1]) == sweep[0][1][1]  # exact, read back


def test_sweep_over_a_legendre_only_field_runs_basis_free_laws_once(tmp_path, capsys):
    """γ is read by the Legendre law only: the conventional law's run is the same at every γ,
    so it is simulated once and its row repeated; the Legendre rows differ."""
    plan = plan_study(short(), [11], ["nominal", "conventional"],
                      sweep=(("law.gamma", (1e3, 1e4, 1e5)),))
    assert sorted(r.key for r in plan.runs) == sorted(
        ["conventional"] + [f"nominal-legendre-11@law.gamma={g!r}" for g in (1e3, 1e4, 1e5)])
    code, out, _ = run_cli(capsys, "--sizes", "11", "--scenarios", "nominal", "conventional",
                           "--duration", "0.3", "--sweep", "law.gamma=1e3,1e4,1e5",
                           "--out", tmp_path)
    assert code == 0 and "4 runs simulated" in out
    rows = results(tmp_path)["rows"]
    assert [r["law.gamma"] for r in rows if r["scenario"] == "conventional"] == [1e3, 1e4, 1e5]
    assert len({r["C_f_mm"] for r in rows if r["scenario"] == "conventional"}) == 1
    assert len({r["C_f_mm"] for r in rows if r["scenario"] == "nominal"}) == 3


@pytest.mark.parametrize(
    ("out", "reason"),
    [("/dev/null/x", "Not a directory"), ("/proc/lcp-bench-test", "No such file or directory")],
)
def test_an_output_folder_that_cannot_be_created_is_one_line(capsys, out, reason):
    if not Path(out).parent.exists():
        pytest.skip(f"{Path(out).parent} does not exist on this system")
    code, _, err = run_cli(capsys, *SHORT, "--out", out)
    assert code == 2
    assert err.strip().splitlines() == [
        f"lcp-bench: error: output folder {out!r} cannot be created: {reason}"]


def test_ensemble_marks_the_chaotic_cell_with_its_median_and_range(tmp_path, capsys):
    """The chattering cell moves with its start by ≤ 1e-12 m: its table cell is the median
    over the ensemble, marked ~, its ranges are printed, and the CSV carries them."""
    code, out, err = run_cli(capsys, "--duration", "2", "--sizes", "11", "--scenarios",
                             "nominal", "uncertain-conventional", "--ensemble", "--out", tmp_path)
    assert code == 0, err
    rows = {r["scenario"]: r for r in json.loads((tmp_path / "results.json").read_text())["rows"]}
    assert rows["uncertain-conventional"]["chaotic"] and not rows["nominal"]["chaotic"]
    span = rows["uncertain-conventional"]["ensemble"]["C_f_mm"]
    line = next(ln for ln in out.splitlines() if ln.split()[1:2] == ["uncertain-conventional"])
    assert f"{span['median']:.4f}~" in line
    assert f"{span['min']:.4f}–{span['max']:.4f}" in out
    nominal = next(ln for ln in out.splitlines() if ln.split()[1:2] == ["nominal"])
    assert "~" not in nominal and f"{rows['nominal']['C_f_mm']:.4f}" in nominal
    table = list(csv.DictReader(io.StringIO((tmp_path / "results.csv").read_text())))
    cell = next(r for r in table if r["scenario"] == "uncertain-conventional")
    assert float(cell["C_f_mm_max"]) == span["max"] and cell["chaotic"] == "True"
