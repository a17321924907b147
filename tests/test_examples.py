"""The examples run as a user runs them and write every promised file.

They run to completion in a child process; nothing here waits on a clock."""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from unit_keys import missing_units  # tests/unit_keys.py

from lcp_control import Experiment
from lcp_control.experiment import scenarios
from lcp_control.study import TIMING_KEYS

EXAMPLES = Path(__file__).parent.parent / "examples"
FIGURES = [
    "fig1_xy_tracking.png", "fig2_error.png", "fig3_voltage.png", "fig4_coefficients.png",
    "fig5_error_uncertain.png", "fig6_voltage_uncertain.png", "fig7_bounds.png",
    "fig5_error_uncertain_no_robust.png", "fig6_voltage_uncertain_no_robust.png",
    "fig5_error_uncertain_conventional.png", "fig6_voltage_uncertain_conventional.png",
]
RUN_KEYS = {"name", "scenario", "controller", "basis", "terms", "C_f_mm", "ise_m2s", "iae_ms",
            "rms_m", "max_abs_voltage_V", "final_error_mm", "wall_s", "feedback"}


def _completed(script: str, *args: str) -> subprocess.CompletedProcess:
    done = subprocess.run([sys.executable, str(EXAMPLES / script), *args], capture_output=True,
                          text=True)
    assert done.returncode == 0, done.stderr
    return done


def _run(script: str, *args: str) -> str:
    return _completed(script, *args).stdout


@pytest.mark.examples
@pytest.mark.slow
def test_scara_example_writes_figures_summary_and_page(tmp_path):
    out = tmp_path / "scara"
    stdout = _run("scara_tracking.py", "--out", str(out))
    for name in FIGURES:
        assert (out / name).stat().st_size > 10_000, name
    summary = json.loads((out / "summary.json").read_text())
    assert not missing_units(summary)
    assert summary["cost_definition"].startswith("C_f = sqrt")
    # the paper's experiment, every field, and the γ its Legendre law ran with
    assert Experiment.from_data(summary["experiment"]) == Experiment() and "versions" in summary
    runs = {r["name"]: r for r in summary["runs"]}
    assert sorted(runs) == sorted(
        [f"nominal-legendre-{m}" for m in scenarios.PAPER_TERMS]
        + ["uncertain-legendre-11", "no-robust", "conventional", "uncertain-no-robust",
           "uncertain-conventional"])
    for row in runs.values():
        assert RUN_KEYS <= set(row)
        assert row["scenario"] in scenarios.SCENARIOS
    assert runs["nominal-legendre-11"]["controller_parameters"]["gamma"] == 3e4
    assert runs["conventional"]["feedback"] == ["x", "q", "x_dot", "i", "di"]
    assert runs["nominal-legendre-11"]["feedback"] == ["x", "q"]
    page = (out / "scara_nominal.html").read_text()
    assert "<script" in page and len(page) < 20e6

    # One pipeline: the rows are the study runner's (the same as its results.json), and a run
    # simulated here, outside the example, gives the same numbers to the last bit.
    study_rows = json.loads((out / "results.json").read_text())["rows"]
    assert not missing_units(json.loads((out / "results.json").read_text()))
    assert [{k: v for k, v in r.items() if k not in TIMING_KEYS} for r in summary["runs"]] == [
        {k: v for k, v in r.items() if k not in TIMING_KEYS} for r in study_rows]
    run = scenarios.build_run(Experiment().replace({"law.terms": 11}))
    direct = json.loads(json.dumps(scenarios.record(run, run.simulate())))
    keys = ("C_f_mm", "iae_ms", "rms_m", "final_error_mm")
    assert {k: runs["nominal-legendre-11"][k] for k in keys} == {k: direct[k] for k in keys}

    # the printed table: one line per run, ending in its mark (* best size, = basis-free)
    # the chaotic cell (and only it) prints its ensemble's median, marked ~, and its range
    for name, row in runs.items():
        mark = " *" if row["best"] else " =" if row["shared"] else ""
        cost = (f"{row['ensemble']['C_f_mm']['median']:.4f}~" if row["chaotic"]
                else f"{row['C_f_mm']:.4f}")
        terms = row["terms"] if row["uses_basis"] else "—"  # a law without a basis: no terms
        line = rf"^\s*{terms}\s+{row['scenario']}\s.*\s{re.escape(cost)}\s.*\d"
        assert re.search(line + re.escape(mark) + "$", stdout, re.MULTILINE), name
    assert [name for name, row in runs.items() if row["chaotic"]] == ["uncertain-conventional"]
    span = runs["uncertain-conventional"]["ensemble"]["C_f_mm"]
    assert f"{span['min']:.4f}–{span['max']:.4f}" in stdout
    assert [r["name"] for r in summary["runs"] if r["best"]] == [
        "uncertain-legendre-11", min((r for r in runs.values() if r["scenario"] == "nominal"),
                                     key=lambda r: r["C_f_mm"])["name"]]
    assert "10 runs simulated, 0 reused" in stdout


@pytest.mark.parametrize(("robot", "shown", "page", "warned"), [
    ("ur5", "tip='tool0', axes='xyz'", "ur5", []),
    # a SolidWorks export: placeholder limits read as none, its tip link2 on joint2's axis
    ("double_pendulum", "tip='link2_com', axes='yz'", "2dof_planar",
     ["joints ['joint1', 'joint2'] have the CAD placeholder", "tracking 'link2_com' instead"]),
])
@pytest.mark.examples
@pytest.mark.slow
def test_arm_example_runs_on_an_example_robot_data_arm(tmp_path, robot, shown, page, warned):
    done = _completed("arm_tracking.py", "--robot", robot, "--out", str(tmp_path))
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert not missing_units(summary)
    nominal = next(r for r in summary["runs"] if r["scenario"] == "nominal")
    # no command beyond ±40 V (max_abs_voltage is taken after clipping and cannot exceed it)
    assert nominal["final_error_mm"] < 1.0 and max(nominal["saturation_fraction"]) == 0.0
    assert (tmp_path / "fig3_voltage.png").exists()
    assert (tmp_path / f"{page}_nominal.html").exists()
    assert shown in done.stdout
    # one warning per reading of the description, each once (not again per run)
    assert done.stderr.count("RobotDescriptionWarning") == len(warned), done.stderr
    assert all(text in done.stderr for text in warned)


@pytest.mark.examples
@pytest.mark.slow
def test_pick_and_place_runs_the_grid_on_a_waypoint_cycle(tmp_path):
    """The cycle's legs are timed by hand (v = 0.2 m/s, a = 1 m/s²: every leg of 0.1 m or more
    is speed-bound, T = 15/8 · L / v), the payload is picked up halfway through the 0.6 s wait
    at the pick, and every scenario's row records that path."""
    out = tmp_path / "pp"
    stdout = _run("pick_and_place.py", "--out", str(out))
    summary = json.loads((out / "summary.json").read_text())
    assert not missing_units(summary)
    legs = [0.25, 0.1, 0.1, math.hypot(0.1, 0.45), 0.1]
    arrivals = np.cumsum([0.0] + [15 / 8 * length / 0.2 for length in legs])
    arrivals[3:] += 0.6  # the wait at the pick
    pick = arrivals[2] + 0.3
    experiment = summary["experiment"]
    assert experiment["plant"]["payload"]["mass"] == 0.5
    assert experiment["plant"]["payload"]["time"] == pytest.approx(pick, rel=1e-12)
    assert experiment["sim"]["duration"] == math.ceil(arrivals[-1] + 0.6 + 0.5)
    runs = {r["scenario"]: r for r in summary["runs"]}
    assert sorted(runs) == sorted(scenarios.SCENARIOS)
    for row in runs.values():
        assert row["path"]["kind"] == "waypoints"
        np.testing.assert_allclose(row["path"]["arrival_times"], arrivals, rtol=1e-12)
        assert row["disturbance"]["payload_time_s"] == pytest.approx(pick, rel=1e-12)
        cost = (f"{row['ensemble']['C_f_mm']['median']:.4f}~" if row["chaotic"]
                else f"{row['C_f_mm']:.4f}")  # a chattering cell: its ensemble's median
        terms = 11 if row["uses_basis"] else "—"  # a law without a basis shows no terms
        line = rf"^\s*{terms}\s+{row['scenario']}\s.*\s{re.escape(cost)}\s"
        assert re.search(line, stdout, re.MULTILINE), row["scenario"]
    assert f"picked up at t = {pick:.3f} s" in stdout
    # the exact model tracks the cycle closer than the uncertain one, and ends within 1 mm
    assert runs["nominal"]["C_f_mm"] < runs["uncertain"]["C_f_mm"]
    assert runs["nominal"]["final_error_mm"] < 1.0
    assert (out / "fig1_3d_tracking.png").stat().st_size > 10_000
    assert (out / "fig2_error.png").stat().st_size > 10_000


@pytest.mark.examples
@pytest.mark.slow
def test_noise_study_writes_its_rows_and_figures(tmp_path):
    """One seed of the noise study: 36 runs, the JSON rows and the three figures. Current noise
    cannot reach the laws that do not read I_a (their runs are identical at every level); it
    does reach the conventional law."""
    out = tmp_path / "noise"
    stdout = _run("noise_study.py", "--seeds", "1", "--out", str(out))
    for name in ("cost_vs_noise.png", "voltage_vs_noise.png", "worst_voltage.png"):
        assert (out / name).stat().st_size > 10_000, name
    runs = json.loads((out / "noise_study.json").read_text())["runs"]
    assert not missing_units(json.loads((out / "noise_study.json").read_text()))
    assert len(runs) == 6 * 6 and "36 runs simulated" in stdout
    keys = {"controller", "model", "current_noise_A", "rate_Hz", "seed", "C_f_mm",
            "max_abs_voltage_V", "chattering_V_per_s", "saturation_fraction"}
    assert all(keys <= set(r) for r in runs)
    assert {r["rate_Hz"] for r in runs} == {1000.0} and {r["seed"] for r in runs} == {0}
    by = {(r["scenario"], r["current_noise_A"]): r for r in runs}
    for scenario in ("nominal", "no-robust", "uncertain", "uncertain-no-robust"):
        assert len({by[scenario, level]["C_f_mm"] for level in (0.0, 0.1, 1.0)}) == 1
    conventional = [by["conventional", level]["C_f_mm"] for level in (0.0, 0.1, 1.0)]
    assert len(set(conventional)) == 3


@pytest.mark.examples
@pytest.mark.slow
def test_reproduction_costs_and_its_ratio_table(tmp_path):
    """The cost-definition study: both offsets × the default grid, and the ratio table made
    from the same rows (recomputed here from costs.json)."""
    stdout = _run("reproduction.py", "costs", "--out", str(tmp_path))
    document = json.loads((tmp_path / "costs" / "costs.json").read_text())
    assert not missing_units(document)
    rows = document["rows"]
    assert len(rows) == 2 * len(scenarios.SCENARIOS)
    nominal = {r["start.offset"]: r for r in rows if r["scenario"] == "nominal"}
    assert nominal[0.02]["C_f_mm"] > 2 * nominal[0.0]["C_f_mm"]  # the offset's transient counts
    for entry in document["ratios"]:
        here = {r["scenario"]: r for r in rows
                if r["start.offset"] == entry["offset_mm"] / 1e3}
        key = {"RMS (C_f)": "rms_m", "ISE": "ise_m2s", "IAE": "iae_ms",
               "final error": "final_error_mm"}[entry["definition"]]
        assert entry["uncertain_ratio"] == here["uncertain"][key] / here["nominal"][key]
    assert "paper ×1.86" in stdout


@pytest.mark.examples
@pytest.mark.slow
def test_reproduction_choices_measures_every_run_of_the_paper_study(tmp_path):
    """σ_min(Ĵ) of every run against the damped inverse's threshold, and the two ratios of
    u_r to its bound: the largest same-instant ratio is never below the ratio of the peaks."""
    stdout = _run("reproduction.py", "choices", "--out", str(tmp_path))
    document = json.loads((tmp_path / "choices" / "choices.json").read_text())
    assert not missing_units(document)
    rows = document["runs"]
    assert len(rows) == len(scenarios.paper_study())
    for row in rows:
        assert row["sigma_min_m"] > row["singular_threshold_m"]
        assert row["near_singular_fraction"] == 0.0
        if row["max_bound_V"] is not None:
            peaks = row["max_robust_voltage_V"] / row["max_bound_V"]
            assert peaks <= row["max_robust_to_bound_ratio"] <= 1.0
    assert "other branch" in stdout


@pytest.mark.examples
@pytest.mark.slow
def test_long_run_leakage_bounds_the_coefficients(tmp_path):
    stdout = _run("long_run.py", "--out", str(tmp_path))
    rows = json.loads((tmp_path / "long_run.json").read_text())["rows"]
    assert not missing_units(json.loads((tmp_path / "long_run.json").read_text()))
    worst = {(r["adaptation"], r["scenario"]): r["max_abs_coefficient_V"] for r in rows}
    assert len(worst) == 8 and "√(2γλT)" in stdout
    for label in ("sigma", "e-mod", "projection"):
        assert worst[label, "uncertain"] < 0.1 * worst["none (paper)", "uncertain"]
    assert worst["projection", "uncertain"] <= 10.0 + 1e-9  # its bound
    for name in ("coefficients.png", "voltage.png"):
        assert (tmp_path / name).stat().st_size > 10_000


def test_importing_the_toolkit_leaves_the_matplotlib_backend_alone():
    """The toolkit draws on figures outside pyplot: importing it, and drawing and saving a
    figure, keeps the backend the user chose."""
    script = (
        "import matplotlib; matplotlib.use('svg')\n"
        "import lcp_control.present.plots, lcp_control.study.report, lcp_control.study.montecarlo\n"
        "from lcp_control.core.files import write_figure\n"
        "import sys; fig, ax = lcp_control.present.plots.subplots(); ax.plot([0, 1])\n"
        "write_figure(sys.argv[1], fig)\n"
        "print(matplotlib.get_backend())\n"
    )
    import tempfile

    with tempfile.TemporaryDirectory() as folder:
        png = Path(folder, "f.png")
        done = subprocess.run([sys.executable, "-c", script, str(png)], capture_output=True,
                              text=True)
        assert done.returncode == 0, done.stderr
        assert done.stdout.strip() == "svg"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.examples
@pytest.mark.slow
def test_arm_survey_counts_every_file_once():
    """Every URDF of example-robot-data is listed once, and the counts add up to the files."""
    stdout = _run("arm_survey.py")
    *lines, _, summary = stdout.strip().splitlines()
    counts = re.findall(r"(\d+) (?:files|load|with|refused|without)", summary)
    files, runs, fewer, refused, unnamed = map(int, counts)
    assert len(lines) == files == runs + fewer + refused + unnamed
    assert sum(" DOF, tip " in line for line in lines) == runs + fewer
    assert sum(" refused: " in line for line in lines) == refused
    assert any(line.startswith("quadrotor_base") and "no moving joint" in line for line in lines)


@pytest.mark.examples
@pytest.mark.slow
def test_actuator_study_writes_its_rows_and_figure(tmp_path):
    out = tmp_path / "actuator"
    stdout = _run("actuator_study.py", "--duration", "0.05", "--out", str(out))
    assert (out / "actuator_study.png").stat().st_size > 10_000
    written = json.loads((out / "actuator_study.json").read_text())
    assert not missing_units(written)
    runs = written["runs"]
    assert len(runs) == 15 * 6  # 3 friction × (rigid + 2 gears × 2 backlash) × 6 laws
    assert {(r["friction_level"], r["joints"], r["backlash_level"]) for r in runs} >= {
        ("off", "rigid", "0"), ("2x", "soft", "realistic")}
    assert "C_f [mm]" in stdout and "total variation of v [V/s]" in stdout


@pytest.mark.examples
def test_custom_law_example_agrees_with_the_compiled_laws(tmp_path):
    stdout = _run("custom_law.py", "--duration", "0.2", "--out", str(tmp_path))
    written = json.loads((tmp_path / "custom_law.json").read_text())
    assert not missing_units(written)
    assert [r["cell"] for r in written["cells"]] == [cell for cell, *_ in scenarios.GRID]
    for row in written["cells"]:
        assert row["C_f_difference_mm"] <= 1e-12 and row["max_voltage_difference_V"] <= 1e-12
        assert row["cell"] in stdout
    assert "every cell agrees to 1e-12" in stdout
