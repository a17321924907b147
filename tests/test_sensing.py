"""Measurement chains, rate estimators, digital control, disturbances and the payload change.

Each test checks the recorded signals against a computation that does not go through the
engine's sensing code: the recorded true state, closed forms (Tustin's and the continuous
frequency response, χ² bounds, a quantisation grid), a second integrator (SciPy's ``lsim``), a
second evaluation of the compiled law (its ``voltage(inputs, state)``) and Pinocchio's own
model.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pinocchio as pin
import pytest
from custom_laws import OpenLoopVoltage  # tests/custom_laws.py
from scipy import signal, stats

import lcp_control as lc
from lcp_control import _engine
from lcp_control.experiment import scenarios
from lcp_control.sim.sensing import ESTIMATORS

SHORT = {"sim.duration": 1.0, "sim.dt": 5e-4}


def _experiment(scenario: str, changes: dict | None) -> lc.Experiment:
    """The paper's experiment, shortened, with the dotted ``changes``, on ``scenario``."""
    return lc.Experiment().replace({**SHORT, **(changes or {})}).with_scenario(scenario)


def _run(scenario: str = "conventional", changes: dict | None = None
         ) -> tuple[scenarios.Run, lc.SimulationResult]:
    run = scenarios.build_run(_experiment(scenario, changes), check_path=False)
    return run, run.simulate()


def _every(result: lc.SimulationResult) -> int:
    return int(round((result.t_sample[1] - result.t_sample[0]) / result.dt))


# --- today's numbers -------------------------------------------------------------------------
@pytest.mark.parametrize("scenario", ["nominal", "conventional"])
def test_exact_sensors_through_the_chains_give_todays_run(scenario):
    """Exact chains on every signal and the ideal estimator, passed to the engine explicitly
    (so its sensing path runs and records), give the run without sensing, sample for sample."""
    run, plain = _run(scenario)
    sensing = lc.Sensing(**{name: lc.SensorModel(range=1e9) for name in ("x", "q", "i")})
    assert not sensing.ideal  # a finite range is a chain, so the engine takes the sensing path
    loop = run.loop()
    loop.sensing = sensing
    [chained] = lc.sim.engine.simulate_loops([loop], SHORT["sim.duration"], SHORT["sim.dt"])
    assert chained.measured is not None
    for name in ("q", "voltage_command", "law_state", "current"):
        np.testing.assert_array_equal(getattr(chained, name), getattr(plain, name))
    assert chained.metrics()["C_f_mm"] == pytest.approx(plain.metrics()["C_f_mm"], rel=1e-9)


# --- the measurement chain -------------------------------------------------------------------
def test_recorded_noise_has_its_sigma_and_no_bias():
    sigma_i, sigma_x = 0.05, 2e-5
    _, result = _run(changes={"sampling.rate": 1000, "sensing.i.noise": sigma_i,
                              "sensing.x.noise": sigma_x})
    every = _every(result)
    for name, truth, sigma in (("i", result.current[::every], sigma_i),
                               ("x", result.x[::every][:, result.task_axes], sigma_x)):
        noise = (result.measured[name] - truth).ravel()
        n = noise.size
        s = noise.std(ddof=1)
        low = sigma * math.sqrt(stats.chi2.ppf(0.0005, n - 1) / (n - 1))
        high = sigma * math.sqrt(stats.chi2.ppf(0.9995, n - 1) / (n - 1))
        assert low < s < high, (name, s, low, high)
        assert abs(noise.mean()) < 4 * sigma / math.sqrt(n)


def test_bias_is_added_exactly():
    _, result = _run(changes={"sampling.rate": 1000, "sensing.i.bias": 0.3,
                              "sensing.q.bias": -0.01})
    every = _every(result)
    np.testing.assert_allclose(result.measured["i"] - result.current[::every], 0.3,
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(result.measured["q"] - result.q[::every], -0.01,
                               rtol=0, atol=1e-12)


def test_encoder_quantisation_step_is_exact(scara):
    counts = 1000
    _, result = _run(changes={"sampling.rate": 1000, "sensing.q.counts": counts})
    # per revolution on the revolute joints, per metre on the SCARA's prismatic z joint
    step = np.where(scara.prismatic, 1.0 / counts, 2 * math.pi / counts)
    assert scara.prismatic.tolist() == [False, False, True]
    measured, truth = result.measured["q"], result.q[::_every(result)]
    ticks = measured / step
    np.testing.assert_allclose(ticks, np.round(ticks), rtol=0, atol=1e-9)
    assert np.all(np.abs(measured - truth) <= step / 2 + 1e-12)
    assert np.unique(np.round(ticks[:, 0])).size > 5  # the joint moved over several counts


def test_adc_quantises_and_clips():
    bits, full_scale = 8, 0.05  # a small range, so the run's currents clip
    _, result = _run(changes={"sampling.rate": 1000, "sensing.i.bits": bits,
                              "sensing.i.range": full_scale})
    step = 2 * full_scale / 2**bits
    measured, truth = result.measured["i"], result.current[::_every(result)]
    np.testing.assert_allclose(measured / step, np.round(measured / step), rtol=0, atol=1e-9)
    inside = np.abs(truth) < full_scale - step
    assert np.all(np.abs(measured - truth)[inside] <= step / 2 + 1e-12)
    assert np.any(np.abs(truth) > full_scale)  # the test exercises the clipping
    assert np.max(np.abs(measured)) <= full_scale + 1e-12


def test_sensor_bandwidth_is_a_first_order_lag():
    """The measured current is the first-order response of the true one: compare with SciPy's
    own simulation of 1/(s/ω_c + 1) driven by the recorded true current."""
    bandwidth = 200.0
    _, result = _run(changes={"sampling.rate": 2000, "sensing.i.bandwidth": bandwidth})
    omega = 2 * math.pi * bandwidth
    system = signal.lti([omega], [1.0, omega])
    for j in range(3):
        _, response, _ = signal.lsim(system, result.current[:, j], result.t,
                                     X0=[result.current[0, j] / omega])
        expected = response[::_every(result)]
        scale = np.max(np.abs(result.current[:, j]))
        np.testing.assert_allclose(result.measured["i"][:, j], expected, rtol=0,
                                   atol=2e-3 * scale)


# --- rate estimators -------------------------------------------------------------------------
@pytest.mark.parametrize("period", [1e-4, 1e-3])
def test_dirty_derivative_gain_and_phase(period):
    """Steady-state response to sin(ωt) of the sampled dirty derivative: exactly Tustin's
    H((2/T)(z−1)/(z+1)), and ω/√(1+(ωτ)²) with phase π/2 − atan(ωτ) up to frequency warping."""
    tau, omega = 2e-3, 2 * math.pi * 20.0
    k = np.arange(int(round(2.0 / period)))
    u = np.sin(omega * period * k)[:, None]
    d = _engine.differentiate(ESTIMATORS["dirty"], tau, period, u)[:, 0]
    tail = slice(k.size // 2, None)  # after the transient (e^{-t/τ}, τ = 2 ms)
    basis = np.column_stack([np.sin(omega * period * k), np.cos(omega * period * k)])[tail]
    (a, b), *_ = np.linalg.lstsq(basis, d[tail], rcond=None)
    gain, phase = math.hypot(a, b), math.atan2(b, a)
    z = np.exp(1j * omega * period)
    s = (2 / period) * (z - 1) / (z + 1)
    tustin = s / (tau * s + 1)
    assert gain == pytest.approx(abs(tustin), rel=1e-9)
    assert phase == pytest.approx(np.angle(tustin), abs=1e-9)
    warp = (omega * period) ** 2  # relative size of Tustin's frequency warping
    assert gain == pytest.approx(omega / math.sqrt(1 + (omega * tau) ** 2), rel=warp)
    assert phase == pytest.approx(math.pi / 2 - math.atan(omega * tau), abs=warp)


def test_finite_difference_is_the_sampled_difference():
    period = 1e-3
    u = np.random.default_rng(3).standard_normal((50, 2))
    d = _engine.differentiate(ESTIMATORS["difference"], 1.0, period, u)
    np.testing.assert_array_equal(d[0], 0.0)
    np.testing.assert_allclose(d[1:], np.diff(u, axis=0) / period, rtol=1e-15, atol=0)


def test_continuous_dirty_derivative_in_the_loop():
    """Continuous-time law, estimator 'dirty': the İ_a the conventional law saw is SciPy's
    response of s/(τs + 1) to the recorded (exact) current, from rest."""
    tau = 2e-3
    _, result = _run(changes={"sensing.estimator": "dirty", "sensing.tau": tau,
                              "sim.dt": 1e-4})
    system = signal.lti([1.0, 0.0], [tau, 1.0])
    for j in range(3):
        _, response, _ = signal.lsim(system, result.current[:, j] - result.current[0, j],
                                     result.t)
        scale = np.max(np.abs(response))
        np.testing.assert_allclose(result.measured["di"][:, j], response, rtol=0,
                                   atol=5e-3 * scale)


def test_sampled_dirty_derivative_in_the_loop():
    """Digital control: the İ_a and Ẋ the law saw are the Tustin dirty derivative of the
    measured I_a and X it saw, sample by sample."""
    tau, rate = 3e-3, 1000.0
    _, result = _run(changes={"sensing.estimator": "dirty", "sensing.tau": tau,
                              "sampling.rate": rate, "sensing.i.noise": 0.02,
                              "sensing.x.noise": 1e-5})
    for base, derived in (("i", "di"), ("x", "x_dot")):
        expected = _engine.differentiate(ESTIMATORS["dirty"], tau, 1 / rate,
                                         result.measured[base])
        np.testing.assert_allclose(result.measured[derived], expected, rtol=1e-9, atol=1e-9)


# --- digital control -------------------------------------------------------------------------
def _inputs(controller: lc.Law, result: lc.SimulationResult, s: int) -> lc.Inputs:
    """What the law saw at sample s, from the result's recorded measurements."""
    k = s * _every(result)
    inputs = lc.Inputs(tuple(controller.feedback))
    inputs.t = float(result.t[k])  # a time of the grid the run prepared the law on
    inputs.xd, inputs.xd_dot = result.xd[k, result.task_axes], result.xd_dot[k, result.task_axes]
    for name in controller.feedback:
        setattr(inputs, name, result.measured[name][s])
    return inputs


def _law_at_samples(run: scenarios.Run, result: lc.SimulationResult
                    ) -> tuple[np.ndarray, np.ndarray]:
    """The compiled law evaluated again, through its voltage(inputs, state), on what it saw: the
    voltages and the controller-state rates, one row per sample."""
    controller, every = run.controller, _every(result)
    volts, rates = [], []
    for s in range(len(result.t_sample)):
        out = controller.voltage(_inputs(controller, result, s), result.law_state[s * every])
        volts.append(out.voltage)
        rates.append(out.state_rate)
    return np.array(volts), np.array(rates)


@pytest.mark.parametrize("scenario", ["nominal", "conventional"])
def test_zero_order_hold(scenario):
    """v is constant within a sample and is the law of what it measured (an encoder on q, so a
    law reading the true q instead, e.g. through the plant's Jacobian, would differ)."""
    run, result = _run(scenario, {"sampling.rate": 500, "sensing.i.noise": 0.01,
                                    "sensing.estimator": "dirty", "sensing.q.counts": 4096})
    every = _every(result)
    assert every == 4
    v = result.voltage_command
    for start in range(0, len(v) - every, every):  # constant within each sample
        np.testing.assert_array_equal(v[start:start + every], np.repeat(v[start:start + 1],
                                                                        every, axis=0))
    np.testing.assert_allclose(v[::every], _law_at_samples(run, result)[0], rtol=1e-12,
                               atol=1e-12)


def test_delay_shifts_by_exactly_one_sample():
    run, result = _run("nominal", {"sampling.rate": 500, "sampling.delay": 1,
                                     "sensing.x.noise": 1e-5})
    every = _every(result)
    computed = _law_at_samples(run, result)[0]
    applied = result.voltage_command[::every]
    np.testing.assert_array_equal(applied[0], 0.0)
    np.testing.assert_allclose(applied[1:], computed[:-1], rtol=1e-12, atol=1e-12)


def test_controller_state_advances_by_euler_at_the_samples():
    run, result = _run("uncertain", {"sampling.rate": 500})
    every = _every(result)
    p = result.coefficients[::every]
    rates = _law_at_samples(run, result)[1]
    np.testing.assert_allclose(p[1:], p[:-1] + (every * result.dt) * rates[:-1],
                               rtol=1e-12, atol=1e-15)
    assert np.ptp(p[:, 0]) > 0  # P̂ moved


# --- common random numbers -------------------------------------------------------------------
def test_same_seed_same_noise_across_controllers():
    noises = {}
    for scenario in ("nominal", "conventional", "uncertain"):
        _, result = _run(scenario, {"sampling.rate": 1000, "sensing.x.noise": 1e-5,
                                     "sensing.seed": 7})
        truth = result.x[::_every(result)][:, result.task_axes]
        noises[scenario] = result.measured["x"] - truth
    np.testing.assert_allclose(noises["nominal"], noises["conventional"], rtol=0, atol=1e-14)
    np.testing.assert_allclose(noises["nominal"], noises["uncertain"], rtol=0, atol=1e-14)
    _, other = _run("nominal", {"sampling.rate": 1000, "sensing.x.noise": 1e-5,
                                 "sensing.seed": 8})
    other_noise = other.measured["x"] - other.x[::_every(other)][:, other.task_axes]
    assert np.max(np.abs(other_noise - noises["nominal"])) > 1e-6


def test_results_record_every_sensor_parameter():
    run, result = _run(changes={"sampling.rate": 1000, "sensing.i.noise": 0.03,
                                 "sensing.q.counts": 2048, "sensing.seed": 5,
                                 "sensing.estimator": "difference"})
    row = scenarios.record(run, result)
    assert row["sensing"]["noise_seed"] == 5
    assert row["sensing"]["rate"] == 1000
    assert row["sensing"]["estimator"] == "difference"
    assert row["sensing"]["sensors"]["i"]["noise"] == 0.03
    assert row["sensing"]["sensors"]["q"]["counts"] == 2048


# --- disturbances and the payload ------------------------------------------------------------
def test_payload_change_is_pinocchios_model_with_the_added_mass(scara, scara_motors, rng):
    mass, t0 = 1.5, 0.4
    plant = lc.ElectricPlant(scara, scara_motors, payload=lc.Payload(mass, t0))
    # the loaded arm built independently: a body appended at the tip frame's placement
    loaded = pin.Model(scara.model)
    frame = loaded.frames[scara.tip_id]
    loaded.appendBodyToJoint(frame.parentJoint, pin.Inertia(mass, np.zeros(3), np.zeros((3, 3))),
                             frame.placement)
    loaded.armature = np.asarray(scara.model.armature) + scara_motors.armature
    bare = pin.Model(scara.model)
    bare.armature = loaded.armature.copy()
    assert pin.computeTotalMass(loaded) == pytest.approx(pin.computeTotalMass(bare) + mass)
    for _ in range(5):
        q = scara.middle() + 0.3 * rng.standard_normal(3)
        v, i, volts = rng.standard_normal(3), rng.standard_normal(3), 5 * rng.standard_normal(3)
        tau = scara_motors.k_r * i - plant.damping * v
        for t, model in ((t0 - 1e-9, bare), (t0, loaded), (t0 + 1.0, loaded)):
            _, qddot, _ = plant.derivative(q, v, i, volts, t)
            np.testing.assert_allclose(qddot, pin.aba(model, model.createData(), q, v, tau),
                                       rtol=1e-10, atol=1e-10)


def test_payload_after_the_run_changes_nothing():
    _, plain = _run("nominal")
    _, late = _run("nominal", {"plant.payload.mass": 2.0, "plant.payload.time": 5.0})
    np.testing.assert_array_equal(plain.q, late.q)
    _, early = _run("nominal", {"plant.payload.mass": 2.0, "plant.payload.time": 0.5})
    assert np.max(np.abs(early.q - plain.q)) > 1e-6


def test_band_limited_noise_rms_and_band():
    phi = lc.BandLimitedNoise(rms=0.2, band=20.0, size=2, seed=1, components=64)
    t = np.arange(0, 200.0, 1e-3)
    table = phi.table(t)
    assert np.sqrt(np.mean(table**2, axis=0)) == pytest.approx([0.2, 0.2], rel=0.05)
    spectrum = np.abs(np.fft.rfft(table[:, 0] * np.hanning(t.size))) ** 2  # no leakage
    freqs = np.fft.rfftfreq(t.size, 1e-3)
    assert spectrum[freqs > 20.1].sum() < 1e-9 * spectrum.sum()
    assert spectrum[(freqs > 0.5) & (freqs < 10)].sum() > 0.3 * spectrum.sum()  # flat band
    np.testing.assert_allclose(phi(t[1234]), table[1234], rtol=0, atol=1e-12)


def test_disturbance_text_forms():
    phi = lc.parse_disturbance("step:0.5@2+sine:0.1:3", 3)
    assert phi(1.0) == pytest.approx(np.full(3, 0.1 * math.sin(2 * math.pi * 3)))
    assert phi(2.0) == pytest.approx(np.full(3, 0.5 + 0.1 * math.sin(2 * math.pi * 6)))
    assert phi.describe() == "step:0.5@2+sine:0.1:3"


def test_conventional_law_states_the_bound_and_results_record_both():
    run, result = _run("conventional", {"plant.disturbance": "step:0.5@0.5",
                                          "law.disturbance_bound": 0.1})
    row = scenarios.record(run, result)
    assert row["disturbance"]["stated_bound_V"] == 0.1
    assert row["disturbance"]["max_norm_V"] == pytest.approx(0.5 * math.sqrt(3))
    run, _ = _run("conventional", {"plant.disturbance": "step:0.5@0.5"})
    assert run.controller.disturbance_bound == pytest.approx(0.5 * math.sqrt(3))


# --- bad parameters --------------------------------------------------------------------------
@pytest.mark.parametrize(("changes", "words"), [
    ({"sensing.i.noise": -0.1}, r"sensing\.i\.noise"),
    ({"sampling.rate": 3000.0}, "above"),
    ({"sampling.rate": 1500.0}, "whole multiple"),
    ({"sensing.q.counts": 0}, r"sensing\.q\.counts"),
    ({"law.disturbance_bound": -1.0}, "disturbance_bound"),
    ({"sensing.estimator": "kalman"}, r"sensing\.estimator"),
    ({"sensing.estimator": "difference"}, "controller's rate"),
    ({"sampling.delay": 1}, r"sampling\.rate: required"),  # a delay needs digital control
    ({"plant.disturbance": "ramp:1"}, "unknown kind"),
])
def test_bad_parameters_are_named(changes, words):
    with pytest.raises(lc.ParameterError, match=words):
        scenarios.build_run(_experiment("conventional", changes), check_path=False)


def test_an_unstable_sensor_filter_or_estimator_stops_its_own_run_and_names_its_state():
    """ω_c·dt = 10³ on the current sensor, and dt/τ = 10³ for the dirty derivative: RK4 grows
    either state by |R(−10³)| ≈ 4·10¹⁰ per step, so it overflows within ≈ 30 steps, before the
    engine's first divergence check (every 64 steps). Neither state acts on the arm (the
    Legendre law reads x and q, not I_a; the open-loop law declares q̇ and never reads it), so
    in one batch with two sound runs: each unstable run stops one step after its last kept
    sample, names that state alone, and keeps the arm's motion of its sound twin up to there;
    the sound runs are those run alone, sample for sample."""
    dt = SHORT["sim.dt"]
    base = _experiment("nominal", {"sim.duration": 0.2})
    unstable = {
        "sensor filter state": (base.replace({"sensing.i.bandwidth": 1e3 / (2 * math.pi * dt)}),
                                None),
        "estimator state": (base.replace({"sensing.estimator": "dirty", "sensing.tau": dt / 1e3}),
                            OpenLoopVoltage([1.0, -0.5, 0.2], feedback=("q", "q_dot"))),
    }
    experiments = [base, *(e for e, _ in unstable.values()), base]
    laws = [None, *(law for _, law in unstable.values()), OpenLoopVoltage([1.0, -0.5, 0.2])]
    sound, filtered, estimated, open_loop = lc.simulate_batch(experiments, laws=laws)
    alone = lc.simulate(base)
    assert sound.diverged is None and open_loop.diverged is None
    np.testing.assert_array_equal(sound.q, alone.q)
    assert sound.metrics()["C_f_mm"] == alone.metrics()["C_f_mm"]
    for state, result, twin in (("sensor filter state", filtered, sound),
                                ("estimator state", estimated, open_loop)):
        found = re.fullmatch(r"simulation diverged at t = (\S+) s: non-finite (.+)",
                             result.diverged or "")
        assert found and found[2] == state, result.diverged
        t_fail, kept = float(found[1]), result.t.size
        assert result.t[-1] < t_fail <= result.t[-1] + dt
        assert t_fail <= (lc.sim.engine.DIVERGENCE_CHECK_EVERY + 1) * dt  # at the first check
        assert t_fail < 0.5 * base.sim.duration  # not only when the run ends
        assert np.all(np.isfinite(result.q)) and np.all(np.isfinite(result.voltage_command))
        np.testing.assert_array_equal(result.q, twin.q[:kept])
        assert result.summary()["diverged"] == result.diverged  # what a table of runs shows


def test_unknown_signal_and_bad_sensor_values_are_named():
    with pytest.raises(lc.ParameterError, match=r"sensing\.current: unknown field of Sensing"):
        lc.Experiment().replace({"sensing.current.noise": 0.1})
    with pytest.raises(lc.ParameterError, match="current"):
        lc.Sensing(current=lc.SensorModel(noise=0.1))
    with pytest.raises(lc.ParameterError, match="noise"):
        lc.SensorModel(noise=-1.0)
    with pytest.raises(lc.ParameterError, match="encoder counts"):
        lc.SensorModel.encoder(0)
    with pytest.raises(lc.ParameterError, match="rate"):
        lc.Sampling(rate=0.0)
