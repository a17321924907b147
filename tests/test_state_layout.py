"""The integrated state by named segments: a non-finite value is reported with the name of the
segment that holds it (q̇, I_a, the law's state, the drive's, the sensor filters', the
estimators'), and the drive state's parts are named for Python.

The first four segments are the run's y0, so a NaN is planted there and the run must stop at
t = 0 naming that segment alone. The last two are appended by the engine from the signals, so
they are made to diverge: RK4 on ṡ = ω (y − s) (a sensor filter) or ż = (u − z)/τ (a dirty
derivative) is unstable for ω·dt or dt/τ above 2.78, and at 10³ the state overflows within
the run while the plant, which neither feeds back, stays finite."""

from __future__ import annotations

import numpy as np
import pytest

import lcp_control as lc
from lcp_control import _engine
from lcp_control.experiment import scenarios
from lcp_control.model.drive import ENERGY_TERMS
from lcp_control.sim import engine
from lcp_control.sim.engine import ClosedLoop
from lcp_control.sim.sensing import ESTIMATORS, Sensing

DT, STEPS = 2e-3, 100


class Steady(lc.OneRunLaw):
    """Constant voltages [V] whatever it measures: it declares q̇ (an estimated rate with a
    dirty derivative) and carries one state it never changes, so no segment feeds back."""

    feedback = ("q", "q_dot")
    state_size = 1

    def initial_state(self) -> np.ndarray:
        return np.zeros(1)

    def voltage(self, inputs, state):
        return np.full(3, 0.5)


@pytest.fixture(scope="module")
def loop():
    run = scenarios.build_run(scenarios.Experiment().replace(
        {"sim.duration": DT * STEPS, "plant.drive.energy": True}), check_path=False)
    return ClosedLoop(run.plant, Steady(), run.trajectory, run.q0)


def _failure(loop: ClosedLoop, edit) -> str | None:
    """The failure message of the run after ``edit(spec)`` changed its engine dict."""
    record = engine._RunRecord(loop, STEPS, 0.0, DT, 1, 0.1)
    spec = record.chunk_spec(0, STEPS)
    edit(spec)
    batch = _engine.Batch([loop.plant.compiled], 0.0, DT, STEPS, 1, 64)
    rows, kind, index, t, value, error = batch.advance([loop.controller.compiled(loop.plant)],
                                                       [spec], STEPS)[0]
    assert error is None
    return engine._failure(kind, index, t, value, loop.controller.label)


def _sensing(loop: ClosedLoop) -> dict:
    return Sensing().engine_spec(loop.plant.robot, tuple(loop.controller.feedback), None, DT,
                                 STEPS)


@pytest.mark.parametrize(("segment", "offset"), [
    ("q_dot", lambda nv: 0), ("current", lambda nv: nv), ("law state", lambda nv: 2 * nv),
    ("drive state", lambda nv: 2 * nv + 1 + 2),  # the third energy term
])
def test_a_non_finite_initial_segment_is_named_alone(loop, segment, offset):
    def plant_nan(spec):
        spec["y0"] = spec["y0"].copy()
        spec["y0"][offset(loop.plant.nv)] = np.nan

    assert _failure(loop, lambda spec: None) is None  # the run itself is finite
    assert _failure(loop, plant_nan) == (f"simulation diverged at t = 0 s: non-finite "
                                         f"{segment}")


def test_an_unstable_sensor_filter_is_named_alone(loop):
    def fast_filter(spec):
        spec["sensing"] = _sensing(loop)
        spec["sensing"]["chains"][2]["bandwidth"] = 1e3 / DT  # the I_a sensor, ω·dt = 10³

    message = _failure(loop, fast_filter)
    assert message is not None and message.endswith(": non-finite sensor filter state")


def test_an_unstable_dirty_derivative_is_named_alone(loop):
    def fast_estimator(spec):
        spec["sensing"] = _sensing(loop)
        spec["sensing"]["estimator"] = ESTIMATORS["dirty"]
        spec["sensing"]["tau"] = DT / 1e3  # dt/τ = 10³

    message = _failure(loop, fast_estimator)
    assert message is not None and message.endswith(": non-finite estimator state")


def test_the_drive_state_parts_are_named_and_hold_the_energy_terms(loop):
    parts = loop.plant.compiled.drive_state_parts
    assert set(parts) == set(ENERGY_TERMS)  # a rigid drive with the energy balance only
    assert sorted(offset for offset, _ in parts.values()) == [0, 1, 2, 3]
    assert loop.plant.drive_state_size == len(ENERGY_TERMS)
    flexible = lc.ElectricPlant(loop.plant.robot, loop.plant.motors, drive=lc.Drive(
        flexibility=lc.Flexibility(4300.0), energy=True))
    nv = flexible.nv
    expected = {"theta": (0, nv), "theta_dot": (nv, nv)}
    expected |= {name: (2 * nv + code, 1) for name, code in _engine.ENERGY_TERMS.items()}
    assert flexible.compiled.drive_state_parts == expected
