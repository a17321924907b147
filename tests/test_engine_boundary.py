"""What crosses between Python and the compiled engine: shapes checked with both shapes named,
every failing run of a batch reported with its name, Python laws and shared plants on threads
with the other runs, and the codes the extension exports."""

from __future__ import annotations

import numpy as np
import pytest

import lcp_control as lc
from lcp_control import _engine
from lcp_control.experiment import scenarios
from lcp_control.sim.engine import ClosedLoop, simulate_loops, simulate_one


@pytest.fixture(scope="module")
def runs(scara, short_experiment):
    return {name: scenarios.build_run(short_experiment.with_scenario(name), robot=scara)
            for name in ("nominal", "no-robust", "conventional", "uncertain")}


def _law_spec(run) -> dict:
    controller = run.controller
    controller.prepare(np.linspace(0.0, 0.2, 201))
    return controller._spec(run.plant)


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("kp", np.eye(2), r"law\['kp'\] has shape \(2, 2\), expected \(3, 3\)"),
        ("k_r_hat", np.ones(4), r"law\['k_r_hat'\] has shape \(4,\), expected \(3,\)"),
        ("xi", np.ones((5, 4)), r"law\['xi'\] has shape \(5, 4\), expected \(any, 11\)"),
        ("leakage", 7, r"leakage code 7, expected one of lcp_control._engine.LEAKAGES"),
        ("rows", [0, 5], r"law\['rows'\] holds 5"),
        ("kind", 9, r"law\['kind'\] = 9"),
    ],
)
def test_a_malformed_law_is_a_parameter_error_naming_field_and_shapes(runs, field, value,
                                                                        message):
    spec = _law_spec(runs["nominal"])
    spec[field] = value
    with pytest.raises(lc.ParameterError, match=message):
        _engine.CompiledLaw(spec)


def test_a_malformed_model_names_the_array_and_both_shapes(runs):
    spec = dict(runs["nominal"].plant.spec)
    spec["placements"] = np.zeros((3, 4, 3))
    with pytest.raises(lc.ParameterError, match=r"plant\['body'\]\['placements'\] has shape "
                                                r"\(3, 4, 3\), expected \(3, 4, 4\)"):
        _engine.Plant({"body": spec, "k_r": np.ones(3), "damping": np.ones(3),
                       "resistance": np.ones(3), "inductance": np.ones(3), "v_max": np.ones(3)})
    missing = {k: v for k, v in runs["nominal"].plant.spec.items() if k != "gravity"}
    with pytest.raises(lc.ParameterError, match=r"has no field 'gravity'"):
        _engine.CompiledLaw({**_law_spec(runs["nominal"]), "nominal": missing})


def test_a_python_law_evaluated_alone_calls_the_python_voltage(runs):
    """CompiledLaw.evaluate on the adapter of a Python law returns that law's voltages (it used
    to read a nominal model the adapter does not have)."""

    class Fixed(lc.OneRunLaw):
        feedback = ("x", "q")

        def voltage(self, inputs, state):
            return np.array([1.0, -2.0, 0.5]) * inputs.t + inputs.q

    law = Fixed().compiled(runs["nominal"].plant)
    q = np.array([0.1, 0.2, 0.3])
    volts, rate, bound, robust, near = law.evaluate(
        0, 2.0, np.zeros(3), np.zeros(3), np.zeros(3), q, None, None, None, None, np.zeros(0))
    np.testing.assert_array_equal(volts, np.array([2.1, -3.8, 1.3]))
    assert np.isnan(bound) and np.isnan(robust) and not near and rate.size == 0


def test_a_python_law_returning_the_wrong_sizes_is_named(runs):
    class Short(lc.OneRunLaw):
        label = "short law"

        def voltage(self, inputs, state):
            return np.zeros(2)

    run = runs["nominal"]
    with pytest.raises(lc.LawOutputError, match=r"^short law: voltage at t = 0 s has shape "
                                                r"\(2,\), expected \(3,\)"):
        simulate_one(ClosedLoop(run.plant, Short(), run.trajectory, run.q0), 0.01, 1e-3)


def test_every_failing_run_of_a_batch_is_named_and_the_others_finish(runs):
    """Two runs whose law raises (at different times, on two threads, over two chunks): the
    batch raises RunsFailedError naming both runs, with the first's exception as its cause;
    the compiled run between them ran to its end, sample for sample as alone."""

    class Breaks(lc.OneRunLaw):
        def __init__(self, when: float) -> None:
            super().__init__()
            self.when = when

        def voltage(self, inputs, state):
            if inputs.t >= self.when:
                raise lc.FeedbackError(f"broken at {self.when}")
            return np.zeros(3)

    run = runs["nominal"]
    loops = [ClosedLoop(run.plant, Breaks(0.05), run.trajectory, run.q0, name="first"),
             ClosedLoop(run.plant, run.controller, run.trajectory, run.q0, name="fine"),
             ClosedLoop(run.plant, Breaks(0.1), run.trajectory, run.q0, name="second")]
    with pytest.raises(lc.RunsFailedError) as info:
        simulate_loops(loops, 0.2, 1e-3, threads=2, chunk_steps=64)
    error = info.value
    assert str(error) == ("2 of 3 runs failed (every other run finished): run 0 ('first'): "
                          "FeedbackError: broken at 0.05; run 2 ('second'): FeedbackError: "
                          "broken at 0.1")
    assert isinstance(error.__cause__, lc.FeedbackError)
    assert error.__cause__.__notes__ == ["in run 0 ('first') of a batch of 3"]
    assert sorted(error.errors) == [0, 2] and error.results[0] is error.results[2] is None
    [alone] = simulate_loops([loops[1]], 0.2, 1e-3)
    assert error.results[1].t[-1] == pytest.approx(0.2)
    np.testing.assert_array_equal(error.results[1].q, alone.q)


def test_a_single_failing_run_raises_its_law_s_own_exception(runs):
    """simulate_one (the Simulator's way in) raises the law's own exception; simulate_loops
    of one run the RunsFailedError that carries it."""

    class Breaks(lc.OneRunLaw):
        def voltage(self, inputs, state):
            raise lc.FeedbackError("broken")

    run = runs["nominal"]
    loop = ClosedLoop(run.plant, Breaks(), run.trajectory, run.q0, name="one")
    with pytest.raises(lc.FeedbackError, match="broken") as info:
        simulate_one(loop, 0.2, 1e-3)
    assert info.value.__notes__ == ["in run 0 ('one') of a batch of 1"]
    with pytest.raises(lc.RunsFailedError, match=r"^1 of 1 runs failed .*: run 0 \('one'\): "
                                                 r"FeedbackError: broken$") as info:
        simulate_loops([loop], 0.2, 1e-3)
    assert info.value.results == [None]


def test_python_laws_and_a_shared_plant_on_two_threads_change_no_number(runs):
    """A batch mixing a Python law, compiled laws and one plant object shared by every run,
    on two threads, gives each run exactly as alone (each run has its own workspaces)."""

    class Proportional(lc.OneRunLaw):
        feedback = ("x", "q")

        def voltage(self, inputs, state):
            return 50.0 * (inputs.xd - inputs.x)

    shared = runs["nominal"].plant
    loops = [ClosedLoop(shared, Proportional(), runs["nominal"].trajectory, runs["nominal"].q0)]
    loops += [ClosedLoop(shared, runs[name].controller, runs[name].trajectory, runs[name].q0)
              for name in ("nominal", "conventional", "no-robust", "uncertain")]
    together = simulate_loops(loops, 0.2, 1e-3, threads=2)
    for loop, result in zip(loops, together, strict=True):
        [alone] = simulate_loops([loop], 0.2, 1e-3)
        np.testing.assert_array_equal(result.q, alone.q)
        np.testing.assert_array_equal(result.voltage_command, alone.voltage_command)


def test_a_delay_as_long_as_the_run_is_refused_by_name(scara, short_experiment):
    with pytest.raises(lc.ParameterError, match=r"sampling\.delay=20 samples \(0\.2 s at 100 Hz\) "
                                                r"is as long as the run"):
        scenarios.build_run(
            short_experiment.replace({"sampling.rate": 100, "sampling.delay": 20}), robot=scara)
    run = scenarios.build_run(
        short_experiment.replace({"sampling.rate": 100, "sampling.delay": 19}), robot=scara)
    run.sampling = lc.Sampling(100, 20)  # past the experiment's check, the engine refuses it
    with pytest.raises(lc.ParameterError, match=r"delay'\] = 20 samples is as long as the run"):
        run.simulate()


@pytest.mark.parametrize("changes", [{"sim.duration": 1e5},
                                     {"sim.duration": 10.0, "sim.dt": 1e-7}])
def test_a_run_too_long_for_memory_is_refused_before_it_starts(scara, short_experiment,
                                                                 changes):
    """A day of operation at 2 ms (5·10⁷ steps) or 10 s at 0.1 µs: a ParameterError with the
    estimate in GiB and what to do, not NumPy's allocation error."""
    run = scenarios.build_run(short_experiment.replace(changes), robot=scara)
    with pytest.raises(lc.ParameterError, match=r"would take about \d+(\.\d+)? GiB of samples "
                                                r"and tables, more than the budget of 4 GiB"):
        run.simulate()


def test_the_memory_estimate_covers_what_a_run_records(runs, short_experiment):
    """The estimate is at least the bytes of the arrays a result holds plus the engine's
    buffers of one chunk (the same again), and within 4× of what the result holds."""
    from lcp_control.sim.engine import memory_estimate

    for name in ("nominal", "conventional"):
        run = runs[name]
        result = run.simulate()
        held = sum(np.asarray(getattr(result, k)).nbytes for k in (
            "t", "q", "q_dot", "current", "voltage_command", "law_state", "bound",
            "robust_voltage", "near_singular", "x", "xd", "xd_dot"))
        sim = short_experiment.sim
        estimate = memory_estimate(run.loop(), int(round(sim.duration / sim.dt)))
        assert 2 * held <= estimate <= 4 * held


def test_the_tables_the_extension_exports_are_the_ones_python_uses():
    """Python's names for the codes come from the extension, and each name maps to one code."""
    from lcp_control.control.legendre import LEAKAGES
    from lcp_control.model.model_spec import JOINT_CODES
    from lcp_control.sim.sensing import ESTIMATORS

    assert LEAKAGES == _engine.LEAKAGES and ESTIMATORS == _engine.ESTIMATORS
    assert JOINT_CODES == _engine.JOINT_CODES
    assert set(_engine.SIGNALS) == set(lc.control.FEEDBACK_SIGNALS)
    for table in (_engine.SIGNALS, _engine.JOINT_CODES, _engine.LAW_KINDS, _engine.LEAKAGES,
                  _engine.ESTIMATORS, _engine.NON_FINITE):
        assert len(set(table.values())) == len(table)
    assert sorted(_engine.SIGNALS.values()) == [1, 2, 4, 8, 16, 32]
