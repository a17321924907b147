"""A law's state has a name and a unit (:class:`lcp_control.sim.result.LawState`): its result
records the state under that name and reports its largest magnitude with that unit; the
Legendre law keeps ``coefficients`` and ``max_abs_coefficient_V``."""

from __future__ import annotations

import numpy as np
import pytest
from unit_keys import missing_units  # tests/unit_keys.py

import lcp_control as lc
from lcp_control.control import LawState
from lcp_control.experiment import scenarios
from lcp_control.study import plan_study, run_study


class SlidingIntegral(lc.OneRunLaw):
    """u_r = 0 of eq. (9) in volts, plus the integral of the task error's rate, ∫Ẋ_d dt
    [m/s·s], as a state in m/s only to have a unit to name: ṡ = Ẋ_d (so s(t) = X_d(t) − X_d(0)
    exactly, whatever the run)."""

    feedback = ("x", "q")
    provided = ("rate_command",)
    state = LawState("integral", "m_per_s")

    @property
    def state_size(self) -> int:
        return 3

    def voltage(self, inputs, state):
        volts = self.nominal.k_r * inputs.rate_command
        return lc.LawOutput(volts, state_rate=np.asarray(inputs.xd_dot, dtype=float))


class Unnamed(SlidingIntegral):
    state = LawState()


@pytest.fixture(scope="module")
def run(short_experiment):
    return scenarios.build_run(short_experiment)


def _simulate(run, law):
    return lc.Simulator(run.plant, law, run.trajectory).simulate(0.2, 2e-3, run.q0)


def test_a_declared_state_is_recorded_and_reported_under_its_name_and_unit(run):
    result = _simulate(run, SlidingIntegral(run.controller.nominal, 20.0))
    # ṡ = Ẋ_d, integrated by RK4: s(t) = X_d(t) − X_d(0) on the controlled axes
    drift = result.xd[:, run.robot.task_index] - result.xd[0, run.robot.task_index]
    np.testing.assert_allclose(result.integral, drift, atol=1e-9)
    assert result.integral is result.law_state
    metrics = result.metrics()
    assert metrics["max_abs_integral_m_per_s"] == np.max(np.abs(result.law_state))
    assert not any("coefficient" in key for key in metrics)
    with pytest.raises(AttributeError, match=r"this run's law state is 'integral'"):
        result.coefficients  # noqa: B018


def test_the_default_state_is_unitless_and_the_legendre_law_keeps_its_keys(run):
    result = _simulate(run, Unnamed(run.controller.nominal, 20.0))
    assert result.state is result.law_state
    assert result.metrics()["max_abs_state_1"] == np.max(np.abs(result.law_state))
    legendre = run.simulate()
    assert legendre.coefficients is legendre.law_state and legendre.coefficients.shape[1] == 11
    assert legendre.metrics()["max_abs_coefficient_V"] == np.max(np.abs(legendre.law_state))


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"name": "integral", "unit": "m/s"}, r"LawState unit='m/s': expected a result-key unit"),
    ({"name": "two words"}, r"LawState name='two words': expected a Python identifier"),
])
def test_a_bad_state_name_or_unit_is_refused(kwargs, message):
    with pytest.raises(lc.ParameterError, match=message):
        LawState(**kwargs)


def test_a_state_name_the_result_already_uses_is_refused_when_the_run_is_built(run):
    """``q`` is the result's joint array: the law's state may not take its name (the check is
    the result's, made before the first step)."""

    class ClashingName(SlidingIntegral):
        state = LawState("q", "m_per_s")

    with pytest.raises(lc.ParameterError,
                       match=r"LawState name='q' is already an attribute of SimulationResult"):
        _simulate(run, ClashingName(run.controller.nominal, 20.0))


def test_a_law_that_is_not_a_law_state_is_refused():
    with pytest.raises(lc.ParameterError, match=r"Bad.state is a tuple: expected a LawState"):
        class Bad(lc.OneRunLaw):  # noqa: F841
            state = ("integral", "m_per_s")

            def voltage(self, inputs, state):
                return np.zeros(3)


def test_a_study_row_names_the_state_with_its_unit(short_experiment, tmp_path):
    """The computed-torque baseline's ζ [A·s] and the Legendre law's P̂ [V] in results.json,
    every key with its unit."""
    import json

    plan = plan_study(short_experiment, [11],
                      ["nominal", "computed-torque"])
    run_study(plan, tmp_path)
    document = json.loads((tmp_path / "results.json").read_text())
    rows = {row["scenario"]: row for row in document["rows"]}
    assert "max_abs_coefficient_V" in rows["nominal"]
    assert "max_abs_current_integral_A_s" in rows["computed-torque"]
    assert "max_abs_coefficient_V" not in rows["computed-torque"]
    assert not missing_units(document)
