"""``lcp-bench`` and the study runner: options, files, resume after a kill, lock, exit codes,
determinism, and the process-pool and Dask paths against the serial results.

Runs are short (0.3 s of simulated time) so the file stays fast; the numbers of the full study
are printed by ``lcp-bench`` itself and ``benchmarks/``.
"""

from __future__ import annotations

import csv
import fcntl
import importlib.metadata
import io
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import lcp_control
from lcp_control import bench, load_robot
from lcp_control.scenarios import PAPER_TERMS, SCENARIOS, Setup
from lcp_control.study import TIMING_KEYS, parse_sizes, plan_study

SHORT = ["--duration", "0.3", "--sizes", "11", "13"]


def run_cli(capsys, *args: str) -> tuple[int, str, str]:
    code = bench.main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


def stable(rows: list[dict]) -> list[dict]:
    """Rows without the timing fields: what must be bit-identical."""
    return [{k: v for k, v in row.items() if k not in TIMING_KEYS} for row in rows]


def results(out: Path) -> dict:
    return json.loads((out / "results.json").read_text())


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
    setup = bench.setup_from_args(args, load_robot("scara"))
    assert setup == Setup()
    plan = plan_study(setup, parse_sizes(args.sizes), args.scenarios)
    assert plan.sizes == PAPER_TERMS
    assert plan.scenarios == SCENARIOS
    assert args.jobs == 1 and args.format == "table" and args.basis == "legendre"
    # 5 sizes × 4 scenarios in the table; the basis-free scenarios are simulated once each.
    assert plan.uses_basis == {"nominal": True, "uncertain": True, "no-robust": False,
                               "conventional": False}
    assert len(plan.runs) == 5 * 2 + 2
    assert [r.key for r in plan.runs[:2]] == ["no-robust", "conventional"]


# --- the files ------------------------------------------------------------------------------------
def test_study_writes_runs_csv_json_and_plot(serial):
    runs = sorted(p.stem for p in (serial / "runs").glob("*.json"))
    assert runs == sorted(["no-robust", "conventional", "nominal-legendre-11",
                           "nominal-legendre-13", "uncertain-legendre-11", "uncertain-legendre-13"])
    doc = results(serial)
    assert doc["versions"] == {
        "lcp_control": lcp_control.__version__, "pinocchio": pin.__version__,
        "numpy": np.__version__, "python": doc["versions"]["python"],
    }
    assert doc["setup"] == json.loads(json.dumps(Setup(duration=0.3).to_dict()))
    assert doc["sizes"] == [11, 13] and doc["scenarios"] == list(SCENARIOS)
    rows = doc["rows"]
    assert [(r["terms"], r["scenario"]) for r in rows] == [
        (m, s) for m in (11, 13) for s in SCENARIOS
    ]
    for row in rows:
        for key in ("C_f", "iae", "rms", "max_abs_voltage", "final_error", "feedback", "wall_s",
                    "sim_s_per_wall_s"):
            assert key in row
        assert row["shared"] == (row["scenario"] in ("no-robust", "conventional"))
        assert row["shared"] != row["uses_basis"]
    # shared rows repeat one run; each basis scenario has exactly one best size
    by = {(r["terms"], r["scenario"]): r for r in rows}
    assert stable([by[11, "conventional"]])[0] == {**stable([by[13, "conventional"]])[0],
                                                    "terms": 11}
    for scenario in ("nominal", "uncertain"):
        best = [r for r in rows if r["scenario"] == scenario and r["best"]]
        assert len(best) == 1
        assert best[0]["C_f"] == min(r["C_f"] for r in rows if r["scenario"] == scenario)
    assert not any(r["best"] for r in rows if r["shared"])
    # feedback: the Legendre law reads less than the conventional bound
    assert by[11, "nominal"]["feedback"] == ["x", "q"]
    assert set(by[11, "conventional"]["feedback"]) > {"x", "q"}
    with open(serial / "results.csv", newline="") as handle:
        table = list(csv.DictReader(handle))
    assert len(table) == len(rows)
    assert float(table[0]["C_f"]) == rows[0]["C_f"]
    assert (serial / "results.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(serial.rglob("*.tmp"))


def test_table_format_marks_best_and_shared(serial, capsys):
    code, out, err = run_cli(capsys, *SHORT, "--out", serial)
    assert code == 0
    header = out.splitlines()[0]
    for column in ("terms", "scenario", "basis", "C_f", "IAE", "RMS", "max|v|", "final",
                   "feedback", "wall", "sim s/s"):
        assert column in header
    lines = out.splitlines()
    assert sum(line.rstrip().endswith(" *") for line in lines) == 2  # nominal, uncertain
    assert sum(line.rstrip().endswith(" =") for line in lines) == 2 * 2  # sizes × shared
    assert "best:" in out and "0 runs simulated, 6 reused" in out
    assert "\r" not in err  # no progress bar when stderr is not a terminal


def test_csv_and_json_formats(serial, capsys):
    code, out, _ = run_cli(capsys, *SHORT, "--out", serial, "--format", "csv")
    assert code == 0
    rows = list(csv.DictReader(io.StringIO(out)))
    assert len(rows) == 8 and rows[0]["scenario"] == "nominal"
    code, out, _ = run_cli(capsys, *SHORT, "--out", serial, "--format", "json")
    assert code == 0
    assert stable(json.loads(out)["rows"]) == stable(results(serial)["rows"])


def test_progress_bar_only_on_a_terminal():
    class Terminal(io.StringIO):
        def isatty(self) -> bool:
            return True

    row = {"key": "nominal-legendre-11", "C_f": 0.15}
    tty, pipe = Terminal(), io.StringIO()
    for stream in (tty, pipe):
        bar = bench.ProgressBar(stream)
        bar(0, 2, None)
        bar(1, 2, row)
        bar.close()
    assert "1/2" in tty.getvalue() and "nominal-legendre-11" in tty.getvalue()
    assert pipe.getvalue() == ""


# --- options --------------------------------------------------------------------------------------
@pytest.mark.parametrize("basis", ["chebyshev", "fourier"])
def test_other_bases(tmp_path, capsys, basis):
    code, _, _ = run_cli(capsys, "--duration", "0.2", "--sizes", "11", "--scenarios", "nominal",
                         "--basis", basis, "--out", tmp_path)
    assert code == 0
    [row] = results(tmp_path)["rows"]
    assert row["basis"] == basis and row["name"] == f"nominal-{basis}-11"
    assert row["controller_parameters"]["basis"] == basis


def test_duration_dt_and_seed(tmp_path, capsys, serial):
    base = ["--sizes", "11", "--scenarios", "nominal", "--duration", "0.3"]
    assert run_cli(capsys, *base, "--dt", "5e-4", "--out", tmp_path / "dt")[0] == 0
    doc = results(tmp_path / "dt")
    assert doc["setup"]["dt"] == 5e-4 and doc["setup"]["duration"] == 0.3
    nominal_11 = results(serial)["rows"][0]
    assert doc["rows"][0]["C_f"] != nominal_11["C_f"]
    assert run_cli(capsys, *base, "--seed", "7", "--out", tmp_path / "seed")[0] == 0
    seeded = results(tmp_path / "seed")
    assert seeded["setup"]["seed"] == 7
    assert seeded["rows"][0]["C_f"] != nominal_11["C_f"]


def test_robot_by_example_robot_data_name(tmp_path, capsys):
    code, _, err = run_cli(capsys, "--robot", "ur5", "--duration", "0.2", "--sizes", "11",
                           "--scenarios", "nominal", "--out", tmp_path)
    assert code == 0, err
    doc = results(tmp_path)
    assert doc["setup"]["robot"] == "ur5" and doc["setup"]["center"] is None
    assert doc["rows"][0]["robot"] == "ur5" and not doc["rows"][0]["diverged"]


def test_robot_tip_frame_option(tmp_path, capsys):
    code, _, err = run_cli(capsys, "--robot", "ur5", "--tip", "wrist_3_link", "--duration", "0.2",
                           "--sizes", "11", "--scenarios", "nominal", "--out", tmp_path)
    assert code == 0, err
    assert results(tmp_path)["setup"]["tip"] == "wrist_3_link"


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
    assert doc["setup"]["robot"] == str(urdf) and doc["setup"]["center"] is None


def test_html_page_of_the_best_run(tmp_path, capsys):
    pytest.importorskip("lcp_control.viewer")
    code, _, err = run_cli(capsys, "--duration", "0.2", "--sizes", "11", "--scenarios", "nominal",
                           "no-robust", "--out", tmp_path, "--html")
    assert code == 0, err
    page = (tmp_path / "best.html").read_text()
    assert page.lstrip().lower().startswith("<!doctype html") and "C_f" in page


# --- determinism and the parallel paths -----------------------------------------------------------
def test_deterministic_across_studies(serial, tmp_path, capsys):
    assert run_cli(capsys, *SHORT, "--out", tmp_path)[0] == 0
    assert stable(results(tmp_path)["rows"]) == stable(results(serial)["rows"])


def test_process_pool_equals_serial(serial, tmp_path, capsys):
    code, _, err = run_cli(capsys, *SHORT, "--jobs", "2", "--out", tmp_path)
    assert code == 0, err
    assert stable(results(tmp_path)["rows"]) == stable(results(serial)["rows"])


def test_dask_cluster_equals_serial(serial, tmp_path, capsys):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        code, _, err = run_cli(capsys, *SHORT, "--scheduler", cluster.scheduler_address,
                               "--out", tmp_path)
    assert code == 0, err
    assert stable(results(tmp_path)["rows"]) == stable(results(serial)["rows"])


# --- resume, force, other parameters, lock --------------------------------------------------------
def test_rerun_skips_finished_runs_and_force_redoes_them(serial, tmp_path, capsys):
    out = tmp_path / "study"
    assert run_cli(capsys, *SHORT, "--out", out)[0] == 0
    stamps = {p.name: p.stat().st_mtime_ns for p in (out / "runs").glob("*.json")}
    # more sizes: the finished runs are reused, only the new size runs
    assert run_cli(capsys, "--duration", "0.3", "--sizes", "11:15:2", "--out", out)[0] == 0
    doc = results(out)
    assert (doc["runs_reused"], doc["runs_simulated"]) == (6, 2)
    assert {p.name: p.stat().st_mtime_ns for p in (out / "runs").glob("*.json")
            if p.name in stamps} == stamps
    assert run_cli(capsys, *SHORT, "--out", out, "--force")[0] == 0
    doc = results(out)
    assert (doc["runs_reused"], doc["runs_simulated"]) == (0, 6)
    assert stable(doc["rows"]) == stable(results(serial)["rows"])


def test_folder_of_other_parameters_is_refused_unless_forced(serial, tmp_path, capsys):
    out = tmp_path / "study"
    base = ["--duration", "0.3", "--sizes", "11", "--scenarios", "nominal", "--out", out]
    assert run_cli(capsys, *base)[0] == 0
    before = (out / "results.json").read_bytes()
    code, _, err = run_cli(capsys, *base, "--seed", "3")
    assert code == 2
    assert "lcp-bench: error:" in err and "different parameters" in err
    assert "seed: 0 -> 3" in err and "--force" in err
    assert (out / "results.json").read_bytes() == before
    assert run_cli(capsys, *base, "--seed", "3", "--force")[0] == 0
    assert results(out)["setup"]["seed"] == 3


def test_concurrent_study_is_refused(tmp_path, capsys):
    out = tmp_path / "study"
    out.mkdir()
    with open(out / ".lock", "a+") as held:  # what a running study holds
        fcntl.flock(held, fcntl.LOCK_EX | fcntl.LOCK_NB)
        code, _, err = run_cli(capsys, *SHORT, "--out", out)
    assert code == 2
    assert "another lcp-bench is writing to" in err
    assert not list(out.rglob("*.json"))


def test_killed_study_keeps_finished_runs_and_resumes(tmp_path, capsys):
    out = tmp_path / "study"
    args = ["--duration", "0.5", "--sizes", "11:41:2", "--scenarios", "nominal", "--out", str(out)]
    proc = subprocess.Popen([sys.executable, "-m", "lcp_control.bench", *args],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            start_new_session=True)
    try:
        deadline = time.monotonic() + 60
        while len(list((out / "runs").glob("*.json"))) < 3:
            assert proc.poll() is None, proc.stderr.read().decode()
            assert time.monotonic() < deadline, "no run finished within 60 s"
            time.sleep(0.01)
        # a second study on the same folder, while the first runs, refuses
        code, _, err = run_cli(capsys, *args)
        assert code == 2 and "another lcp-bench is writing to" in err
        assert proc.poll() is None, "the study ended before it could be killed"
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=10)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
        proc.stderr.close()
    assert proc.returncode == -signal.SIGKILL
    assert not (out / "results.json").exists()
    finished = {}
    for path in (out / "runs").glob("*.json"):  # every visible run file is whole
        finished[path.name] = (json.loads(path.read_text()), path.stat().st_mtime_ns)
        assert finished[path.name][0]["key"] == path.stem
    assert 3 <= len(finished) < 16

    code, _, err = run_cli(capsys, *args)
    assert code == 0, err
    doc = results(out)
    assert (doc["runs_reused"], doc["runs_simulated"]) == (len(finished), 16 - len(finished))
    assert len(doc["rows"]) == 16
    for name, (row, stamp) in finished.items():  # finished runs were not redone
        assert (out / "runs" / name).stat().st_mtime_ns == stamp
        assert json.loads((out / "runs" / name).read_text()) == row
    assert not list(out.rglob("*.tmp"))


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
        (["--basis", "hermite"], "basis 'hermite' is not known"),
        (["--dt", "0"], "dt=0.0"),
        (["--dt", "-0.001"], "dt=-0.001"),
        (["--duration", "0"], "duration=0.0"),
        (["--duration", "-2"], "duration=-2.0"),
        (["--robot", "no-such-robot"], "no-such-robot"),
        (["--jobs", "0"], "--jobs 0"),
        (["--robot", "ur5", "--tip", "tool00"], "Did you mean 'tool0'?"),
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
    done = subprocess.run([sys.executable, "-m", "lcp_control.bench", "--sizes", "19:11",
                           "--out", str(tmp_path)], capture_output=True, text=True, timeout=60)
    assert done.returncode == 2
    assert "lcp-bench: error:" in done.stderr and "Traceback" not in done.stderr
