"""The stage-time grid (lcp_control.core.time_grid): the times the compiled loop's RK4 stages see,
built in one place for every table computed per stage tick before a run."""

from __future__ import annotations

import numpy as np
import pytest

import lcp_control as lc
from lcp_control.control import LawOutput, OneRunLaw
from lcp_control.core.time_grid import stage_times, tick_times
from lcp_control.experiment import scenarios, stages
from lcp_control.model.disturbances import Disturbance
from lcp_control.sim.engine import ClosedLoop, simulate_loops

DT, STEPS = 2e-3, 40


def _closed_form(t0: float, dt: float, steps: int) -> np.ndarray:
    return t0 + 0.5 * dt * np.arange(2 * steps + 1)


def test_stage_times_are_the_steps_and_their_midpoints():
    grid = stage_times(0.25, DT, 3, 7)
    assert grid.shape == (9,)
    np.testing.assert_array_equal(grid[0::2], 0.25 + DT * np.arange(3, 8))
    np.testing.assert_array_equal(grid[1::2], (0.25 + DT * np.arange(3, 7)) + 0.5 * DT)
    # a chunk of a run is the run's grid cut at the chunk's steps
    np.testing.assert_array_equal(stage_times(0.25, DT, 0, 10)[6:15], grid)
    # the closed form t0 + tick·dt/2 is not the same grid to the last bit: the test below can
    # tell them apart
    assert np.any(stage_times(0.0, DT, 0, STEPS) != _closed_form(0.0, DT, STEPS))
    np.testing.assert_allclose(stage_times(0.0, DT, 0, STEPS), _closed_form(0.0, DT, STEPS),
                               rtol=0, atol=1e-15)


class _Recorder(OneRunLaw):
    """A law written in Python that records the t of every evaluation, in order, at 0 V."""

    feedback = ("q",)
    label = "recorder"

    def __init__(self, nv: int) -> None:
        super().__init__()
        self.nv, self.seen = nv, []

    def voltage(self, inputs, state):
        self.seen.append(float(inputs.t))
        return LawOutput(np.zeros(self.nv))


def test_a_python_law_is_evaluated_at_its_ticks_times(scara, scara_plant):
    """A law written in Python is evaluated at t₀ + tick·dt/2 (tick_times), the grid X_d and
    the compiled laws' ξ(t) are sampled on, to the last bit: the c-th evaluation is stage
    c mod 4 of step c div 4 (then the last sample), so its tick is 2 (c div 4) + (0, 1, 1,
    2)[c mod 4]. The plant's own stage times (stage_times) differ from them in the last bit at
    some ticks, so the test tells the two grids apart."""
    controller = _Recorder(scara.nv)
    q0 = np.array([0.3, 1.2, 0.1])
    path = lc.Circle(scara.tip_position(q0), 0.01, 1.0, grow=True)
    [result] = simulate_loops([ClosedLoop(scara_plant, controller, path, q0)], STEPS * DT, DT)
    assert result.diverged is None
    grid = tick_times(0.0, DT, 0, STEPS)
    assert np.any(grid != stage_times(0.0, DT, 0, STEPS))
    assert len(controller.seen) == 4 * STEPS + 1
    ticks = [2 * STEPS if call == 4 * STEPS else 2 * (call // 4) + (0, 1, 1, 2)[call % 4]
             for call in range(len(controller.seen))]
    np.testing.assert_array_equal(np.array(controller.seen), grid[ticks])


class _Recorded(Disturbance):
    """A sinusoid that keeps every grid of times it was tabulated on."""

    def __init__(self, size: int) -> None:
        self.size, self.grids = size, []

    def table(self, times):
        times = np.asarray(times, dtype=float)
        self.grids.append(times.copy())
        return np.repeat(0.5 * np.sin(2 * np.pi * 3.0 * times)[:, None], self.size, axis=1)

    def describe(self) -> str:
        return "recorded"


def test_the_true_disturbance_bound_is_taken_on_the_grid_the_plant_is_driven_on(scara):
    """The conventional law's true max ‖φ(t)‖ (stages.true_disturbance_bound) and the φ(t)
    table the engine drives the plant with are tabulated on one grid, bit for bit."""
    experiment = lc.Experiment().replace({"sim.duration": STEPS * DT, "sim.dt": DT})
    run = scenarios.build_run(experiment.with_scenario("conventional"), check_path=False)
    disturbance = _Recorded(scara.nv)
    run.plant.disturbance = disturbance
    bound = stages.true_disturbance_bound(run.experiment, run.plant)
    run.simulate()
    [before, driven] = disturbance.grids  # the run is one chunk of the engine
    np.testing.assert_array_equal(before, driven)
    np.testing.assert_array_equal(before, stage_times(0.0, DT, 0, STEPS))
    assert bound == pytest.approx(np.max(np.abs(np.sin(6 * np.pi * before))) * 0.5 * np.sqrt(3),
                                  rel=1e-12)
