"""Laws written in Python: batched laws against the compiled law they reproduce, one
call per stage for all the runs sharing a law, lock-step runs that drop out, the time a law
sees, and the errors that name the law, the input or the output."""

from __future__ import annotations

import re

import numpy as np
import pytest

import lcp_control as lc
from lcp_control.core.time_grid import tick_times
from lcp_control.experiment.scenarios import build_run
from lcp_control.sim.engine import ClosedLoop, simulate_loops, simulate_one

EXPERIMENT = lc.Experiment().replace({"sim.duration": 0.5})
DURATION, DT = EXPERIMENT.sim.duration, EXPERIMENT.sim.dt
STEPS = int(round(DURATION / DT))  # 250
ARRAYS = ("q", "q_dot", "current", "voltage_command", "law_state", "x")


class RateCommandLaw(lc.PythonLaw):
    """Eq. (9) with u_r = 0 for a batch: v = K̂_r ⊙ Ĵ⁻¹(Ẋ_d + K_p X̃) [V], (B, nv), on the
    provided damped solve; records (t, rows) of every call."""

    feedback = ("x", "q")
    provided = ("rate_command",)
    label = "u_r = 0 on rate_command"

    def __init__(self, nominal=None, kp=20.0) -> None:
        super().__init__(nominal, kp)
        self.calls: list[tuple[float, int]] = []

    def batch_voltage(self, t, inputs, state):
        self.calls.append((t, inputs.rate_command.shape[0]))
        return self.nominal.k_r * inputs.rate_command


class OneRunRateCommandLaw(lc.OneRunLaw):
    """The same law for one run per call."""

    feedback = ("x", "q")
    provided = ("rate_command",)
    label = "u_r = 0, one run"

    def voltage(self, inputs, state):
        return self.nominal.k_r * inputs.rate_command


class JacobianErrorLaw(lc.PythonLaw):
    """The same law, solving Ĵ q̇ = Ẋ_d + K_p X̃ in NumPy on the provided Ĵ and X̃."""

    feedback = ("x", "q")
    provided = ("jacobian", "error")
    label = "u_r = 0 on jacobian, error"

    def batch_voltage(self, t, inputs, state):
        w = inputs.xd_dot + inputs.error @ self.kp.T  # (B, task_dim)
        return self.nominal.k_r * np.linalg.solve(inputs.jacobian, w[..., None])[..., 0]


class MuLaw(RateCommandLaw):
    """The u_r = 0 law, keeping a copy of the provided μ of every call."""

    provided = ("rate_command", "mu")
    label = "u_r = 0 keeping mu"

    def __init__(self, nominal=None, kp=20.0) -> None:
        super().__init__(nominal, kp)
        self.mu: list[np.ndarray] = []

    def batch_voltage(self, t, inputs, state):
        self.mu.append(inputs.mu.copy())
        return super().batch_voltage(t, inputs, state)


def _run(scenario="no-robust", experiment=EXPERIMENT):
    return build_run(experiment.with_scenario(scenario))


def _loop(run, law=None, q_shift=0.0) -> ClosedLoop:
    """The run's loop, its controller swapped for ``law``, started ``q_shift`` rad away."""
    loop = run.loop()
    if law is not None:
        loop.controller = law
    loop.q0 = loop.q0 + q_shift
    return loop


def _same(a: lc.SimulationResult, b: lc.SimulationResult) -> None:
    assert a.diverged == b.diverged
    for name in ARRAYS:
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


# --- the compiled law, reproduced ------------------------------------------------------------
@pytest.mark.parametrize("scenario", ["no-robust", "uncertain-no-robust"])
def test_a_batched_law_on_the_provided_inputs_is_the_compiled_u_r_0_law(scenario):
    """On the provided Ĵ⁻¹(Ẋ_d + K_p X̃), every voltage sample equals the compiled law's
    bit for bit (the same damped solve); on Ĵ and X̃ with NumPy's solve, to 1e-12; and the
    provided μ is X̃ᵀ Ĵ K̂_r⁻¹ of the recorded q and X at every sample."""
    run = _run(scenario)
    nominal, kp = run.controller.nominal, run.controller.kp
    [compiled] = simulate_loops([_loop(run)], DURATION, DT)
    assert compiled.diverged is None and not np.any(compiled.near_singular)

    [provided] = simulate_loops([_loop(run, RateCommandLaw(nominal, kp))], DURATION,
                                DT)
    _same(provided, compiled)

    [numpy] = simulate_loops([_loop(run, JacobianErrorLaw(nominal, kp))], DURATION,
                             DT)
    np.testing.assert_allclose(numpy.voltage_command, compiled.voltage_command, rtol=1e-12,
                               atol=1e-12)

    law = MuLaw(nominal, kp)
    [result] = simulate_loops([_loop(run, law)], DURATION, DT)
    _same(result, compiled)
    # call 4k is the first stage of step k, at sample k's state; call 4N the last sample
    assert len(law.mu) == 4 * STEPS + 1
    axes = result.task_axes
    for k in range(STEPS + 1):
        error = result.xd[k, axes] - result.x[k, axes]
        by_hand = error @ nominal.jacobian(result.q[k]) / nominal.k_r  # X̃ᵀ Ĵ K̂_r⁻¹
        np.testing.assert_allclose(law.mu[4 * k][0], by_hand, rtol=1e-12, atol=1e-15)
    assert np.linalg.norm(law.mu[-1]) > 0  # the error is not zero: μ is really compared
    if scenario.startswith("uncertain"):  # the nominal model is not the plant's
        assert nominal.jacobian_scale != 1.0 or np.any(nominal.k_r != run.plant.motors.k_r)


# --- one call per stage for all the runs -----------------------------------------------------
def test_one_call_per_stage_for_the_runs_sharing_a_law():
    """5 runs sharing one law instance: 4N + 1 calls (every RK4 stage, then the last sample),
    each with the 5 rows; under digital control at 250 Hz (every 2nd step) N/2 + 1 calls."""
    run = _run()
    law = RateCommandLaw(run.controller.nominal, run.controller.kp)
    loops = [_loop(run, law, 1e-7 * k) for k in range(5)]
    results = simulate_loops(loops, DURATION, DT)
    assert all(r.diverged is None for r in results)
    assert len(law.calls) == 4 * STEPS + 1
    assert {rows for _, rows in law.calls} == {5}

    digital = _run(experiment=EXPERIMENT.replace({"sampling.rate": 250.0}))
    law = RateCommandLaw(digital.controller.nominal, digital.controller.kp)
    loops = [_loop(digital, law, 1e-7 * k) for k in range(5)]
    every = 2
    assert loops[0].sampling is not None
    results = simulate_loops(loops, DURATION, DT)
    assert all(r.diverged is None for r in results)
    assert len(law.calls) == STEPS // every + 1
    assert {rows for _, rows in law.calls} == {5}
    # the held voltage: constant over each sample of 2 steps
    v = results[0].voltage_command
    np.testing.assert_array_equal(v[0:-1:2], v[1::2])


def test_a_shared_law_gives_the_same_runs_on_any_threads_and_in_any_company():
    """The runs of one batched law are the same on 1 and 2 threads, and with runs of another
    Python law (batched and one-run) and compiled runs in the same batch; those are the same
    as alone too."""
    run = _run()
    nominal, kp = run.controller.nominal, run.controller.kp

    def ours():
        law = RateCommandLaw(nominal, kp)
        return [_loop(run, law, 1e-7 * k) for k in range(5)]

    def others():
        other = JacobianErrorLaw(nominal, kp)
        return ([_loop(run, other, 2e-7 * k) for k in range(2)]
                + [_loop(run, OneRunRateCommandLaw(nominal, kp), 3e-7 * k) for k in range(2)]
                + [_loop(_run("nominal"), None, 1e-7 * k) for k in range(2)])

    one = simulate_loops(ours(), DURATION, DT, threads=1)
    two = simulate_loops(ours(), DURATION, DT, threads=2)
    mixed_loops = others()[:3] + ours() + others()[3:]
    mixed = simulate_loops(mixed_loops, DURATION, DT, threads=2)
    for k in range(5):
        _same(two[k], one[k])
        _same(mixed[3 + k], one[k])
    alone = simulate_loops(others(), DURATION, DT, threads=1)
    for got, want in zip(mixed[:3] + mixed[8:], alone, strict=True):
        _same(got, want)
    # the five runs differ (different starts): the batch is not one run five times
    assert len({float(r.q[1, 0]) for r in one}) == 5


# --- a run that diverges in a lock-step group ------------------------------------------------
class _BreaksOffCentre(RateCommandLaw):
    """The u_r = 0 law, NaN volts from 0.1005 s on for the runs whose path lies below 0.365 m."""

    label = "breaks below z = 0.365"

    def batch_voltage(self, t, inputs, state):
        volts = super().batch_voltage(t, inputs, state)
        if t >= 0.1005:
            volts = np.where((inputs.xd[:, 2] < 0.365)[:, None], np.nan, volts)
        return volts


def _group_with_a_bad_run():
    """5 runs of one law; run 2 follows the circle 1 cm lower (its own start)."""
    run, low = _run(), _run(experiment=EXPERIMENT.replace({"path.center": (0.45, 0.15, 0.36)}))
    law = _BreaksOffCentre(run.controller.nominal, run.controller.kp)
    good = [_loop(run, law, 1e-7 * k) for k in range(4)]
    return good[:2] + [_loop(low, law)] + good[2:], law


def test_a_run_that_diverges_in_a_lock_step_group_drops_out_and_the_others_go_on():
    loops, law = _group_with_a_bad_run()
    results = simulate_loops(loops, DURATION, DT)
    bad = results[2]
    # stops at the first stage whose voltage is NaN (t = 0.101 s, in the step from 0.100 s),
    # names the law, and keeps its samples until then, all finite
    assert bad.diverged == ("simulation diverged at t = 0.101 s: non-finite voltage of the "
                            "law 'breaks below z = 0.365'")
    np.testing.assert_allclose(bad.t, np.arange(51) * DT, rtol=0, atol=1e-15)
    for name in ARRAYS:
        assert np.all(np.isfinite(getattr(bad, name))), name
    # the law went on with 4 rows once run 2 dropped out
    rows = [n for _, n in law.calls]
    assert rows[0] == 5 and rows[-1] == 4 and set(rows) == {4, 5}
    # the other four finish, exactly as without the bad run
    good_loops, _ = _group_with_a_bad_run()
    without = simulate_loops(good_loops[:2] + good_loops[3:], DURATION, DT)
    for got, want in zip(results[:2] + results[3:], without, strict=True):
        assert got.diverged is None and len(got.t) == STEPS + 1
        _same(got, want)
    # and the bad run's kept samples are those of the run alone
    [alone] = simulate_loops([good_loops[2]], DURATION, DT)
    _same(bad, alone)


# --- the time a law sees ---------------------------------------------------------------------
def test_the_law_sees_one_time_for_all_rows_and_it_is_its_ticks_time():
    """``t`` and ``inputs.t`` are one number for the batch, the time of the stage's tick
    t₀ + tick·h/2 to the last bit (ticks 2k, 2k + 1, 2k + 1, 2k + 2 of step k: the grid X_d is
    sampled on); every row's X_d is its own path's at that t."""
    run, low = _run(), _run(experiment=EXPERIMENT.replace({"path.center": (0.45, 0.15, 0.36)}))
    seen: list[tuple[float, float, np.ndarray]] = []

    class Seeing(RateCommandLaw):
        def batch_voltage(self, t, inputs, state):
            seen.append((t, inputs.t, inputs.xd.copy()))
            return super().batch_voltage(t, inputs, state)

    law = Seeing(run.controller.nominal, run.controller.kp)
    duration, steps = 0.02, 10
    loops = [_loop(run, law), _loop(low, law), _loop(run, law, 1e-7)]
    simulate_loops(loops, duration, DT)
    t = np.array([c[0] for c in seen])
    assert all(isinstance(c[1], float) and c[1] == c[0] for c in seen)
    grid = tick_times(0.0, DT, 0, steps)
    ticks = [2 * k + offset for k in range(steps) for offset in (0, 1, 1, 2)] + [2 * steps]
    assert t.shape == (4 * steps + 1,)
    np.testing.assert_array_equal(t, grid[ticks])
    for time, _, xd in seen:
        expected = sorted(tuple(traj.sample(np.array([time]))[0][0][:3])
                          for traj in (run.trajectory, low.trajectory, run.trajectory))
        got = sorted(tuple(row) for row in xd)
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12)


# --- errors ----------------------------------------------------------------------------------
def test_a_law_reading_an_undeclared_input_is_refused_by_name():
    run = _run()

    class ReadsCurrent(RateCommandLaw):
        def batch_voltage(self, t, inputs, state):
            inputs.i  # noqa: B018
            return super().batch_voltage(t, inputs, state)

    class ReadsMu(RateCommandLaw):
        def batch_voltage(self, t, inputs, state):
            inputs.mu  # noqa: B018
            return super().batch_voltage(t, inputs, state)

    law = ReadsCurrent(run.controller.nominal)
    with pytest.raises(lc.FeedbackError, match=r"the controller reads 'i' but declares only "
                                               r"\('x', 'q', 'rate_command'\); add 'i' to its "
                                               r"`feedback`"):
        simulate_one(_loop(run, law), 0.01, DT)
    law = ReadsMu(run.controller.nominal)
    with pytest.raises(lc.FeedbackError, match=r"reads 'mu' but declares only .*; add 'mu' to "
                                               r"its `provided`"):
        simulate_one(_loop(run, law), 0.01, DT)


def test_wrong_output_shapes_name_the_law_the_output_and_both_shapes():
    run = _run()

    class ShortVoltages(RateCommandLaw):
        label = "short voltages"

        def batch_voltage(self, t, inputs, state):
            return super().batch_voltage(t, inputs, state)[:, :2]

    class LongRate(RateCommandLaw):
        label = "long rate"

        @property
        def state_size(self):
            return 2

        def batch_voltage(self, t, inputs, state):
            volts = super().batch_voltage(t, inputs, state)
            return lc.BatchOutput(volts, state_rate=np.zeros((volts.shape[0], 3)))

    for law, message in (
        (ShortVoltages(run.controller.nominal),
         r"^short voltages: voltage at t = 0 s has shape \(5, 2\), expected \(5, 3\)"),
        (LongRate(run.controller.nominal),
         r"^long rate: state_rate at t = 0 s has shape \(5, 3\), expected \(5, 2\)"),
    ):
        loops = [_loop(run, law, 1e-7 * k) for k in range(5)]
        with pytest.raises(lc.RunsFailedError, match=r"^5 of 5 runs failed .*; and 2 more$"
                           ) as info:
            simulate_loops(loops, 0.01, DT)
        assert isinstance(info.value.__cause__, lc.LawOutputError)
        assert re.match(message, str(info.value.__cause__))
        assert sorted(info.value.errors) == list(range(5))
        alone = message.replace(r"\(5,", r"\(1,")  # one run: the law's own error, 1 row
        with pytest.raises(lc.LawOutputError, match=alone):
            simulate_one(loops[0], 0.01, DT)


def test_a_non_finite_voltage_of_a_one_run_law_stops_that_run_only():
    """A one-run law's NaN stops its run as diverged (law named, samples kept, and they are
    the samples of the same law without the NaN), while the compiled runs and another run of
    a Python law in the batch finish."""
    run = _run()
    nominal, kp = run.controller.nominal, run.controller.kp

    class OneRun(OneRunRateCommandLaw):
        label = "one run, NaN from 0.2005 s"

        def __init__(self, nominal=None, kp=20.0, t_bad=np.inf):
            super().__init__(nominal, kp)
            self.t_bad = t_bad

        def voltage(self, inputs, state):
            v = super().voltage(inputs, state)
            return np.full_like(v, np.nan) if inputs.t >= self.t_bad else v

    loops = [_loop(run), _loop(run, OneRun(nominal, kp, t_bad=0.2005)),
             _loop(run, OneRun(nominal, kp)), _loop(_run("nominal"))]
    results = simulate_loops(loops, DURATION, DT, threads=2)
    bad = results[1]
    assert bad.diverged == ("simulation diverged at t = 0.201 s: non-finite voltage of the "
                            "law 'one run, NaN from 0.2005 s'")
    # the NaN is the midpoint stage of the step from 0.200 s: the samples up to it are kept
    np.testing.assert_allclose(bad.t, np.arange(101) * DT, rtol=0, atol=1e-15)
    fine = results[2]
    assert fine.diverged is None
    for name in ARRAYS:
        np.testing.assert_array_equal(getattr(bad, name), getattr(fine, name)[:101], err_msg=name)
    for result, loop in zip(results, loops, strict=True):
        if result is not bad:
            assert result.diverged is None and len(result.t) == STEPS + 1
            [alone] = simulate_loops([loop], DURATION, DT)
            _same(result, alone)


def test_a_law_with_provided_inputs_needs_x_and_q_and_a_nominal_model():
    with pytest.raises(lc.ParameterError, match=r"provided = \('jacobian',\) is computed from X "
                                                r"and q: add 'x' and 'q' to its feedback"):
        class NoX(lc.PythonLaw):  # noqa: F841 - refused at class creation
            feedback = ("q",)
            provided = ("jacobian",)

            def batch_voltage(self, t, inputs, state):
                return np.zeros((state.shape[0], 3))

    with pytest.raises(lc.ParameterError, match=r"RateCommandLaw declares provided inputs "
                                                r"\('rate_command',\).*pass nominal="):
        RateCommandLaw()
    # without provided inputs a law needs no model
    class Plain(lc.PythonLaw):
        def batch_voltage(self, t, inputs, state):
            return np.zeros((state.shape[0], 3))

    assert Plain().nominal is None


class ScaledLaw(lc.PythonLaw):
    """g · K̂_r Ĵ⁻¹(Ẋ_d + K_p X̃) [V] with a gain g per run (``per_run``): the laws of several
    gains share one batch and read their rows' g from ``inputs.parameters``."""

    feedback = ("x", "q")
    provided = ("rate_command",)
    label = "scaled u_r = 0"
    per_run = ("gain",)
    calls: list[int] = []

    def __init__(self, nominal=None, kp=20.0, gain: float = 1.0) -> None:
        super().__init__(nominal, kp)
        self.gain = float(gain)

    def batch_voltage(self, t, inputs, state):
        ScaledLaw.calls.append(inputs.rate_command.shape[0])
        gain = inputs.parameters["gain"][:, None]
        return gain * self.nominal.k_r * inputs.rate_command

    def describe(self) -> dict:
        return {**super().describe(), "gain": self.gain}


class AloneScaledLaw(ScaledLaw):
    """The same law, one batch per law object (no per-run parameters)."""

    per_run = ()

    def batch_voltage(self, t, inputs, state):
        return self.gain * self.nominal.k_r * inputs.rate_command


def test_laws_differing_in_per_run_parameters_share_one_batch_each_with_its_own_values():
    """Three gains in one engine batch: one call per stage with three rows (not three calls),
    and every run's voltages those of its own law evaluated alone; gain 1 is the compiled
    u_r = 0 law. A row given another law's gain would fail the comparison."""
    run = build_run(EXPERIMENT.with_scenario("uncertain-no-robust"))
    nominal, gains = run.controller.nominal, (1.0, 2.0, 0.5)

    def loops(cls):
        return [ClosedLoop(run.plant, cls(nominal, EXPERIMENT.law.kp, gain=g), run.trajectory,
                           run.q0) for g in gains]

    ScaledLaw.calls.clear()
    shared = simulate_loops(loops(ScaledLaw), DURATION, DT)
    assert ScaledLaw.calls == [3] * (4 * STEPS + 1)
    alone = simulate_loops(loops(AloneScaledLaw), DURATION, DT)
    for a, b in zip(shared, alone, strict=True):
        np.testing.assert_array_equal(a.voltage_command, b.voltage_command)
    [compiled] = simulate_loops([run.loop()], DURATION, DT)
    np.testing.assert_array_equal(shared[0].voltage_command, compiled.voltage_command)
    assert shared[1].metrics()["C_f_mm"] != shared[2].metrics()["C_f_mm"]
