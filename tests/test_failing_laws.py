"""A law that fails while it runs (raises in its step, or returns a wrong shape) stops its own
runs, not the study: ``lcp-bench`` prints one line naming the law, the run and the error,
writes every run that finished, puts the tracebacks in ``failures.log`` and exits 2; a rerun
reuses the written runs. Serial, with ``--jobs 2``, on Dask, in a Monte-Carlo study and in a
sweep.

The failing laws are ``tests/custom_laws.py``'s ``RaisesInStep`` and ``WrongShapeInStep``
(zero volts until t = 0.05 s, then the bug).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import lcp_control as lc
from lcp_control.cli import bench
from lcp_control.control import registry as law_registry
from lcp_control.experiment.scenarios import build_run
from lcp_control.sim.engine import ClosedLoop, simulate_loops
from lcp_control.study import RunFailure, plan_study, run_study, simulate_specs

RAISES = "custom_laws:RaisesInStep"
WRONG = "custom_laws:WrongShapeInStep"
SHORT = ["--duration", "0.2", "--sizes", "11"]


@pytest.fixture(autouse=True)
def fresh_registry():
    law_registry.resolve_law.cache_clear()
    yield
    law_registry.resolve_law.cache_clear()


def run_cli(capsys, *args: object) -> tuple[int, str, str]:
    code = bench.main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


def written(out: Path) -> dict[str, dict]:
    return {path.stem: json.loads(path.read_text()) for path in (out / "runs").glob("*.json")}


def test_a_batch_keeps_the_compiled_runs_and_the_other_laws_runs(scara, short_experiment):
    """One engine batch of a compiled law, a law that raises, a law that returns a wrong
    shape and a working Python law: the two failures are named, the other two finish as if
    alone."""
    setup = short_experiment
    robot = scara
    plan = plan_study(setup, [11], ["nominal", RAISES, WRONG, "custom_laws:scaled_gain"],
                      robot=robot)
    specs = plan.runs
    out = simulate_specs(specs, robot, plan, threads=2)
    by_key = {spec.key: item for spec, item in zip(specs, out, strict=True)}
    failures = [item for item in out if isinstance(item, RunFailure)]
    assert {f.law for f in failures} == {RAISES, WRONG}
    raised = by_key["custom_laws%3ARaisesInStep"]
    assert raised.error == "RuntimeError: the law broke at t = 0.05 s" and not raised.refused
    assert "RuntimeError" in raised.traceback
    wrong = by_key["custom_laws%3AWrongShapeInStep"]
    assert wrong.error.startswith("LawOutputError: wrong shape in step: voltage at t = 0.05 s "
                                  "has shape (4,), expected (3,)")
    for key in ("nominal-legendre-11", "custom_laws%3Ascaled_gain"):
        row = by_key[key]
        alone = simulate_specs([next(s for s in specs if s.key == key)], robot, plan)[0]
        assert row["diverged"] is None and row["C_f_mm"] == alone["C_f_mm"]


def test_a_law_failing_in_a_chunk_after_the_first_keeps_what_the_other_runs_did(
        scara, short_experiment):
    """The failure is in the third chunk of the run: the compiled run goes on to the end."""
    robot = scara
    run = build_run(short_experiment, robot=robot)
    from custom_laws import RaisesInStep  # tests/custom_laws.py

    broken = RaisesInStep(run.controller.nominal, 20.0, at=0.15)
    loops = [ClosedLoop(run.plant, broken, run.trajectory, run.q0, name="broken"),
             run.loop()]
    with pytest.raises(lc.RunsFailedError, match=r"run 0 \('broken'\): RuntimeError: the law "
                                                 r"broke at t = 0.15 s") as info:
        simulate_loops(loops, 0.2, 1e-3, chunk_steps=64)
    kept = info.value.results[1]
    [alone] = simulate_loops([run.loop()], 0.2, 1e-3)
    np.testing.assert_array_equal(kept.q, alone.q)
    assert kept.t.size == 201


@pytest.mark.parametrize("jobs", [1, pytest.param(2, marks=pytest.mark.slow)])
def test_bench_exits_2_with_one_line_keeps_the_other_runs_and_a_rerun_reuses_them(
        tmp_path, capsys, jobs):
    out = tmp_path / "out"
    args = [*SHORT, "--scenarios", "nominal", "no-robust", "--law", RAISES, "--jobs", jobs,
            "--batch", "2", "--out", out]
    code, stdout, err = run_cli(capsys, *args)
    assert code == 2 and stdout == ""
    [line] = err.strip().splitlines()
    assert line == (f"lcp-bench: error: law {RAISES!r}: failed in run "
                    f"'custom_laws%3ARaisesInStep': RuntimeError: the law broke at t = 0.05 s "
                    f"(2 of its 2 runs failed; the 2 finished runs are in {out / 'runs'}, "
                    f"the tracebacks in {out / 'failures.log'})")
    runs = written(out)
    assert sorted(runs) == ["no-robust", "nominal-legendre-11"]
    log = (out / "failures.log").read_text()
    assert log.count("=== run ") == 2 and "uncertain-custom_laws%3ARaisesInStep" in log
    assert not (out / "results.csv").exists()
    stamps = {p.name: p.stat().st_mtime_ns for p in (out / "runs").glob("*.json")}
    # the same command again: the finished runs are reused (not rewritten), the law fails again
    code, _, err = run_cli(capsys, *args)
    assert code == 2 and "2 finished runs" in err
    assert {p.name: p.stat().st_mtime_ns for p in (out / "runs").glob("*.json")} == stamps
    # without the failing law the study completes from the written runs alone
    code, stdout, _ = run_cli(capsys, *SHORT, "--scenarios", "nominal", "no-robust",
                              "--format", "json", "--out", out)
    assert code == 0
    document = json.loads(stdout)
    assert (document["runs_simulated"], document["runs_reused"]) == (0, 2)
    assert not (out / "failures.log").exists()


@pytest.mark.dask
@pytest.mark.slow
def test_bench_on_dask_keeps_the_other_runs(tmp_path, capsys, dask_scheduler):
    out = tmp_path / "dask"
    code, _, err = run_cli(capsys, *SHORT, "--scenarios", "no-robust", "--law", RAISES,
                           "--scheduler", dask_scheduler, "--batch", "1", "--out", out)
    assert code == 2
    [line] = err.strip().splitlines()
    assert "failed in run 'custom_laws%3ARaisesInStep': RuntimeError: the law broke" in line
    assert sorted(written(out)) == ["no-robust"]
    assert (out / "failures.log").read_text().count("=== run ") == 2


def test_bench_wrong_shape_in_a_monte_carlo_study(tmp_path, capsys):
    out = tmp_path / "mc"
    code, _, err = run_cli(capsys, "--duration", "0.2", "--sizes", "11", "--scenarios",
                           "nominal", WRONG, "--monte-carlo", "3", "--vary", "mass=10%",
                           "--jobs", "2", "--batch", "2", "--out", out)
    assert code == 2
    [line] = err.strip().splitlines()
    assert line.startswith(f"lcp-bench: error: law {WRONG!r}: failed in run "
                           f"'custom_laws%3AWrongShapeInStep-draw00000': LawOutputError: wrong "
                           f"shape in step: voltage at t = 0.05 s has shape (4,), expected (3,)")
    assert "(3 of its 3 runs failed; the 3 finished runs are in" in line
    assert sorted(written(out)) == [f"nominal-legendre-11-draw{k:05d}" for k in range(3)]


def test_run_study_in_a_sweep_keeps_every_point_of_the_other_laws(scara, short_experiment,
                                                                  tmp_path):
    """A sweep over a law parameter: the law fails at one point only (at = 0.05 s inside the
    run, at = 1 s past its end); its other point and every other run are written."""
    setup = short_experiment
    robot = scara
    plan = plan_study(setup, [11], ["no-robust", RAISES], robot=robot,
                      sweep=(("law.at", (0.05, 1.0)),))
    with pytest.raises(lc.LawFailedError) as info:
        run_study(plan, tmp_path / "sweep")
    [line] = str(info.value).splitlines()
    assert line.startswith(f"law {RAISES!r}: failed in run "
                           f"'custom_laws%3ARaisesInStep@law.at=0.05'")
    assert "(1 of its 2 runs failed; the 2 finished runs" in line
    assert [f.key for f in info.value.failures] == ["custom_laws%3ARaisesInStep@law.at=0.05"]
    assert sorted(written(tmp_path / "sweep")) == ["custom_laws%3ARaisesInStep@law.at=1.0",
                                                   "no-robust"]
