"""Laws named by the user (:mod:`lcp_control.control.registry`): by import path and by entry point,
in ``Experiment``/``build_run``, ``lcp-bench`` (table and files), ``--monte-carlo``, ``--sweep
law.KEY``, ``--jobs``, Dask and resume; and every message of a name that gives no law.

The laws are those of ``tests/custom_laws.py``: compiled built-in laws in disguise, so the runs
are fast and ``scaled_gain`` at ``gain = 1`` is the built-in ``no-robust`` law bit for bit.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from unit_keys import missing_units  # tests/unit_keys.py

import lcp_control
from lcp_control.cli import bench
from lcp_control.control import builtin
from lcp_control.control import registry as law_registry
from lcp_control.core.exceptions import LawError, LawNotFoundError, ParameterError
from lcp_control.experiment.scenarios import (
    ALL_SCENARIOS,
    Experiment,
    build_run,
    check_scenario,
    scenario_name,
    scenario_parts,
)
from lcp_control.study import TIMING_KEYS, plan_study

LAW = "custom_laws:scaled_gain"
SHORT = ["--duration", "0.3", "--sizes", "11"]
HERE = Path(__file__).parent
#: A 0.1 s run of the paper's experiment.
BRIEF = Experiment().replace({"sim.duration": 0.1})


def run_cli(capsys, *args: object) -> tuple[int, str, str]:
    code = bench.main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


def rows_of(out: Path) -> list[dict]:
    """The rows of a study without their timings (what must be bit-identical)."""
    rows = json.loads((out / "results.json").read_text())["rows"]
    return [{k: v for k, v in row.items() if k not in TIMING_KEYS} for row in rows]


@pytest.fixture(autouse=True)
def fresh_registry():
    """Each test resolves the names again (a test may install a distribution)."""
    law_registry.resolve_law.cache_clear()
    yield
    law_registry.resolve_law.cache_clear()


@pytest.fixture()
def fake_distribution(tmp_path, monkeypatch) -> str:
    """An installed distribution 'fake-laws' registering ``scaled-gain`` (a name with a dash)
    in the entry-point group, found by importlib.metadata on ``sys.path`` like any other."""
    info = tmp_path / "site" / "fake_laws-1.0.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: fake-laws\nVersion: 1.0\n")
    (info / "entry_points.txt").write_text(
        f"[{law_registry.GROUP}]\nscaled-gain = {LAW}\nbroken = custom_laws:missing\n")
    monkeypatch.syspath_prepend(str(tmp_path / "site"))
    return "scaled-gain"


# --- resolving a name -----------------------------------------------------------------------------
#: The built-in laws' own parameters (their factories' keywords in
#: lcp_control/control/builtin.py) and what the run supplies them.
BUILT_IN = {
    "legendre": (builtin.legendre,
                 ("gamma", "lam", "beta", "terms", "basis", "basis_horizon", "initial_scale",
                  "seed", "leakage", "leakage_gain", "projection_bound"), ("duration",)),
    "no-robust": (builtin.no_robust, (), ()),
    "conventional": (builtin.conventional, ("lam", "beta", "disturbance_bound", "bound_norm"),
                     ("true_plant", "disturbance_norm")),
}


def test_built_in_names_resolve_to_built_in_laws():
    """Each built-in law is its factory of controllers/builtin.py with its own parameters
    (every one with a default) and the run's context; a parameter of another law is not
    selected for it."""
    assert set(BUILT_IN) == set(law_registry.LAWS)
    for name, (factory, parameters, context) in BUILT_IN.items():
        law = law_registry.resolve_law(name)
        assert law.built_in and law.origin == "built-in" and law.factory is factory
        assert (law.parameters, law.required, law.any_parameters, law.context) == (
            parameters, (), False, context)
        assert law.select({"gain": 2}) == {}
        assert law.select({"lam": 1e-3, "gain": 2}) == ({"lam": 1e-3} if "lam" in parameters
                                                        else {})


def test_an_import_path_resolves_with_the_parameters_of_its_signature():
    law = law_registry.resolve_law(LAW)
    assert (law.origin, law.parameters, law.required, law.any_parameters) == (
        "import path", ("gain",), (), False)
    assert law.select({"gain": 2.0, "other": 1}) == {"gain": 2.0}
    keywords = law_registry.resolve_law("custom_laws:posture")
    assert keywords.required == ("posture_gain",) and keywords.accepts("anything")
    subclass = law_registry.resolve_law("custom_laws:ScaledController")
    assert subclass.parameters == ("gain",)  # __init__ without self, nominal and kp


def test_a_registered_entry_point_resolves(fake_distribution):
    law = law_registry.resolve_law(fake_distribution)
    assert law.factory is law_registry.resolve_law(LAW).factory
    assert law.origin == f"entry point {LAW!r} of distribution 'fake-laws'"
    assert fake_distribution in law_registry.registered_names()


def test_an_entry_point_is_read_through_importlib_metadata(monkeypatch):
    """The lookup goes through importlib.metadata.entry_points(group=...): a patched one is
    what the registry sees."""
    point = importlib_entry_point("patched-law", LAW)
    seen = []

    def entry_points(**selection):
        seen.append(selection)
        return [point] if selection.get("group") == law_registry.GROUP else []

    monkeypatch.setattr(law_registry.importlib.metadata, "entry_points", entry_points)
    assert law_registry.resolve_law("patched-law").parameters == ("gain",)
    assert seen == [{"group": "lcp_control.laws"}]


def importlib_entry_point(name: str, value: str):
    import importlib.metadata

    return importlib.metadata.EntryPoint(name=name, value=value, group=law_registry.GROUP)


def test_a_name_registered_twice_is_refused(monkeypatch):
    points = [importlib_entry_point("twice", LAW),
              importlib_entry_point("twice", "custom_laws:ScaledController")]
    monkeypatch.setattr(law_registry.importlib.metadata, "entry_points",
                        lambda **selection: points)
    with pytest.raises(LawError, match=r"law 'twice' is registered twice .*"
                                       r"\['custom_laws:ScaledController', 'custom_laws:scaled"):
        law_registry.resolve_law("twice")


# --- every failure: one line naming the law, what was tried and what was expected -----------------
@pytest.fixture()
def failing_module(tmp_path, monkeypatch) -> str:
    (tmp_path / "failing_laws.py").write_text("import numpy\nraise RuntimeError('no gains')\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    return "failing_laws:law"


@pytest.mark.parametrize(
    ("name", "error", "message"),
    [
        ("no_such_laws_xyz:law", LawError,
         r"^law 'no_such_laws_xyz:law': no module named 'no_such_laws_xyz' on the import path$"),
        ("custom_laws:scaled_gian", LawError,
         r"^law 'custom_laws:scaled_gian': module 'custom_laws' has no 'scaled_gian'\. Did you "
         r"mean 'scaled_gain'\? Available callables: \[.*'scaled_gain'.*\]$"),
        ("custom_laws:NOT_CALLABLE", LawError,
         r"^law 'custom_laws:NOT_CALLABLE' is a float, not a factory\(nominal, kp, "
         r"\*\*parameters\) returning a lcp_control Law$"),
        ("custom_laws:no_gain", LawError,
         r"^law 'custom_laws:no_gain' \(import path\) has the signature \(nominal: "
         r"'NominalModel'\) -> 'TaskSpaceLaw': expected a factory\(nominal, kp"),
        ("custom_laws:a:b", LawError,
         r"^law 'custom_laws:a:b': expected package\.module:Attribute, e\.g\. "
         r"'mypackage\.laws:fixed_bound'$"),
        ("fixd-bound", LawNotFoundError,
         r"^Law 'fixd-bound' is neither a built-in law, nor registered in the entry-point group "
         r"'lcp_control\.laws', nor an import path 'package\.module:Attribute'\. Did you mean "
         r"'fixed-bound'\? Available laws: \[.*'conventional', .*'fixed-bound', .*'legendre', "
         r"'no-robust'\]$"),
    ],
)
def test_a_name_that_gives_no_law_says_why_in_one_line(name, error, message):
    with pytest.raises(error, match=message) as caught:
        law_registry.resolve_law(name)
    assert "\n" not in str(caught.value)


def test_a_module_that_fails_while_importing_is_one_line(failing_module):
    with pytest.raises(LawError, match=r"^law 'failing_laws:law': importing module "
                                       r"'failing_laws' failed: RuntimeError: no gains$"):
        law_registry.resolve_law(failing_module)


def test_an_entry_point_that_does_not_load_names_its_distribution(fake_distribution):
    with pytest.raises(LawError, match=r"^law 'broken', registered by distribution 'fake-laws' "
                                       r"as 'custom_laws:missing': module 'custom_laws' has no "
                                       r"'missing'\."):
        law_registry.resolve_law("broken")


def test_a_law_that_returns_no_controller_is_refused(scara):
    with pytest.raises(LawError, match=r"^law 'custom_laws:returns_voltage' \(import path\) "
                                       r"returned a float: expected a factory\(nominal, kp, "
                                       r"\*\*parameters\) returning a lcp_control Law$"):
        build_run(BRIEF.with_scenario("custom_laws:returns_voltage"), robot=scara)


def test_a_parameter_the_law_cannot_use_is_one_line_naming_the_law_and_the_value(scara):
    """A parameter of the wrong kind (a string gain) makes the factory raise inside the law:
    one line naming the law, the parameters it was given and the law's own error."""
    experiment = BRIEF.replace({"law.gain": "abc"}).with_scenario("custom_laws:scaled_gain")
    message = (r"^law 'custom_laws:scaled_gain' \(import path\) could not be built with "
               r"\{'gain': 'abc'\}: TypeError: ")
    with pytest.raises(LawError, match=message) as caught:
        build_run(experiment, robot=scara)
    assert "\n" not in str(caught.value)


@pytest.mark.parametrize(
    ("scenario", "parameters", "message"),
    [
        (LAW, {"gian": 2.0}, r"law\.parameters: no law of the study accepts \['gian'\] "
                             r"\('custom_laws:scaled_gain' accepts \['gain'\]\); "
                             r"did you mean 'gain' for 'gian'\?$"),
        ("nominal", {"gama": 2.0}, r"no law of the study accepts \['gama'\] .*; "
                                   r"did you mean 'gamma' for 'gama'\?$"),
        ("nominal", {"gain": 2.0}, r"no law of the study accepts \['gain'\] \('legendre' "
                                   r"accepts \['gamma', 'lam', 'beta', 'terms', 'basis', "),
        ("custom_laws:posture", {}, r"law 'custom_laws:posture' \(import path\) needs the "
                                    r"parameters \['posture_gain'\]"),
    ],
)
def test_parameters_a_law_does_not_take_are_refused_naming_what_it_takes(
        scara, scenario, parameters, message):
    with pytest.raises(ParameterError, match=message):
        build_run(BRIEF.replace({"law.parameters": parameters}).with_scenario(scenario),
                  robot=scara)


def test_factory_call_refuses_unknown_parameters_naming_the_accepted_ones(scara, scara_motors):
    nominal = lcp_control.NominalModel(scara, scara_motors)
    law = law_registry.resolve_law(LAW)
    with pytest.raises(ParameterError, match=r"law 'custom_laws:scaled_gain' \(import path\) "
                                             r"does not accept the parameters \['k'\]; it "
                                             r"accepts \['gain'\]"):
        law.build(nominal, 20.0, k=2.0)
    assert law.build(nominal, 20.0, gain=2.0).describe()["kp"] == (40.0 * np.eye(3)).tolist()


@pytest.mark.parametrize("parameters", [{"1x": 1}, {"k": object()}, [("k", 1)]])
def test_malformed_law_parameters_are_refused_by_the_experiment(parameters):
    with pytest.raises(ParameterError, match=r"law\.parameters"):
        BRIEF.replace({"law.parameters": parameters})


# --- scenario names -------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("name", "parts"),
    [(LAW, ("exact", LAW)), (f"uncertain-{LAW}", ("uncertain", LAW)),
     (f"motor-{LAW}", ("motor", LAW)), (f"exact-{LAW}", ("exact", LAW)),
     ("scaled-gain", ("exact", "scaled-gain")),
     ("uncertain-scaled-gain", ("uncertain", "scaled-gain"))],
)
def test_scenario_names_of_a_registered_law(fake_distribution, name, parts):
    assert check_scenario(name) == name and scenario_parts(name) == parts
    if not name.startswith("exact-"):
        assert scenario_name(*parts) == name


def test_built_in_scenarios_keep_their_names_and_no_second_one():
    assert [scenario_name(*scenario_parts(s)) for s in ALL_SCENARIOS] == list(ALL_SCENARIOS)
    for alias in ("exact-legendre", "uncertain-legendre", "exact-no-robust", "exact"):
        with pytest.raises(lcp_control.LcpError, match=f"Scenario '{alias}' does not exist"):
            check_scenario(alias)


def test_an_unknown_scenario_lists_the_scenarios_and_the_registered_laws(fake_distribution):
    with pytest.raises(lcp_control.LcpError, match=r"Scenario 'uncertain-scaled-gian' does not "
                                                   r"exist .*'scaled-gain'"):
        check_scenario("uncertain-scaled-gian")


# --- physics: the disguised law is the built-in one -----------------------------------------------
def test_unit_gain_is_the_built_in_law_bit_for_bit_and_gain_two_is_not(scara):
    experiment = Experiment().replace({"sim.duration": 1.0})
    built_in = build_run(experiment.with_scenario("no-robust"), robot=scara).simulate()
    same = build_run(experiment.with_scenario(LAW), robot=scara).simulate()
    assert same.metrics()["C_f_mm"] == built_in.metrics()["C_f_mm"]
    assert np.array_equal(same.voltage, built_in.voltage) and np.array_equal(same.x, built_in.x)
    gain_two = experiment.replace({"law.gain": 2.0})
    doubled = build_run(gain_two.with_scenario(LAW), robot=scara).simulate()
    assert doubled.metrics()["C_f_mm"] < 0.7 * built_in.metrics()["C_f_mm"]  # K_p doubled
    subclass = build_run(gain_two.with_scenario("custom_laws:ScaledController"),
                         robot=scara).simulate()
    assert subclass.metrics()["C_f_mm"] == doubled.metrics()["C_f_mm"]


def test_the_uncertain_model_reaches_a_registered_law(scara):
    experiment = Experiment().replace({"sim.duration": 1.0})
    mine = build_run(experiment.with_scenario(f"uncertain-{LAW}"), robot=scara).simulate()
    built_in = build_run(experiment.with_scenario("uncertain-no-robust"), robot=scara).simulate()
    assert mine.metrics()["C_f_mm"] == built_in.metrics()["C_f_mm"]


# --- lcp-bench ------------------------------------------------------------------------------------
def test_bench_law_adds_its_two_scenarios_with_name_and_parameters(tmp_path, capsys):
    code, out, err = run_cli(capsys, *SHORT, "--scenarios", "no-robust", "--law", LAW,
                             "--set", "law.gain=2.0", "--out", tmp_path)
    assert code == 0, err
    rows = {r["scenario"]: r for r in rows_of(tmp_path)}
    assert list(rows) == ["no-robust", LAW, f"uncertain-{LAW}"]
    mine = rows[LAW]
    assert mine["controller"] == f"{LAW}(gain=2.0)" and mine["feedback"] == ["x", "q"]
    law = mine["controller_parameters"]["law"]
    assert (law["name"], law["origin"], law["parameters"]) == (LAW, "import path", {"gain": 2.0})
    assert law["source_sha256"] and mine["controller_parameters"]["kp"][0][0] == 40.0
    assert mine["C_f_mm"] != rows["no-robust"]["C_f_mm"]
    assert f"{LAW}(gain=2.0)" in out and f"uncertain-{LAW}(gain=2.0)" in out
    assert not missing_units(json.loads((tmp_path / "results.json").read_text()))
    csv_text = (tmp_path / "results.csv").read_text()
    assert f"{LAW}(gain=2.0)" in csv_text
    assert sorted(p.name for p in (tmp_path / "runs").glob("*.json")) == [
        "custom_laws%3Ascaled_gain[gain=2.0].json", "no-robust.json",
        "uncertain-custom_laws%3Ascaled_gain[gain=2.0].json"]


def test_bench_scenarios_take_a_law_by_name_directly(tmp_path, capsys, fake_distribution):
    code, _, err = run_cli(capsys, *SHORT, "--scenarios", "motor-scaled-gain", "no-robust",
                           "--out", tmp_path)
    assert code == 0, err
    rows = rows_of(tmp_path)
    assert [r["scenario"] for r in rows] == ["motor-scaled-gain", "no-robust"]
    assert rows[0]["controller_parameters"]["law"]["origin"].endswith("'fake-laws'")


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--law", "no_such_laws_xyz:law"], "law 'no_such_laws_xyz:law': no module named"),
        (["--law", "custom_laws:returns_voltage"], "returned a float: expected a factory"),
        (["--law", "custom_laws:NOT_CALLABLE"], "is a float, not a factory"),
        (["--law", "fixd-bound"], "Scenario 'fixd-bound' does not exist"),
        (["--law", LAW, "--set", "law.gian=2"], "no law of the study accepts ['gian']"),
        (["--set", "law.gain=2"], "no law of the study accepts ['gain']"),
        (["--law", LAW, "--sweep", "law.gian=1,2"],
         "--sweep law.NAME: no law of the study accepts ['gian']"),
        (["--law", LAW, "--sweep", "law.1=1,2"], "expected law.NAME"),
        (["--set", "law.gain"], "--set 'law.gain': expected FIELD=VALUE"),
        (["--set", "law.gain=1", "--set", "law.gain=2"], "--set law.gain: given twice"),
    ],
)
def test_bench_exits_2_with_one_line(tmp_path, capsys, args, message):
    code, out, err = run_cli(capsys, *SHORT, "--scenarios", "nominal", *args,
                             "--out", tmp_path / "out")
    assert code == 2 and out == ""
    assert err.startswith("lcp-bench: error:") and message in err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_law_parameter_values_are_toml_or_text():
    assert bench.parse_changes(["law.a=2", "law.b=2.0", "law.c=true", "law.d=[1, 2]",
                                "law.e=sat"]) == {
        "law.a": 2, "law.b": 2.0, "law.c": True, "law.d": [1, 2], "law.e": "sat"}


@pytest.mark.slow
def test_bench_script_imports_a_law_from_the_current_folder(tmp_path):
    """``python -m lcp_control.cli.bench`` in a folder holding the law's module, in a fresh
    interpreter: one line and status 2 for a bad law, a row for a good one."""
    (tmp_path / "my_laws.py").write_text((HERE / "custom_laws.py").read_text())
    command = [sys.executable, "-m", "lcp_control.cli.bench", *SHORT, "--scenarios", "no-robust",
               "--out", "out"]
    done = subprocess.run([*command, "--law", "my_laws:missing"], cwd=tmp_path,
                          capture_output=True, text=True)
    assert done.returncode == 2 and done.stderr.count("\n") == 1
    assert done.stderr.startswith("lcp-bench: error: law 'my_laws:missing': module 'my_laws' "
                                  "has no 'missing'.")
    done = subprocess.run([*command, "--law", "my_laws:scaled_gain"], cwd=tmp_path,
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    rows = json.loads((tmp_path / "out" / "results.json").read_text())["rows"]
    assert rows[0]["C_f_mm"] == rows[1]["C_f_mm"]  # gain 1: the built-in law


# --- processes, Dask, Monte-Carlo, sweeps, resume -------------------------------------------------
@pytest.fixture(scope="module")
def serial(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("serial")
    assert bench.main([*SHORT, "--scenarios", "nominal", "--law", LAW, "--set",
                       "law.gain=2.0", "--out", str(out)]) == 0
    return out


@pytest.mark.slow
def test_jobs_2_equals_jobs_1(serial, tmp_path, capsys):
    """The law travels to the worker processes as its name and is resolved there again."""
    code, _, err = run_cli(capsys, *SHORT, "--scenarios", "nominal", "--law", LAW,
                           "--set", "law.gain=2.0", "--jobs", "2", "--out", tmp_path)
    assert code == 0, err
    assert rows_of(tmp_path) == rows_of(serial)


@pytest.mark.dask
@pytest.mark.slow
def test_dask_equals_serial(serial, tmp_path, capsys, dask_scheduler):
    code, _, err = run_cli(capsys, *SHORT, "--scenarios", "nominal", "--law", LAW,
                           "--set", "law.gain=2.0", "--scheduler", dask_scheduler,
                           "--out", tmp_path)
    assert code == 0, err
    assert rows_of(tmp_path) == rows_of(serial)


@pytest.mark.slow
def test_an_entry_point_law_in_worker_processes(tmp_path, capsys, fake_distribution):
    base = [*SHORT, "--scenarios", "no-robust", "--law", fake_distribution]
    assert run_cli(capsys, *base, "--out", tmp_path / "one")[0] == 0
    code, _, err = run_cli(capsys, *base, "--jobs", "2", "--out", tmp_path / "two")
    assert code == 0, err
    rows = rows_of(tmp_path / "two")
    assert rows == rows_of(tmp_path / "one")
    assert rows[0]["C_f_mm"] == rows[1]["C_f_mm"]  # scaled-gain at gain 1 is no-robust


def test_monte_carlo_runs_a_registered_law_on_every_plant(tmp_path, capsys):
    code, out, err = run_cli(capsys, *SHORT, "--scenarios", "no-robust", "--law", LAW,
                             "--set", "law.gain=1.0", "--monte-carlo", "3", "--vary",
                             "mass=30%", "--jobs", "2", "--out", tmp_path)
    assert code == 0, err
    rows = rows_of(tmp_path)
    by_scenario = {s: [r["C_f_mm"] for r in rows if r["scenario"] == s]
                   for s in ("no-robust", LAW, f"uncertain-{LAW}")}
    assert by_scenario["no-robust"] == by_scenario[LAW]  # gain 1, the same drawn plants
    assert len(set(by_scenario[LAW])) == 3 and len(by_scenario[f"uncertain-{LAW}"]) == 3
    assert {r["controller"] for r in rows if r["scenario"] == LAW} == {f"{LAW}(gain=1.0)"}
    assert f"uncertain-{LAW}" in out


def test_sweep_of_a_law_parameter_gives_a_row_per_value(tmp_path, capsys):
    code, out, err = run_cli(capsys, *SHORT, "--scenarios", "no-robust", "--law", LAW,
                             "--sweep", "law.gain=1,2", "--out", tmp_path)
    assert code == 0, err
    rows = [r for r in rows_of(tmp_path) if r["scenario"] == LAW]
    assert [(r["law.gain"], r["controller_parameters"]["law"]["parameters"]) for r in rows] == [
        (1.0, {"gain": 1.0}), (2.0, {"gain": 2.0})]
    assert rows[0]["C_f_mm"] != rows[1]["C_f_mm"]
    built_in = [r for r in rows_of(tmp_path) if r["scenario"] == "no-robust"]
    assert built_in[0]["C_f_mm"] == built_in[1]["C_f_mm"] == rows[0]["C_f_mm"]
    # the law uses no basis (u_r = 0 with K_p scaled), so its terms cell is "—"
    assert re.search(r"^\s+2\s+—\s+custom_laws:scaled_gain\(gain=2\.0\)", out, re.M)
    assert "best: custom_laws:scaled_gain (no basis), C_f = " in out
    assert "law.gain" in (tmp_path / "results.csv").read_text().splitlines()[0]
    assert not missing_units(json.loads((tmp_path / "results.json").read_text()))
    # the built-in law ignores law.gain: it ran once, shared by both points
    assert json.loads((tmp_path / "results.json").read_text())["runs_simulated"] == 5


def test_resume_skips_a_finished_law_and_a_new_parameter_redoes_it_only(tmp_path, capsys):
    base = [*SHORT, "--scenarios", "no-robust", "--law", LAW, "--out", tmp_path]
    assert run_cli(capsys, *base, "--set", "law.gain=2.0")[0] == 0
    first = rows_of(tmp_path)
    code, out, _ = run_cli(capsys, *base, "--set", "law.gain=2.0")
    assert code == 0 and "0 runs simulated, 3 reused" in out
    assert rows_of(tmp_path) == first
    code, out, _ = run_cli(capsys, *base, "--set", "law.gain=3.0")
    assert code == 0 and "2 runs simulated, 1 reused" in out
    again = {r["scenario"]: r for r in rows_of(tmp_path)}
    assert again["no-robust"] == first[0]
    assert again[LAW]["controller_parameters"]["law"]["parameters"] == {"gain": 3.0}
    assert again[LAW]["C_f_mm"] != first[1]["C_f_mm"]


def test_a_changed_law_module_redoes_that_law_s_runs_only(tmp_path, capsys, monkeypatch):
    """Each run file of a registered law holds its module's SHA-256: once the law's code
    changes, its runs are simulated again and the built-in law's run is reused."""
    module = tmp_path / "edited_laws.py"
    module.write_text("from lcp_control.control import TaskSpaceLaw\n\n\n"
                      "def law(nominal, kp, gain=1.0):\n"
                      "    return TaskSpaceLaw(nominal, kp * gain)\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    out = tmp_path / "out"
    base = [*SHORT, "--scenarios", "no-robust", "edited_laws:law", "--out", out]
    assert run_cli(capsys, *base)[0] == 0
    stored = json.loads((out / "runs" / "edited_laws%3Alaw.json").read_text())
    sha = stored["controller_parameters"]["law"]["source_sha256"]
    code, out_text, _ = run_cli(capsys, *base)
    assert code == 0 and "0 runs simulated, 2 reused" in out_text
    module.write_text(module.read_text() + "# the law's code changed\n")
    code, out_text, _ = run_cli(capsys, *base)
    assert code == 0 and "1 runs simulated, 1 reused" in out_text
    again = json.loads((out / "runs" / "edited_laws%3Alaw.json").read_text())
    assert again["controller_parameters"]["law"]["source_sha256"] != sha


def test_plan_of_a_study_checks_the_shared_law_parameters(scara):
    plan = plan_study(Experiment().replace({"sim.duration": 0.3, "law.gain": 2.0}), [11],
                      ["nominal", LAW, "custom_laws:ScaledController"], robot=scara)
    given = {spec.scenario: spec.experiment.law.parameters for spec in plan.runs}
    assert given == {"nominal": {"terms": 11}, LAW: {"gain": 2.0},
                     "custom_laws:ScaledController": {"gain": 2.0}}
