"""The scorecard: its protocol, how each axis reaches the experiment, the success criterion,
the scores, and ``lcp-bench score`` / ``lcp-bench leaderboard`` end to end on a small
protocol (2 axes × 3 levels × 2 plants, 0.4 s runs)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import lcp_control as lc
from lcp_control.cli import bench
from lcp_control.cli.score import base_experiment, entries_from
from lcp_control.core.exceptions import ParameterError
from lcp_control.experiment.stages import build_run, nominal_model
from lcp_control.scorecard import (
    Success,
    axis_score,
    parse_entry,
    plan_scorecard,
    read_protocol,
    verdict,
)
from lcp_control.study.montecarlo import varied_loop

#: The axes the protocol v1 must have (the factors the scorecard promises).
V1_AXES = ("model-error", "kinematic", "noise-x", "noise-q", "noise-i", "bandwidth", "rate",
           "delay", "disturbance", "friction-tanh", "friction-lugre", "stiffness", "backlash",
           "payload")

SMALL = """
name = "small test protocol"
[run]
duration = 0.4
dt = 2e-3
record_every = 10
[plants]
count = 2
seed = 7
vary = { mass = "10%", R = "5%" }
[success.scara]
cost_mm = 1.0
final_error_mm = 1.0
saturated_fraction = 0.05
variation_V_per_s = 2000.0
[success.arm]
cost_mm = 2.0
final_error_mm = 2.0
saturated_fraction = 0.05
variation_V_per_s = 2000.0
[axes.disturbance]
fields = ["plant.disturbance"]
template = "step:{}@0.1"
levels = ["none", 0.1, {big}]
unit = "V"
[axes.noise-i]
fields = ["sensing.i.noise"]
levels = [0.0, 0.01, 0.1]
unit = "A"
"""


def small_protocol(tmp_path: Path, big: float = 4.0, name: str = "small.toml") -> Path:
    path = tmp_path / name
    path.write_text(SMALL.replace("{big}", repr(big)))
    return path


# --- the protocol -------------------------------------------------------------------------
def test_v1_has_every_axis_at_about_eight_levels():
    protocol = read_protocol()
    assert tuple(protocol.axes) == V1_AXES
    assert all(7 <= len(axis.levels) <= 9 for axis in protocol.axes.values())
    assert set(protocol.success) == {"scara", "arm"}


def test_hash_is_of_the_content_not_of_comments(tmp_path):
    text = small_protocol(tmp_path).read_text()
    commented = tmp_path / "commented.toml"
    commented.write_text("# a comment\n" + text.replace("[run]", "[run]  # the length"))
    changed = small_protocol(tmp_path, big=5.0, name="changed.toml")
    a, b, c = (read_protocol(p) for p in (tmp_path / "small.toml", commented, changed))
    assert a.sha256 == b.sha256
    assert a.sha256 != c.sha256
    assert len(a.sha256) == 64


def test_unknown_key_is_refused_with_file_and_line(tmp_path):
    path = small_protocol(tmp_path)
    text = path.read_text().replace('unit = "A"', 'unit = "A"\nlevles = [1]')
    path.write_text(text)
    line = text.splitlines().index("levles = [1]") + 1
    with pytest.raises(ParameterError, match=rf"small.toml:{line}: axes.noise-i.levles"):
        read_protocol(path)


def test_a_level_of_the_wrong_type_is_refused_naming_axis_and_level(tmp_path):
    path = small_protocol(tmp_path)
    path.write_text(path.read_text().replace("levels = [0.0, 0.01, 0.1]",
                                             'levels = [0.0, "loud", 0.1]'))
    with pytest.raises(ParameterError, match=r"axes.noise-i.levels: level 1"):
        read_protocol(path)


# --- each axis reaches the experiment -------------------------------------------------------
@pytest.fixture(scope="module")
def v1_plan():
    protocol = read_protocol()
    robot = lc.load_robot("scara")
    base = base_experiment(robot, "scara", protocol, {})
    return plan_scorecard(protocol, base, (parse_entry("no-robust"),), robot)


def _built(plan, axis: str, level: int):
    """The run of plant 0 at ``level`` of ``axis``: its built Run and the closed loop."""
    cell = next(c for c in plan.cells if c.axis == axis and c.level == level and c.plant == 0)
    run = plan.runs[cell.key]
    built = build_run(run.experiment, robot=plan.robot, check_path=False)
    loop = built.loop() if run.variation is None else varied_loop(built, run.variation,
                                                                    run.seed, run.plant)[0]
    return run, built, loop


def _check_model_error(plan, level, run, built, loop):
    spread = plan.protocol.axes["model-error"].levels[level] / 100
    for name in ("resistance", "inductance", "k_b"):
        factor = getattr(loop.plant.motors, name) / getattr(built.plant.motors, name)
        assert np.all(np.abs(factor - 1) <= spread + 1e-12)
        assert np.max(np.abs(factor - 1)) > spread / 10  # drawn, not left at 1
    masses = np.array([i.mass for i in loop.plant.robot.model.inertias[1:]])
    nominal = np.array([i.mass for i in built.robot.model.inertias[1:]])
    assert np.max(np.abs(masses / nominal - 1)) > spread / 10


def _check_kinematic(plan, level, run, built, loop):
    error = plan.protocol.axes["kinematic"].levels[level]
    nominal = nominal_model(run.experiment, built.robot, built.plant.motors)
    miss = nominal.robot.tip_position(built.q0) - built.robot.tip_position(built.q0)
    assert run.experiment.law.nominal.link_error == error
    assert np.linalg.norm(miss) > 0.01 * error  # links of 0.1-0.4 m off by ±e [m]


def _sensor(signal):
    def check(plan, level, run, built, loop):
        value = plan.protocol.axes[f"noise-{signal}"].levels[level]
        assert built.sensing.model(signal).noise == value
    return check


def _check_bandwidth(plan, level, run, built, loop):
    value = plan.protocol.axes["bandwidth"].levels[level]
    assert [built.sensing.model(s).bandwidth for s in "xqi"] == [value] * 3


def _check_rate(plan, level, run, built, loop):
    assert built.sampling.rate == plan.protocol.axes["rate"].levels[level]
    assert _built(plan, "rate", 0)[1].sampling is None  # "none": continuous time


def _check_delay(plan, level, run, built, loop):
    assert built.sampling.delay == plan.protocol.axes["delay"].levels[level]
    assert built.sampling.rate == 1000.0


def _check_disturbance(plan, level, run, built, loop):
    volts = plan.protocol.axes["disturbance"].levels[level]
    phi = built.plant.disturbance
    assert np.allclose(phi(2.0), volts) and np.allclose(phi(0.5), 0.0)  # the step at 1 s


def _friction(model):
    def check(plan, level, run, built, loop):
        axis = plan.protocol.axes[f"friction-{model}"]
        friction = built.plant.drive.friction
        assert friction.model == model
        assert friction.coulomb == axis.levels[level]
        assert math.isclose(friction.static, 1.3 * axis.levels[level])
        assert _built(plan, f"friction-{model}", 0)[1].plant.drive.friction is None
    return check


def _check_stiffness(plan, level, run, built, loop):
    value = plan.protocol.axes["stiffness"].levels[level]
    assert built.plant.drive.flexibility.stiffness == value
    assert _built(plan, "stiffness", 0)[1].plant.drive.flexibility is None  # rigid


def _check_backlash(plan, level, run, built, loop):
    flexibility = built.plant.drive.flexibility
    assert flexibility.backlash == plan.protocol.axes["backlash"].levels[level]
    assert flexibility.stiffness == 43.0


def _check_payload(plan, level, run, built, loop):
    payload = built.plant.payload
    assert payload.mass == plan.protocol.axes["payload"].levels[level]
    assert payload.time == 2.5
    assert _built(plan, "payload", 0)[1].plant.payload is None


CHECKS = {
    "model-error": _check_model_error, "kinematic": _check_kinematic,
    "noise-x": _sensor("x"), "noise-q": _sensor("q"), "noise-i": _sensor("i"),
    "bandwidth": _check_bandwidth, "rate": _check_rate, "delay": _check_delay,
    "disturbance": _check_disturbance, "friction-tanh": _friction("tanh"),
    "friction-lugre": _friction("lugre"), "stiffness": _check_stiffness,
    "backlash": _check_backlash, "payload": _check_payload,
}


def test_every_v1_axis_has_a_check():
    assert tuple(CHECKS) == V1_AXES


@pytest.mark.parametrize("axis", V1_AXES)
def test_the_levels_of_each_axis_reach_the_run(v1_plan, axis):
    """The second and the last level of the axis, built as the scorecard runs them."""
    last = len(v1_plan.protocol.axes[axis].levels) - 1
    for level in (1, last):
        run, built, loop = _built(v1_plan, axis, level)
        CHECKS[axis](v1_plan, level, run, built, loop)
        assert run.experiment.sensing.estimator == "dirty"  # the protocol's base, everywhere
        assert run.experiment.sim.duration == v1_plan.protocol.run.duration


def test_plants_are_common_to_every_law():
    protocol = read_protocol()
    robot = lc.load_robot("scara")
    base = base_experiment(robot, "scara", protocol, {})
    entries = (parse_entry("no-robust"), parse_entry("fixed-bound(rho=2)"))
    plan = plan_scorecard(protocol, base, entries, robot)
    loops = []
    for entry in entries:
        cell = next(c for c in plan.cells if c.law == entry.label and c.axis == "model-error"
                    and c.level == 4 and c.plant == 1)
        run = plan.runs[cell.key]
        built = build_run(run.experiment, robot=robot, check_path=False)
        loops.append(varied_loop(built, run.variation, run.seed, run.plant)[0])
        assert run.experiment.sensing.seed == protocol.plants.seed + 1
    assert np.array_equal(loops[0].plant.motors.resistance, loops[1].plant.motors.resistance)
    assert not np.allclose(loops[0].plant.motors.resistance,
                           lc.MotorSet.for_robot(robot).resistance)


def test_a_level_too_stiff_for_the_step_is_refused_with_the_step_that_would_do(tmp_path):
    path = tmp_path / "stiff.toml"
    path.write_text(SMALL.replace("{big}", "4.0") + """
[axes.stiffness]
fields = ["plant.drive.flexibility.stiffness"]
levels = ["none", 43000.0]
""")
    protocol = read_protocol(path)
    robot = lc.load_robot("scara")
    with pytest.raises(ParameterError, match=r"axis 'stiffness', level 1 .*dt"):
        plan_scorecard(protocol, base_experiment(robot, "scara", protocol, {}),
                       (parse_entry("no-robust"),), robot)


# --- the success criterion ---------------------------------------------------------------
CRITERION = Success(cost_mm=1.0, final_error_mm=1.0, saturated_fraction=0.05,
                    variation_V_per_s=2000.0)
GOOD = {"status": "ok", "diverged": None, "C_f_mm": 0.5, "final_error_mm": 0.4,
        "saturation_fraction": [0.0, 0.01, 0.0], "voltage_variation_V_per_s": 12.0}


@pytest.mark.parametrize(("change", "reason"), [
    ({"C_f_mm": 1.5}, "C_f > 1 mm"),
    ({"C_f_mm": math.nan}, "C_f > 1 mm"),
    ({"final_error_mm": 1.2}, "final error > 1 mm"),
    ({"final_error_mm": None}, "final error > 1 mm"),
    ({"saturation_fraction": [0.0, 0.06, 0.0]}, "saturated > 0.05 of the time"),
    ({"voltage_variation_V_per_s": 2500.0}, "voltage variation > 2000 V/s"),
    ({"diverged": "simulation diverged at t = 1 s"}, "diverged"),
    ({"status": "could not run", "error": "RuntimeError: x"}, "could not run"),
])
def test_each_clause_of_the_criterion_can_fail(change, reason):
    assert verdict(GOOD, CRITERION) == (True, [])
    ok, failed = verdict({**GOOD, **change}, CRITERION)
    assert not ok and failed == [reason]


def test_breaking_level_is_the_first_whose_median_run_fails():
    axis = read_protocol().axes["noise-i"]

    def level(successes, runs=2, cnr=0):
        return {"runs": runs, "successes": successes, "could_not_run": cnr}

    score = axis_score(axis, [level(2), level(1), level(0), level(2), *[level(0)] * 4])
    assert score["fraction"] == pytest.approx(5 / 16)
    assert score["breaking_level"] == 2 and score["breaking_label"] == "0.03 A"
    assert axis_score(axis, [level(2)] * 8)["breaking_level"] is None


# --- law entries -------------------------------------------------------------------------
def test_law_entries_with_parameters():
    entries, base = entries_from([("law", "fixed-bound(rho=2)"), ("law", "fixed-bound"),
                                  ("set", "law.rho=5.0"), ("set", "sim.duration=2"),
                                  ("law", "legendre(gamma=1e4, terms=13)")])
    assert [e.label for e in entries] == ["fixed-bound(rho=2)", "fixed-bound(rho=5.0)",
                                          "legendre(gamma=10000.0, terms=13)"]
    assert base == {"sim.duration": 2}
    with pytest.raises(ParameterError, match="does not accept the parameters"):
        parse_entry("fixed-bound(rhoo=2)")
    with pytest.raises(ParameterError, match="after its --law"):
        entries_from([("set", "law.rho=2")])


# --- lcp-bench score end to end ----------------------------------------------------------
def _score(tmp_path, capsys, out, protocol, *laws):
    argv = ["score", "--protocol", str(protocol), "--out", str(out)]
    for law in laws:
        argv += ["--law", law]
    status = bench.main(argv)
    captured = capsys.readouterr()
    assert status == 0, captured.err
    return json.loads((out / "scorecard.json").read_text()), captured.out


@pytest.fixture(scope="module")
def scored(tmp_path_factory):
    """Two laws that are the same law (``scaled_gain`` at gain 1 is ``no-robust``) and a law
    that trips at 4 V, by raising and by diverging, scored on the small protocol."""
    tmp = tmp_path_factory.mktemp("score")
    protocol = small_protocol(tmp)
    out = tmp / "a"
    argv = ["score", "--protocol", str(protocol), "--out", str(out), "--law", "no-robust",
            "--law", "custom_laws:scaled_gain(gain=1.0)", "--law",
            "custom_laws:OvercurrentTrip(trip=1.0)", "--law",
            "custom_laws:OvercurrentTrip(trip=1.0, action='nan')"]
    assert bench.main(argv) == 0
    return tmp, protocol, out, json.loads((out / "scorecard.json").read_text())


@pytest.mark.slow
def test_score_writes_the_leaderboard(scored):
    tmp, protocol, out, board = scored
    assert board["protocol"]["sha256"] == read_protocol(protocol).sha256
    for name in ("leaderboard.md", "leaderboard.csv", "leaderboard.html", "protocol.toml",
                 "experiment.toml", "figures/curves.png", "figures/radar.png",
                 "figures/axis-disturbance.png", "cards/no-robust.md",
                 "cards/no-robust-curves.png"):
        assert (out / name).is_file(), name
    page = (out / "leaderboard.html").read_text()
    assert page.count("data:image/png;base64,") == 2 + 2 * 4 and "src='http" not in page
    assert lc.Experiment.load(out / "experiment.toml").sim.duration == 0.4
    # the saved protocol is the canonical text: it reads back to the same hash
    assert read_protocol(out / "protocol.toml").sha256 == board["protocol"]["sha256"]
    labels = [e["label"] for e in board["entries"]]
    assert labels == ["no-robust", "custom_laws:scaled_gain(gain=1.0)",
                      "custom_laws:OvercurrentTrip(trip=1.0)",
                      "custom_laws:OvercurrentTrip(trip=1.0, action='nan')"]
    csv_rows = (out / "leaderboard.csv").read_text().splitlines()
    assert len(csv_rows) == 5 and board["protocol"]["sha256"] in csv_rows[1]


@pytest.mark.slow
def test_the_same_law_by_two_names_scores_the_same(scored):
    """scaled_gain(gain=1) is no-robust: every level's statistics agree to the bit."""
    _, _, _, board = scored
    a, b = board["entries"][:2]
    assert a["axes"] == b["axes"] and a["score"] == b["score"]
    assert a["nominal"]["C_f_mm"] == b["nominal"]["C_f_mm"]
    assert a["feedback"] == ["x", "q"]


@pytest.mark.slow
def test_nominal_cost_is_that_of_the_experiment_simulated_directly(scored):
    tmp, protocol, out, board = scored
    experiment = lc.Experiment.load(out / "experiment.toml")
    experiment = read_protocol(protocol).base_experiment(experiment).replace(
        {"law.name": "no-robust"})
    assert lc.simulate(experiment).summary()["C_f_mm"] == board["entries"][0]["nominal"]["C_f_mm"]


@pytest.mark.parametrize("which", [2, 3])
@pytest.mark.slow
def test_a_law_that_raises_or_diverges_fails_there_and_is_kept_elsewhere(scored, which):
    _, _, out, board = scored
    trip = board["entries"][which]
    big = trip["axes"]["disturbance"]["levels"][2]
    assert big["successes"] == 0
    if which == 2:  # raised: could not run, its message kept
        assert big["could_not_run"] == 2 and "overcurrent" in big["errors"][0]
    else:  # diverged: a finished run that fails
        assert big["could_not_run"] == 0 and big["failed"]["diverged"] == 2
    # its other levels and its other axis ran, and succeed as the u_r = 0 law does
    reference = board["entries"][0]["axes"]
    for axis, levels in (("disturbance", (0, 1)), ("noise-i", (0, 1, 2))):
        for k in levels:
            mine = trip["axes"][axis]["levels"][k]
            assert mine["could_not_run"] == 0
            assert mine["successes"] == reference[axis]["levels"][k]["successes"]
    table = (out / "leaderboard.md").read_text()
    assert (f"{trip['label']}: could not run at disturbance 2" in table) == (which == 2)


@pytest.mark.slow
def test_a_rerun_simulates_nothing(scored, capsys):
    tmp, protocol, out, board = scored
    before = {p.name: p.stat().st_mtime_ns for p in (out / "runs").glob("*.json")}
    again, printed = _score(tmp, capsys, out, protocol, "no-robust",
                            "custom_laws:scaled_gain(gain=1.0)",
                            "custom_laws:OvercurrentTrip(trip=1.0)",
                            "custom_laws:OvercurrentTrip(trip=1.0, action='nan')")
    assert f"0 runs simulated, {len(before)} reused" in printed
    assert {p.name: p.stat().st_mtime_ns for p in (out / "runs").glob("*.json")} == before
    assert again["entries"] == board["entries"]
    # 4 laws × (1 nominal + 2 axes × 3 levels × 2 plants), the first levels of both axes the
    # same runs
    assert len(before) == 4 * (1 + 2 * 3 * 2 - 2)


@pytest.mark.slow
def test_merging_two_folders_gives_the_table_of_both(scored, capsys):
    tmp, protocol, out, board = scored
    other, _ = _score(tmp, capsys, tmp / "b", protocol, "fixed-bound(rho=2)")
    merged_dir = tmp / "merged"
    assert bench.main(["leaderboard", str(out), str(tmp / "b"), "--out", str(merged_dir)]) == 0
    printed = capsys.readouterr().out
    merged = json.loads((merged_dir / "scorecard.json").read_text())
    assert merged["entries"] == board["entries"] + other["entries"]
    assert "fixed-bound(rho=2)" in printed and "no-robust" in printed
    assert (merged_dir / "leaderboard.html").is_file()


@pytest.mark.slow
def test_mixing_protocols_is_refused(scored, capsys):
    tmp, protocol, out, board = scored
    changed = small_protocol(tmp, big=3.0, name="other.toml")
    other, _ = _score(tmp, capsys, tmp / "c", changed, "no-robust")
    status = bench.main(["leaderboard", str(out), str(tmp / "c"), "--out", str(tmp / "m2")])
    err = capsys.readouterr().err
    assert status == 2
    assert err.count("\n") == 1 and "refusing to mix protocols" in err
    assert board["protocol"]["sha256"] in err and other["protocol"]["sha256"] in err
    # the reused no-robust runs of the shared levels were not simulated again
    assert other["entries"][0]["axes"]["noise-i"] == board["entries"][0]["axes"]["noise-i"]


@pytest.mark.dask
@pytest.mark.slow
def test_a_dask_cluster_gives_the_rows_of_the_local_score(scored, dask_scheduler, capsys):
    tmp, protocol, out, board = scored
    argv = ["score", "--protocol", str(protocol), "--out", str(tmp / "dask"), "--law",
            "no-robust", "--scheduler", dask_scheduler]
    assert bench.main(argv) == 0, capsys.readouterr().err
    remote = json.loads((tmp / "dask" / "scorecard.json").read_text())
    assert remote["entries"][0] == board["entries"][0]
    for path in (tmp / "dask" / "runs").glob("*.json"):
        mine, local = (json.loads(p.read_text()) for p in (path, out / "runs" / path.name))
        mine.pop("wall_s"), local.pop("wall_s")
        assert mine == local
