"""The run metrics (lcp_control.sim.metrics) against closed forms, and streamed in chunks."""

import math

import numpy as np
import pytest

from lcp_control.sim.metrics import RunMetrics


def _metrics(t, error, command, v_max, *, chunks=1, settled_from=None, bound=None):
    n = len(t)
    running = RunMetrics(t[0] + 0.8 * (t[-1] - t[0]) if settled_from is None else settled_from,
                         v_max, state_key="max_abs_coefficient_V")
    bound = np.full(n, np.nan) if bound is None else bound
    robust = np.abs(bound) * 0.5
    coefficients = np.outer(np.sin(t), [1.0, -3.0])
    for part in np.array_split(np.arange(n), chunks):
        running.update(t[part], error[part], command[part],
                       near_singular=(t[part] > 0.5 * t[-1]), law_state=coefficients[part],
                       bound=bound[part], robust_voltage=robust[part])
    return running.summary()


def test_closed_forms_of_a_ramp_error_and_a_sine_voltage():
    T, n = 2.0, 4001
    t = np.linspace(0.0, T, n)
    error = 1e-3 * t  # e = 1 mm/s · t: ∫e² = 1e-6 T³/3, ∫e = 1e-3 T²/2, linear so trapezoid exact
    v = np.column_stack([30.0 * np.sin(2 * np.pi * t), 50.0 * np.ones(n)])  # 50 V > v_max
    m = _metrics(t, error, v, np.array([40.0, 40.0]))
    assert m["iae_ms"] == pytest.approx(1e-3 * T**2 / 2, rel=1e-12)
    assert m["ise_m2s"] == pytest.approx(1e-6 * T**3 / 3, rel=1e-6)  # trapezoid on t²: h²T/6
    assert m["rms_m"] == pytest.approx(math.sqrt(m["ise_m2s"] / T), rel=1e-15)
    assert m["C_f_mm"] == pytest.approx(1e3 * m["rms_m"], rel=1e-15)
    assert m["final_error_mm"] == pytest.approx(1e3 * 1e-3 * T)  # the last sample is largest
    assert m["max_abs_voltage_V"] == 40.0 and m["max_abs_voltage_command_V"] == 50.0
    assert m["saturation_fraction"] == [0.0, 1.0]
    # applied v: 30 sin on one motor, 40 V clipped on the other: mean square (450 + 1600)/2
    assert m["rms_voltage_V"] == pytest.approx(math.sqrt((450.0 + 1600.0) / 2), rel=1e-3)
    # total variation of 30 sin(2πt) over two periods: 4 · 30 per period, per second 120
    assert m["voltage_variation_V_per_s"] == pytest.approx(120.0, rel=1e-6)
    assert m["near_singular_fraction"] == pytest.approx(0.5, abs=1e-3)
    assert m["max_abs_coefficient_V"] == pytest.approx(3.0, rel=1e-6)
    assert m["max_bound_V"] is None and m["max_robust_to_bound_ratio"] is None


def test_streamed_in_chunks_equals_the_run_in_one_piece():
    rng = np.random.default_rng(3)
    t = np.linspace(0.0, 10.0, 5001)
    error = np.abs(rng.normal(size=t.size)) * 1e-3
    v = rng.normal(scale=30.0, size=(t.size, 3))
    bound = rng.normal(size=t.size)
    whole = _metrics(t, error, v, np.full(3, 40.0), bound=bound)
    for chunks in (2, 7, 64):
        parts = _metrics(t, error, v, np.full(3, 40.0), chunks=chunks, bound=bound)
        for key, value in whole.items():
            assert parts[key] == pytest.approx(value, rel=1e-12, abs=1e-300), (key, chunks)


def test_final_error_is_over_the_planned_window_only():
    t = np.linspace(0.0, 1.0, 101)
    error = np.where(t < 0.5, 5e-3, 1e-3)
    m = _metrics(t, error, np.zeros((t.size, 1)), np.array([40.0]), settled_from=0.8)
    assert m["final_error_mm"] == pytest.approx(1.0)
    # a run that stopped before the window (diverged) has no final error
    early = _metrics(t[:50], error[:50], np.zeros((50, 1)), np.array([40.0]), settled_from=0.8)
    assert early["final_error_mm"] is None
