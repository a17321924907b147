"""Runs of any length: the engine advances a run chunk by chunk, each with its own tables, and
keeps every n-th sample; a run cut into chunks is the run in one piece, sample for sample."""

from __future__ import annotations

import numpy as np
import pytest

import lcp_control as lc
from lcp_control.experiment import scenarios
from lcp_control.sim.engine import CHUNK_STEPS, ClosedLoop, memory_estimate, simulate_loops

ARRAYS = ("t", "q", "q_dot", "current", "voltage_command", "law_state", "bound",
          "robust_voltage", "near_singular", "x", "xd", "xd_dot")
SHORT = lc.Experiment().replace({"sim.duration": 0.6})


def _both(experiment, scenario, **options):
    """The run in one piece, and the same run with ``options`` (chunks, decimation)."""
    sim = experiment.sim
    whole = scenarios.build_run(experiment.with_scenario(scenario)).loop()
    [a] = simulate_loops([whole], sim.duration, sim.dt)
    cut = scenarios.build_run(experiment.with_scenario(scenario)).loop()
    [b] = simulate_loops([cut], sim.duration, sim.dt, **options)
    return a, b


# every path through the loop that carries state from step to step: the adaptive law, the
# conventional law's İ_a of the previous stage, digital control with its held voltages and
# delay, sensor filters, dirty derivatives (continuous and sampled), finite differences,
# measurement noise, a disturbance and a payload switched mid-run
CASES = {
    "nominal": (SHORT, "nominal"),
    "chattering": (SHORT, "uncertain-conventional"),
    "digital": (SHORT.replace({"sampling.rate": 500, "sim.dt": 5e-4, "sampling.delay": 2,
                               "sensing.estimator": "dirty", "sensing.i.noise": 0.1,
                               "sensing.x.noise": 1e-4}), "conventional"),
    "difference": (SHORT.replace({"sampling.rate": 500, "sim.dt": 5e-4,
                                  "sensing.estimator": "difference", "sensing.i.noise": 0.1}),
                   "conventional"),
    "filters": (SHORT.replace({"sensing.estimator": "dirty", "sensing.i.noise": 0.1,
                               "sensing.i.bandwidth": 200}), "conventional"),
    "disturbance": (SHORT.replace({"plant.disturbance": "step:0.5@0.3+noise:0.2:20",
                                   "plant.payload.mass": 0.5, "plant.payload.time": 0.4}),
                    "uncertain"),
}


@pytest.mark.parametrize("case", list(CASES))
def test_a_run_in_chunks_is_the_run_in_one_piece(case):
    experiment, scenario = CASES[case]
    a, b = _both(experiment, scenario, chunk_steps=40)  # 300 or 1200 steps: 8 or 30 chunks
    for name in ARRAYS:
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert (a.measured is None) == (b.measured is None)
    if a.measured is not None:
        np.testing.assert_array_equal(a.t_sample, b.t_sample)
        assert a.measured.keys() == b.measured.keys()
        for name in a.measured:
            np.testing.assert_array_equal(a.measured[name], b.measured[name], err_msg=name)
    ma, mb = a.metrics(), b.metrics()
    for key, value in ma.items():
        assert mb[key] == pytest.approx(value, rel=1e-12, abs=1e-300), key


def test_decimated_recording_keeps_every_nth_sample_and_the_metrics_of_every_step():
    a, b = _both(SHORT.replace({"sim.duration": 1.0}), "uncertain", record_every=7,
                 chunk_steps=64)
    for name in ARRAYS:
        np.testing.assert_array_equal(getattr(a, name)[::7], getattr(b, name), err_msg=name)
    ma, mb = a.metrics(), b.metrics()
    assert b.t.size == 500 // 7 + 1 and mb["voltage_hf_rms_V"] is None
    for key, value in ma.items():
        if key != "voltage_hf_rms_V":
            assert mb[key] == pytest.approx(value, rel=1e-12, abs=1e-300), key
    # the metrics of the kept samples alone would differ: they are not what is reported
    kept = lc.SimulationResult(**{k: getattr(b, k) for k in ARRAYS}, dt=b.dt, v_max=b.v_max,
                               feedback=b.feedback, controller=b.controller,
                               task_axes=b.task_axes)
    assert kept.metrics()["C_f_mm"] != pytest.approx(ma["C_f_mm"], rel=1e-6)
    assert b.simulated_time == pytest.approx(1.0) and b.summary()["record_every"] == 7


def test_a_run_that_diverges_in_a_later_chunk_keeps_its_samples_before():
    """The law's first NaN voltage, at the stage t = 0.251 s of the step from 0.250 s (step
    125, in the fourth chunk of 32), stops the run there, in one piece or in chunks: the
    samples 0 … 0.250 s are kept, all finite, and the metrics are those of the kept samples."""

    class Runaway(lc.OneRunLaw):
        feedback = ("q",)
        label = "runaway"

        def voltage(self, inputs, state):
            return np.array([1e9, 0.0, np.nan]) if inputs.t > 0.25 else np.zeros(3)

    run = scenarios.build_run(SHORT)
    results = [simulate_loops([ClosedLoop(run.plant, Runaway(), run.trajectory, run.q0)], 0.6,
                              SHORT.sim.dt, **options)[0]
               for options in ({}, {"chunk_steps": 32, "record_every": 3})]
    whole, cut = results
    assert whole.diverged == ("simulation diverged at t = 0.251 s: non-finite voltage of the "
                              "law 'runaway'")
    assert cut.diverged == whole.diverged and whole.t.size == 126  # steps 0 … 125
    assert whole.t[-1] == pytest.approx(0.25, abs=1e-15)
    for name in ARRAYS:
        np.testing.assert_array_equal(whole_array := getattr(whole, name)[::3],
                                      getattr(cut, name), err_msg=name)
        assert whole_array.shape[0] == 42
    for name in ("q", "q_dot", "current", "voltage_command", "x"):  # (η, ‖u_r‖ are NaN: none)
        assert np.all(np.isfinite(getattr(whole, name))), name
    assert cut.metrics()["final_error_mm"] is None  # it stopped before the settled window
    # C_f of every kept step (the samples were finite, so C_f is): by hand from the run in
    # one piece, and the chunked run's, summed chunk by chunk, to the rounding of that sum
    e = whole.error
    by_hand = 1e3 * np.sqrt(np.trapezoid(e**2, whole.t) / (whole.t[-1] - whole.t[0]))
    assert whole.metrics()["C_f_mm"] == pytest.approx(by_hand, rel=1e-12)
    assert cut.metrics()["C_f_mm"] == pytest.approx(whole.metrics()["C_f_mm"], rel=1e-12)


def test_a_day_long_run_is_refused_with_the_fix_and_fits_with_record_every():
    day = lc.Experiment().replace({"sim.duration": 86400.0})
    run = scenarios.build_run(day)
    steps = int(round(day.sim.duration / day.sim.dt))
    with pytest.raises(lc.ParameterError, match=r"record_every"):
        run.simulate()
    # the same day keeping every 1000th sample: kept samples and one chunk's tables
    kept = memory_estimate(run.loop(), steps, record_every=1000, chunk=CHUNK_STEPS)
    assert kept < 64 * 2**20  # [bytes]; the recording at full rate would be ~12 GiB
    assert memory_estimate(run.loop(), steps) > 10 * 2**30


def test_chunk_and_record_options_are_checked_by_name():
    run = scenarios.build_run(SHORT)
    for name, value in (("record_every", 0), ("chunk_steps", 2.5), ("record_every", True)):
        with pytest.raises(lc.ParameterError, match=rf"{name}={value!r}: expected a whole "):
            simulate_loops([run.loop()], 0.6, SHORT.sim.dt, **{name: value})
    digital = scenarios.build_run(SHORT.replace({"sampling.rate": 100, "sim.dt": 5e-4}))
    with pytest.raises(lc.ParameterError, match=r"chunk_steps=33: expected a multiple of the "
                                                r"controller's sample period, 20 steps"):
        simulate_loops([digital.loop()], 0.6, 5e-4, chunk_steps=33)
    with pytest.raises(lc.ParameterError, match=r"sim.record_every=0"):
        SHORT.replace({"sim.record_every": 0})
