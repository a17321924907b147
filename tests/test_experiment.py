"""The experiment: typed fields, its TOML file, dotted names, its schema and its errors."""

from __future__ import annotations

import csv
import json
import math
import subprocess
import sys

import numpy as np
import pytest

import lcp_control as lc
from lcp_control.experiment.definition import RENAMED, field_unit, json_schema
from lcp_control.experiment.stages import build_run
from lcp_control.model.drive import Flexibility, Friction

RICH = {
    "robot.axes": "xy", "path.radius": 0.08, "path.center": (0.45, 0.15, 0.37),
    "start.offset": 1e-17, "start.current": "hold", "start.settle": 0.25,
    "plant.drive.friction.coulomb": 0.05, "plant.drive.friction.model": "lugre",
    "plant.drive.flexibility.stiffness": 43.0, "plant.payload.mass": 0.5,
    "plant.payload.time": 2.0, "plant.disturbance": "step:0.5@2",
    "plant.motors": {"quill": lc.MotorParameters(gear=0.01)},
    "law.name": "conventional", "law.nominal.model": "uncertain", "law.gamma": 1e4,
    "law.basis": "chebyshev", "sensing.i.bits": 12, "sensing.i.range": 25.0,
    "sensing.x.noise": 1e-4, "sensing.estimator": "dirty", "sampling.rate": 1000.0,
    "sampling.delay": 1, "sim.duration": 0.1 + 0.2, "sim.record_every": 3,
}


def test_toml_round_trip_is_exact_for_every_part():
    experiment = lc.Experiment().replace(RICH)
    text = experiment.to_toml()
    again = lc.Experiment.from_toml(text)
    assert again == experiment
    assert again.sim.duration == 0.1 + 0.2  # the float's last bit survives the text
    assert again.plant.drive.friction == Friction(coulomb=0.05, model="lugre")
    assert again.plant.drive.flexibility == Flexibility(43.0)
    assert math.isinf(again.sensing.q.range)  # inf written and read as TOML's inf
    assert lc.Experiment.from_toml(experiment.to_toml(defaults=False)) == experiment


def test_dotted_fields_create_absent_parts_and_read_back():
    experiment = lc.Experiment().replace({"plant.payload.mass": 0.5, "law.gamma": 2e4})
    assert experiment.plant.payload == lc.Payload(0.5, 0.0)
    assert experiment.law.parameters == {"gamma": 2e4}
    assert experiment.get("law.gamma") == experiment.get("law.parameters.gamma") == 2e4
    assert experiment.get("plant.drive.friction.coulomb") is None  # no friction part
    assert experiment.replace({"plant.payload": None}).plant.payload is None


def test_every_former_setup_field_has_a_home_that_resolves():
    for old, new in RENAMED.items():
        lc.experiment.definition.field_type(new)  # raises for a dotted name that is no field
        with pytest.raises(lc.ParameterError, match=f"now '{new}'"):
            lc.Experiment().replace({old: 1})


@pytest.mark.parametrize(("change", "message"), [
    ({"sim.duraton": 2.0}, r"^sim\.duraton: unknown field of SimSpec; did you mean 'duration'"),
    ({"friction_coulomb": 0.05}, r"^friction_coulomb: this field is now "
                                 r"'plant\.drive\.friction\.coulomb'$"),
    ({"sim.duration": "2"}, r"^sim\.duration = '2': expected a number$"),
    ({"sim.duration": -1.0}, r"^sim\.duration=-1\.0: expected a finite number > 0$"),
    ({"plant.drive.friction.coulomb": -1.0},
     r"^plant\.drive\.friction\.coulomb: .*expected a finite number ≥ 0"),
    ({"law.nominal.model": "uncertian"}, r"did you mean 'uncertain'"),
    ({"sampling.delay": 2}, r"^sampling\.rate: required \(a number\)$"),
])
def test_a_mistake_is_one_line_naming_the_dotted_field(change, message):
    with pytest.raises(lc.ParameterError, match=message) as caught:
        lc.Experiment().replace(change)
    assert "\n" not in str(caught.value)


def test_keyword_mistakes_get_the_toolkits_message():
    with pytest.raises(lc.ParameterError, match="now 'plant.drive.friction.coulomb'"):
        lc.Experiment(friction_coulomb=0.05)
    with pytest.raises(lc.ParameterError, match="did you mean 'duration'"):
        lc.SimSpec(duraton=2.0)
    with pytest.raises(lc.ParameterError, match="sim.duration='2'"):
        lc.SimSpec(duration="2")
    with pytest.raises(lc.ParameterError, match="Experiment.sim is a str"):
        lc.Experiment(sim="2")


def test_a_files_mistake_names_the_file_and_line(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("[sim]\ndt = 0.002\nduration = \"2\"\n\n[plant.drive.friction]\n"
                    "coulomb = 0.05\n")
    with pytest.raises(lc.ParameterError, match=rf"^{path}:3: sim\.duration = '2'"):
        lc.Experiment.load(path)
    path.write_text("[plant.drive.friction]\nviscous = 0.0\ncoulomb = -1.0\n")
    with pytest.raises(lc.ParameterError, match=rf"^{path}:3: plant\.drive\.friction\.coulomb"):
        lc.Experiment.load(path)
    path.write_text("[sim]\nduraton = 2.0\n")
    with pytest.raises(lc.ParameterError, match=rf"^{path}:2: sim\.duraton: .*'duration'"):
        lc.Experiment.load(path)
    path.write_text("[sim\n")
    with pytest.raises(lc.ParameterError, match=rf"^{path}: not a TOML file"):
        lc.Experiment.load(path)


def test_the_json_schema_accepts_a_file_and_refuses_its_mistakes():
    jsonschema = pytest.importorskip("jsonschema")
    schema = json_schema()
    # inf is no JSON number: the sensing parts (range = inf) are left out here
    finite = lc.Experiment().replace({k: v for k, v in RICH.items() if "sensing" not in k})
    payload = json.loads(json.dumps(finite.to_data(), default=str).replace("Infinity", "1e308"))
    jsonschema.validate(payload, schema)
    for bad in ({"sim": {"duraton": 2.0}}, {"sim": {"duration": "2"}},
                {"law": {"nominal": {"model": "uncertian"}}}):
        with pytest.raises(jsonschema.ValidationError):
            jsonschema.validate(bad, schema)
    assert schema["properties"]["sim"]["properties"]["duration"]["x-unit"] == "s"
    assert field_unit("plant.drive.friction.coulomb") == "N·m at the motor"


def test_repr_says_what_differs_from_the_defaults():
    assert repr(lc.Experiment()) == "Experiment()"
    text = repr(lc.Experiment().replace({"sim.duration": 2.0, "law.gamma": 1e4}))
    assert text == "Experiment(law.parameters.gamma=10000.0, sim.duration=2.0)"
    assert len(repr(lc.Experiment().replace(RICH))) < 500


def test_simulate_honours_sensing_sampling_and_recording(scara):
    base = lc.Experiment().replace({"sim.duration": 0.2, "sensing.i.noise": 0.01})
    decimated = lc.simulate(base.replace({"sim.record_every": 4}), robot=scara)
    assert decimated.t.size == round(0.2 / 2e-3 / 4) + 1
    assert decimated.sensing is not None  # the measured signals were recorded
    # digital control at 250 Hz (T_s = 2 steps): the held voltage changes every other step
    held = lc.simulate(base.replace({"sampling.rate": 250.0}), robot=scara).voltage
    unchanged = np.all(held[1:] == held[:-1], axis=1)
    assert 0.4 < unchanged.mean() < 0.6
    continuous = lc.simulate(base, robot=scara).voltage
    assert np.all(continuous[1:] == continuous[:-1], axis=1).mean() < 0.05


def test_a_law_object_runs_in_place_of_the_named_one(scara):
    experiment = lc.Experiment().replace({"sim.duration": 0.3, "law.name": "no-robust"})
    named = lc.simulate(experiment, robot=scara)
    given = lc.simulate(experiment, law=lc.TaskSpaceLaw, robot=scara)
    assert np.array_equal(named.voltage, given.voltage)
    doubled = lc.simulate(experiment.replace({"law.kp": 40.0}), law=lc.TaskSpaceLaw,
                          robot=scara)
    assert not np.array_equal(doubled.voltage, named.voltage)


def test_simulate_batch_equals_one_by_one(scara):
    base = lc.Experiment().replace({"sim.duration": 0.3})
    experiments = [base, base.with_scenario("uncertain"), base.replace({"sim.dt": 1e-3})]
    batch = lc.simulate_batch(experiments, robot=scara)
    for experiment, result in zip(experiments, batch, strict=True):
        alone = lc.simulate(experiment, robot=scara)
        assert np.array_equal(alone.voltage, result.voltage)


def test_scenario_is_a_value_parsed_once():
    scenario = lc.Scenario.parse("uncertain-no-robust")
    assert scenario == lc.Scenario("uncertain", "no-robust") and str(scenario) == \
        "uncertain-no-robust"
    experiment = lc.Experiment().with_scenario("uncertain")
    assert experiment.law.nominal.model == "uncertain" and experiment.law.name == "legendre"
    assert experiment.scenario.name == "uncertain"


def test_a_hold_start_begins_from_the_settled_state(scara):
    experiment = lc.Experiment().replace({"sim.duration": 0.2, "start.current": "hold",
                                          "start.settle": 0.3})
    run = build_run(experiment, robot=scara)
    result = run.simulate()
    settled = run.settled
    assert np.array_equal(result.q[0], settled["q0"])
    assert np.array_equal(result.current[0], settled["current0"])
    assert np.array_equal(result.law_state[0], settled["law_state0"])
    # the settling ran on X_d(0): the tip ended near it and nearly at rest
    assert settled["error_m"] < 1e-3 and settled["speed_m_per_s"] < 1e-2


def test_the_holding_current_balances_gravity_in_closed_form(ur5):
    from lcp_control.experiment.run import holding_current
    from lcp_control.experiment.stages import build_plant, setup_robot

    robot = ur5
    experiment = lc.experiment.arms.arm_experiment(robot)
    plant = build_plant(experiment, setup_robot(experiment, robot))
    q = np.asarray(experiment.start.q0)
    current = holding_current(plant, q)
    # (K_b/r) I_a = G(q), eq. (2) at rest: the joint torque of the current balances gravity,
    # checked against gravity from RNEA at zero velocity and acceleration
    import pinocchio as pin

    gravity = pin.rnea(plant.model, plant.data, q, np.zeros(robot.nv), np.zeros(robot.nv))
    assert np.allclose(plant.motors.k_r * current, gravity, rtol=1e-12, atol=1e-12)
    assert np.abs(current).max() > 0.1  # the UR5's shoulder holds its arm


def _bench(*args, cwd):
    return subprocess.run([sys.executable, "-m", "lcp_control.cli.bench", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=600)


def _rows(folder):
    with open(folder / "results.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    from lcp_control.study import TIMING_KEYS

    return [{k: v for k, v in row.items() if k not in TIMING_KEYS} for row in rows]


@pytest.mark.slow
def test_lcp_bench_runs_a_file_and_a_study_again_from_its_folder(tmp_path):
    path = tmp_path / "experiment.toml"
    experiment = lc.Experiment().replace({"sim.duration": 0.4, "law.gamma": 1e4})
    path.write_text(experiment.to_toml() + '\n[study]\nscenarios = ["nominal", "no-robust"]\n'
                    'sizes = [11]\n')
    done = _bench("run", str(path), "--out", "first", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    first = _rows(tmp_path / "first")
    alone = lc.simulate(experiment)
    nominal = next(r for r in first if r["scenario"] == "nominal")
    assert float(nominal["C_f_mm"]) == alone.metrics()["C_f_mm"]
    # the folder's experiment.toml holds the study: it runs again, row for row
    done = _bench("run", str(tmp_path / "first" / "experiment.toml"), "--out", "second",
                  cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert _rows(tmp_path / "second") == first


def test_lcp_bench_set_and_sweep_by_dotted_name(tmp_path):
    done = _bench("--sizes", "11", "--scenarios", "nominal", "--duration", "0.3",
                  "--set", "plant.payload.mass=0.2", "--sweep", "law.gamma=1e3,1e4",
                  "--out", "swept", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    rows = _rows(tmp_path / "swept")
    assert len(rows) == 2
    for row in rows:
        gamma = float(row["law.gamma"])
        expected = lc.simulate(lc.Experiment().replace({
            "sim.duration": 0.3, "plant.payload.mass": 0.2, "law.gamma": gamma}))
        assert float(row["C_f_mm"]) == expected.metrics()["C_f_mm"]
    assert rows[0]["C_f_mm"] != rows[1]["C_f_mm"]  # γ reached the law


def test_lcp_bench_names_a_mistyped_field_in_one_line(tmp_path):
    done = _bench("--set", "plant.drive.friction.coulmb=0.05", "--out", "x", cwd=tmp_path)
    assert done.returncode == 2
    assert done.stderr.strip().count("\n") == 0
    assert "did you mean 'coulomb'" in done.stderr


@pytest.mark.slow
def test_lcp_bench_prints_the_schema_and_the_keys(tmp_path):
    schema = _bench("schema", cwd=tmp_path)
    assert json.loads(schema.stdout)["properties"]["plant"]["additionalProperties"] is False
    keys = _bench("keys", cwd=tmp_path).stdout
    assert "plant.drive.friction.coulomb [N·m at the motor]: a number" in keys


def test_monte_carlo_varies_any_numeric_field_by_its_dotted_name(tmp_path):
    done = _bench("--scenarios", "uncertain", "--duration", "0.3", "--monte-carlo", "3",
                  "--vary", "law.nominal.jacobian_scale=20%", "start.offset=0:1e-3",
                  "--out", "mc", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    rows = [json.loads(p.read_text()) for p in sorted((tmp_path / "mc" / "runs").glob("*.json"))]
    assert len(rows) == 3
    scales = set()
    for row in rows:
        varied = row["varied"]
        scale = varied["law.nominal.jacobian_scale"]
        assert 0.4 <= scale <= 0.6 and 0.0 <= varied["start.offset"] <= 1e-3
        assert row["controller_parameters"]["jacobian_scale"] == scale  # it reached the law
        again = lc.simulate(lc.Experiment().with_scenario("uncertain").replace({
            "sim.duration": 0.3, "law.nominal.jacobian_scale": scale,
            "start.offset": varied["start.offset"]}))
        assert row["C_f_mm"] == again.metrics()["C_f_mm"]
        scales.add(scale)
    assert len(scales) == 3


def test_a_spread_of_a_field_that_is_no_number_is_refused():
    from lcp_control.model.variations import VariationSpec
    from lcp_control.study.sweeps import check_varied_fields

    with pytest.raises(lc.ParameterError, match="does not hold a real number"):
        check_varied_fields(VariationSpec.parse(["sim.record_every=20%"]))
    with pytest.raises(lc.ParameterError, match="did you mean 'jacobian_scale'"):
        check_varied_fields(VariationSpec.parse(["law.nominal.jacobian_scal=20%"]))
    with pytest.raises(lc.ParameterError, match="change the sign"):
        VariationSpec.parse(["sim.dt=100%"])


def test_a_hold_start_cuts_the_ur5s_early_sag_at_least_fivefold(ur5):
    """The goal of the settled start: the UR5's peak task error over the first 0.1 s falls at
    least 5× (zero current: the arm sags under gravity until the law catches it)."""
    robot = ur5
    # the arm table's 10 s run, cut to its first 0.5 s: the basis keeps its 10 s window
    zero = lc.experiment.arms.arm_experiment(robot, changes={"sim.duration": 0.5,
                                                  "law.basis_horizon": 10.0})
    runs = lc.simulate_batch([zero, zero.replace({"start.current": "hold"})], robot=robot)
    peaks = []
    for result in runs:
        error = np.linalg.norm(result.xd - result.x, axis=1)
        peaks.append(error[result.t <= 0.1].max())
    assert peaks[0] > 5 * peaks[1]


def test_a_file_without_a_study_runs_its_own_law(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text('[law]\nname = "fixed-bound"\n\n[law.parameters]\nrho = 2.0\n\n'
                    '[sim]\nduration = 0.3\n')
    done = _bench("run", str(path), "--out", "mine", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    rows = _rows(tmp_path / "mine")
    assert [row["scenario"] for row in rows] == ["fixed-bound"]
    alone = lc.simulate(lc.Experiment.load(path))
    assert float(rows[0]["C_f_mm"]) == alone.metrics()["C_f_mm"]


def test_the_line_of_each_key_survives_comments_quotes_and_long_arrays():
    from lcp_control.core.toml_text import key_lines

    text = ('# a comment with [brackets] = "and quotes"\n'
            '[path]\n'
            'shape = "waypoints:0.5,0.1,0.3#not a comment"  # but this is\n'
            'center = [\n  0.45,\n  0.15,\n  0.37,\n]\n'
            'radius = 0.1\n'
            '\n[plant.motors."joint one"]\n'
            'gear = 0.01\n'
            '[sim]\nduration.extra = 1\n')
    lines = key_lines(text)
    assert lines["path"] == 2 and lines["path.shape"] == 3 and lines["path.center"] == 4
    assert lines["path.radius"] == 9  # after the array's own lines
    assert lines["plant.motors.joint one.gear"] == 12
    assert lines["sim.duration.extra"] == 14


def test_a_saved_result_carries_its_experiment(tmp_path):
    experiment = lc.Experiment().replace({"sim.duration": 0.2, "law.gamma": 1e4})
    loaded = lc.load_result(lc.simulate(experiment).save(tmp_path / "run.h5"))
    assert lc.Experiment.from_toml(loaded.provenance["experiment"]) == experiment


@pytest.mark.slow
def test_a_kept_study_redraws_its_figures_without_simulating(tmp_path):
    done = _bench("--sizes", "11", "--scenarios", "nominal", "uncertain-conventional",
                  "--duration", "0.3", "--keep-series", "--out", "kept", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    folder = tmp_path / "kept"
    series = sorted((folder / "series").glob("*.h5"))
    assert [p.stem for p in series] == ["nominal-legendre-11", "uncertain-conventional"]
    drawn = {p: p.read_bytes() for p in [folder / "results.png",
                                         *sorted((folder / "figures").glob("*.png"))]}
    assert len(drawn) == 3
    loaded = lc.load_result(series[0])
    assert lc.Experiment.from_toml(loaded.provenance["experiment"]).law.nominal.model == "exact"
    for path in drawn:
        path.unlink()
    runs = {p: p.stat().st_mtime_ns for p in (folder / "runs").glob("*.json")}
    again = _bench("plot", str(folder), cwd=tmp_path)
    assert again.returncode == 0, again.stderr
    assert "redrew 3 figures" in again.stdout
    for path, data in drawn.items():  # the figures the study drew, byte for byte
        assert path.read_bytes() == data, path.name
    assert {p: p.stat().st_mtime_ns for p in (folder / "runs").glob("*.json")} == runs
    missing = _bench("plot", str(tmp_path / "nothing"), cwd=tmp_path)
    assert missing.returncode == 2 and "no experiment.toml here" in missing.stderr
