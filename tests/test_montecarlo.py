"""``lcp-bench --monte-carlo``: drawn plants, statistics, files, resume, bad specs, and rows that do
not depend on --jobs, --batch or a Dask cluster."""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import numpy as np
import pytest

from lcp_control import Experiment, load_robot
from lcp_control.cli import bench
from lcp_control.experiment.scenarios import build_run
from lcp_control.model.variations import VariationSpec
from lcp_control.study import TIMING_KEYS, montecarlo

MC = ["--monte-carlo", "5", "--vary", "mass=30%", "R=10%", "payload=0:0.5",
      "--scenarios", "nominal", "no-robust", "--duration", "0.3"]


def run_cli(capsys, *args) -> tuple[int, str, str]:
    code = bench.main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


def doc(out: Path) -> dict:
    return json.loads((out / "results.json").read_text())


def stable(rows):
    return [{k: v for k, v in r.items() if k not in TIMING_KEYS} for r in rows]


@pytest.fixture(scope="module")
def serial(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("mc")
    assert bench.main([*MC, "--out", str(out)]) == 0
    return out


def test_rows_draws_and_common_plants(serial):
    rows = doc(serial)["rows"]
    assert [(r["scenario"], r["index"]) for r in rows] == [
        (s, i) for s in ("nominal", "no-robust") for i in range(5)]
    robot = load_robot("scara")
    spec = VariationSpec.parse(["mass=30%", "R=10%", "payload=0:0.5"])
    for row in rows:
        expected = spec.draw(robot, 0, row["index"])
        np.testing.assert_array_equal(row["draws"]["mass"], expected["mass"])
        assert row["draws"]["payload"] == expected["payload"]
    # the same five plants for both controllers (common random numbers), five different plants
    assert [r["draws"] for r in rows[:5]] == [r["draws"] for r in rows[5:]]
    costs = [r["C_f_mm"] for r in rows[:5]]
    assert len(set(costs)) == 5


def test_statistics_are_those_of_the_rows(serial):
    document = doc(serial)
    rows = document["rows"]
    for stats in document["monte_carlo"]["statistics"]:
        cost = np.array([r["C_f_mm"] for r in rows if r["scenario"] == stats["scenario"]])
        volts = [r["max_abs_voltage_command_V"] for r in rows if r["scenario"] == stats["scenario"]]
        assert stats["runs"] == 5
        assert stats["C_f_median_mm"] == pytest.approx(np.median(cost), rel=1e-12)
        assert stats["C_f_p5_mm"] == pytest.approx(np.percentile(cost, 5), rel=1e-12)
        assert stats["C_f_p95_mm"] == pytest.approx(np.percentile(cost, 95), rel=1e-12)
        assert stats["C_f_worst_mm"] == max(cost)
        assert stats["max_v_command_worst_V"] == max(volts)
        assert stats["diverged_fraction"] == 0.0
    assert document["monte_carlo"]["vary"] == {"mass": "30%", "R": "10%", "payload": "0:0.5"}
    table = list(csv.DictReader(io.StringIO((serial / "statistics.csv").read_text())))
    assert [t["scenario"] for t in table] == ["nominal", "no-robust"]
    runs = list(csv.DictReader(io.StringIO((serial / "results.csv").read_text())))
    assert len(runs) == 10 and runs[0]["index"] == "0" and len(runs[0]["mass"].split()) == 3
    assert (serial / "results.png").stat().st_size > 10_000


@pytest.mark.parametrize("extra", [pytest.param(["--jobs", "2"], marks=pytest.mark.slow),
                                   ["--batch", "2"], ["--batch", "1"]])
def test_rows_do_not_depend_on_jobs_or_batch(serial, tmp_path, capsys, extra):
    code, _, err = run_cli(capsys, *MC, *extra, "--out", tmp_path)
    assert code == 0, err
    assert stable(doc(tmp_path)["rows"]) == stable(doc(serial)["rows"])


@pytest.mark.dask
@pytest.mark.slow
def test_rows_on_a_dask_cluster_equal_serial(serial, tmp_path, capsys, dask_scheduler):
    code, _, err = run_cli(capsys, *MC, "--batch", "3", "--scheduler", dask_scheduler,
                           "--out", tmp_path)
    assert code == 0, err
    assert stable(doc(tmp_path)["rows"]) == stable(doc(serial)["rows"])


def test_more_plants_reuse_the_finished_ones(serial, tmp_path, capsys):
    three = [*MC, "--out", tmp_path]
    three[1] = "3"
    assert run_cli(capsys, *three)[0] == 0
    assert run_cli(capsys, *MC, "--out", tmp_path)[0] == 0
    document = doc(tmp_path)
    assert (document["runs_reused"], document["runs_simulated"]) == (6, 4)
    assert stable(document["rows"]) == stable(doc(serial)["rows"])
    # other spreads in the same folder are refused
    code, _, err = run_cli(capsys, *MC[:3], "mass=10%", *MC[6:], "--out", tmp_path)
    assert code == 2 and "different parameters" in err


def test_spreads_from_a_toml_file(serial, tmp_path, capsys):
    spec = tmp_path / "spread.toml"
    spec.write_text('[vary]\nmass = "30%"\nR = "10%"\npayload = "0:0.5"\n')
    code, _, err = run_cli(capsys, "--monte-carlo", "5", "--vary-file", spec, *MC[6:],
                           "--out", tmp_path / "out")
    assert code == 0, err
    assert stable(doc(tmp_path / "out")["rows"]) == stable(doc(serial)["rows"])


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--monte-carlo", "3", "--vary", "inertia=10%"], "unknown parameter 'inertia'"),
        (["--monte-carlo", "3", "--vary", "R=-10%"], "R=-10%: negative spread"),
        (["--monte-carlo", "3", "--vary", "mass=120%"], "mass=120%: a factor of 1 − 120% would "
                                                        "make a mass or inertia ≤ 0"),
        (["--monte-carlo", "0", "--vary", "mass=10%"], "--monte-carlo 0: expected a whole number"),
        (["--monte-carlo", "3"], "--monte-carlo needs the spreads"),
        (["--vary", "mass=10%"], "--vary and --vary-file need --monte-carlo N"),
        (["--monte-carlo", "3", "--vary", "mass=10%", "--batch", "0"], "--batch 0"),
    ],
)
def test_bad_monte_carlo_arguments_exit_2_naming_the_field(tmp_path, capsys, args, message):
    code, out, err = run_cli(capsys, *args, "--duration", "0.1", "--out", tmp_path)
    assert code == 2 and out == ""
    assert message in err and len(err.strip().splitlines()) == 1


def test_drive_spreads_scale_the_stated_levels_per_joint():
    """friction=, stiffness=, backlash= draw one factor per joint on the experiment's levels,
    and the drawn plant carries them (the drive is not dropped from a drawn plant)."""
    experiment = Experiment().replace({
        "sim.duration": 0.5, "sim.dt": 2.5e-4, "plant.drive.friction.coulomb": 0.46,
        "plant.drive.friction.static": 0.6, "plant.drive.friction.side": "motor",
        "plant.drive.flexibility.stiffness": 43.0, "plant.drive.flexibility.backlash": 0.05})
    run = build_run(experiment)
    spec = VariationSpec.parse(["friction=30%", "stiffness=20%", "backlash=50%"])
    loop, draws = montecarlo.varied_loop(run, spec, 0, 3)
    drawn, base = loop.plant.drive_spec, run.plant.drive_spec
    np.testing.assert_allclose(drawn["coulomb"], base["coulomb"] * draws["friction"])
    np.testing.assert_allclose(drawn["stiction"], base["stiction"] * draws["friction"])
    np.testing.assert_allclose(drawn["stiffness"], base["stiffness"] * draws["stiffness"])
    np.testing.assert_allclose(drawn["backlash"], base["backlash"] * draws["backlash"])
    assert all(0.7 <= f <= 1.3 for f in draws["friction"])
