"""Closed-loop behaviour of the paper's experiment (short runs) and the integrator's convergence."""

from __future__ import annotations

import numpy as np
import pytest
from custom_laws import OpenLoopVoltage  # tests/custom_laws.py
from feedback_probe import Reading  # tests/feedback_probe.py

import lcp_control as lc
from lcp_control.experiment import scenarios

SHORT = lc.Experiment().replace({"sim.duration": 2.0})


@pytest.fixture(scope="module")
def recorded_runs():
    """Each scenario's 2 s run, and the feedback signals its law read while running (a law
    in Python at every stage: several seconds, so its users are marked slow)."""
    out = {}
    for scenario in scenarios.SCENARIOS:
        run = scenarios.build_run(SHORT.with_scenario(scenario))
        law = Reading(run.controller)
        result = lc.Simulator(run.plant, law, run.trajectory).simulate(SHORT.sim.duration,
                                                                   SHORT.sim.dt, run.q0)
        out[scenario] = (result, law.read)
    return out


@pytest.fixture(scope="module")
def short_runs(recorded_runs):
    return {scenario: result for scenario, (result, _) in recorded_runs.items()}


@pytest.mark.slow
def test_nominal_law_tracks_the_circle(short_runs):
    res = short_runs["nominal"]
    assert res.metrics()["final_error_mm"] < 1.0
    # the command, before the drive clips it to ±40 V, stays inside the limit
    assert np.max(np.abs(res.voltage_command)) < 40.0 and not np.any(res.saturation)
    assert np.all(np.isfinite(res.coefficients))


# The paper's claim: the Legendre law (eq. 9–19) and u_r = 0 need X and q only; the conventional
# bound of eq. (8) needs Ẋ, I_a and İ_a as well.
PAPER_FEEDBACK = {
    "nominal": {"x", "q"},
    "uncertain": {"x", "q"},
    "no-robust": {"x", "q"},
    "conventional": {"x", "q", "x_dot", "i", "di"},
}


@pytest.mark.parametrize("scenario", sorted(PAPER_FEEDBACK))
@pytest.mark.slow
def test_each_law_reads_the_feedback_the_paper_gives_it(recorded_runs, scenario):
    """What the law read in closed loop (run through the Python adapter) is the paper's set; and
    what the compiled engine handed the compiled law in closed loop, as recorded at every
    sample (a sensor bias of 1 nm on X turns the recording on), is that set, finite, with every
    other signal NaN. Which declared signals each law's arithmetic uses is shown in
    test_controllers by poisoning each with NaN."""
    _, read = recorded_runs[scenario]
    assert read == PAPER_FEEDBACK[scenario]
    short = SHORT.replace({"sim.duration": 0.1, "sensing.x.bias": 1e-9})
    run = scenarios.build_run(short.with_scenario(scenario))
    seen = run.simulate().measured  # signals that were NaN at every sample are left out
    assert set(seen) == PAPER_FEEDBACK[scenario]
    assert all(np.all(np.isfinite(values)) for values in seen.values())


@pytest.mark.slow
def test_uncertainty_raises_cost_but_stays_bounded(short_runs):
    nominal, uncertain = short_runs["nominal"].metrics(), short_runs["uncertain"].metrics()
    assert uncertain["C_f_mm"] > nominal["C_f_mm"]
    assert uncertain["final_error_mm"] < 5.0


@pytest.mark.slow
def test_robust_term_lowers_cost(short_runs):
    assert short_runs["no-robust"].metrics()["C_f_mm"] > short_runs["nominal"].metrics()["C_f_mm"]


@pytest.mark.slow
def test_conventional_bound_is_recorded_at_every_sample(short_runs):
    """η of eq. (8) is 0 at rest (I_a = İ_a = Ẋ = 0, φ̄ = 0) and positive once the arm moves."""
    bound = short_runs["conventional"].bound
    assert bound[0] == 0.0 and np.all(np.isfinite(bound)) and np.all(bound[1:] > 0)


def test_rk4_step_is_converged():
    """C_f at the default dt agrees with dt/4 within 1 % (the issue's convergence criterion)."""
    coarse = lc.simulate(SHORT)
    fine = lc.simulate(SHORT.replace({"sim.dt": SHORT.sim.dt / 4}))
    assert coarse.metrics()["C_f_mm"] == pytest.approx(fine.metrics()["C_f_mm"], rel=1e-2)


def test_rk4_is_fourth_order_on_the_plant():
    """Halving dt divides the final-state error by ≈ 16 (open loop, constant voltage)."""
    robot = lc.load_robot("scara")
    plant = lc.ElectricPlant(robot, lc.MotorSet.for_robot(robot))

    traj = lc.Circle((0.45, 0.15, 0.37), 0.1, 5.0)
    q0 = np.array([0.1, 1.0, 0.1])
    volts = [5.0, -3.0, 1.0]
    finals = [lc.Simulator(plant, OpenLoopVoltage(volts), traj).simulate(0.2, dt, q0).q[-1]
              for dt in (1e-3, 5e-4, 2.5e-4)]
    ratio = np.linalg.norm(finals[0] - finals[1]) / np.linalg.norm(finals[1] - finals[2])
    assert 12.0 < ratio < 20.0


def test_same_seed_is_bit_identical_and_seed_matters():
    a = lc.simulate(SHORT.replace({"sim.duration": 0.5}))
    b = lc.simulate(SHORT.replace({"sim.duration": 0.5}))
    c = lc.simulate(SHORT.replace({"sim.duration": 0.5, "law.seed": 7}))
    np.testing.assert_array_equal(a.voltage, b.voltage)
    np.testing.assert_array_equal(a.coefficients, b.coefficients)
    assert not np.array_equal(a.coefficients[0], c.coefficients[0])


def test_divergence_stops_with_time_and_partial_result(scara_plant):
    """A non-finite voltage stops the run at the first stage that returns it (t > 0.05 s first
    at the midpoint 0.0505 s of the step from 0.05 s), names the law, and keeps the samples
    before: t = 0 … 0.05 s, all at 0 V."""

    class Runaway(lc.OneRunLaw):
        feedback = ()
        label = "runaway"

        def voltage(self, inputs, state):
            return np.array([1e9, 0.0, np.nan]) if inputs.t > 0.05 else np.zeros(3)

    traj = lc.Circle((0.45, 0.15, 0.37), 0.1, 5.0)
    message = r"diverged at t = 0\.0505 s: non-finite voltage of the law 'runaway'"
    with pytest.raises(lc.SimulationDivergedError, match=message) as info:
        lc.Simulator(scara_plant, Runaway(), traj).simulate(1.0, 1e-3, np.array([0.1, 1.0, 0.1]))
    partial = info.value.result
    assert "dt too large" in str(info.value)
    np.testing.assert_allclose(partial.t, np.arange(51) * 1e-3, rtol=0, atol=1e-15)
    assert np.all(partial.voltage_command == 0.0) and np.all(np.isfinite(partial.q))


@pytest.mark.parametrize(
    ("dt", "duration", "message"),
    [
        (0.0, 1.0, "dt=0.0: expected a finite time step > 0"),
        (-1e-3, 1.0, "dt=-0.001: expected a finite time step > 0"),
        (1e-3, 0.0, "duration=0.0: expected a finite duration > 0"),
        (0.05, 1.0, "too large for the motors: the electrical time constant L/R is 3 ms"),
        (7e-4, 1.0, r"duration=1.0 s is not a whole number of steps dt=0.0007 s \(1428.57\)"),
    ],
)
def test_bad_step_and_duration(scara_plant, dt, duration, message):
    traj = lc.Circle((0.45, 0.15, 0.37), 0.1, 5.0)
    ctrl = lc.TaskSpaceLaw(
        lc.NominalModel(scara_plant.robot, scara_plant.motors), 20.0
    )
    with pytest.raises(lc.ParameterError, match=message):
        lc.Simulator(scara_plant, ctrl, traj).simulate(duration, dt, np.array([0.1, 1.0, 0.1]))


def test_unreachable_path_is_reported_before_simulating():
    bad = lc.Experiment().replace({"path.center": (1.2, 0.0, 0.37)})
    with pytest.raises(lc.TrajectoryError, match=r"not reachable by 'scara'.*mm away"):
        scenarios.build_run(bad)


def test_unknown_scenario_lists_names():
    with pytest.raises(lc.LcpError, match=r"Scenario 'robust' does not exist.*'no-robust'"):
        scenarios.build_run(SHORT.with_scenario("robust"))


@pytest.mark.slow
def test_paper_relations_on_the_full_study(paper_study_rows):
    """The relations the paper reports, on the default 10 s study, for every member of each
    cell's start-perturbation ensemble (lcp_control.study.ensemble): a relation must not hang
    on the digits of one chaotic run (≈ 15 s of CPU)."""
    rows = paper_study_rows

    def low(name, key="C_f_mm"):
        return rows[name]["ensemble"][key]["min"]

    def high(name, key="C_f_mm"):
        return rows[name]["ensemble"][key]["max"]

    sizes = [rows[f"nominal-legendre-{m}"]["C_f_mm"] for m in scenarios.PAPER_TERMS]
    assert (max(sizes) - min(sizes)) / min(sizes) <= 0.01  # flat over 11–19 terms
    assert low("uncertain-legendre-11") > high("nominal-legendre-11")
    assert low("no-robust") > 1.1 * high("nominal-legendre-11")  # u_r = 0 is clearly worse
    for name in ("nominal-legendre-11", "uncertain-legendre-11"):
        assert high(name, "final_error_mm") < 1.0
    # the full grid: under the uncertain model u_r is what keeps the error small, and the
    # conventional bound, which then covers the model error, drives the motors into saturation
    assert low("uncertain-no-robust") > 5 * high("uncertain-legendre-11")
    assert low("uncertain-conventional", "max_abs_voltage_command_V") > 200.0
    assert max(rows["uncertain-conventional"]["saturation_fraction"]) > 0.5
    # only the saturating cell is chaotic; its range holds its own run and brackets the median
    assert {name for name, row in rows.items() if row["chaotic"]} == {"uncertain-conventional"}
    chaotic = rows["uncertain-conventional"]["ensemble"]["C_f_mm"]
    assert chaotic["min"] <= rows["uncertain-conventional"]["C_f_mm"] <= chaotic["max"]
    assert chaotic["min"] < chaotic["median"] < chaotic["max"]
    assert chaotic["max"] - chaotic["min"] > 5e-5  # moves by more than its printed digits
    for name, row in rows.items():
        if name != "uncertain-conventional":
            assert row["saturation_fraction"] == [0.0, 0.0, 0.0]  # no command beyond ±40 V
            spread = row["ensemble"]["C_f_mm"]
            assert spread["max"] - spread["min"] <= 5e-5  # the printed digits hold
        # P̂ [V] of the Legendre laws; the laws without a state report an empty one, unitless
        key = "max_abs_coefficient_V" if row["uses_basis"] else "max_abs_state_1"
        assert row[key] < 100.0 and (row["uses_basis"] or row[key] == 0.0)


def test_initial_configuration_outside_limits_is_refused(scara_plant):
    traj = lc.Circle((0.45, 0.15, 0.37), 0.1, 5.0)
    ctrl = lc.TaskSpaceLaw(lc.NominalModel(scara_plant.robot, scara_plant.motors), 20.0)
    with pytest.raises(lc.ParameterError, match=r"q0\[2\] = 0.3 is outside the joint limits"):
        lc.Simulator(scara_plant, ctrl, traj).simulate(1.0, 1e-3, np.array([0.1, 1.0, 0.3]))


@pytest.mark.slow
def test_path_leaving_the_workspace_is_reported_before_simulating():
    # starts 0.67 m from the axis (reachable), swings out to 0.78 m > 0.7 m reach
    bad = lc.Experiment().replace({"path.center": (0.2, 0.45, 0.37), "path.radius": 0.3,
                                   "start.guess": (0.5, 0.5, 0.1)})
    with pytest.raises(lc.TrajectoryError, match=r"leaves the workspace of 'scara': at t = .* mm"):
        scenarios.build_run(bad)


def test_coarse_step_warns_with_the_reason(scara_plant):
    """The warning names the reason and points at the caller's line, not the toolkit's."""
    traj = lc.Circle((0.45, 0.15, 0.37), 0.1, 5.0)
    ctrl = lc.TaskSpaceLaw(lc.NominalModel(scara_plant.robot, scara_plant.motors), 20.0)
    match = r"dt=0.004 s is coarse against the electrical time"
    with pytest.warns(UserWarning, match=match) as seen:
        lc.Simulator(scara_plant, ctrl, traj).simulate(0.1, 4e-3, np.array([0.1, 1.0, 0.1]))
    assert seen[0].filename == __file__
    with pytest.warns(UserWarning, match=match) as seen:
        scenarios.build_run(SHORT.replace({"sim.dt": 4e-3}))
    assert seen[0].filename == __file__


def test_voltage_saturation_is_counted_per_joint(scara_plant):
    class Push(lc.OneRunLaw):
        feedback = ()

        def voltage(self, inputs, state):
            return np.array([60.0, 10.0, 0.0]) if inputs.t < 0.05 else np.zeros(3)

    traj = lc.Circle((0.45, 0.15, 0.37), 0.1, 5.0)
    res = lc.Simulator(scara_plant, Push(), traj).simulate(0.1, 1e-3, np.array([0.1, 1.0, 0.1]))
    sat = res.summary()["saturation_fraction"]
    assert sat[0] == pytest.approx(0.5, abs=0.02) and sat[1] == 0.0


def test_the_drive_clamps_the_commanded_voltage_at_its_limit(scara_plant):
    """The plant's İ_a under a command beyond ±v_max equals İ_a at ±v_max exactly, and differs
    from it just inside the limit: the drive, not the recorder, saturates."""
    q, qdot, current = np.array([0.1, 1.0, 0.1]), np.array([0.2, -0.1, 0.05]), np.full(3, 0.1)
    v_max = scara_plant.v_max
    for sign in (1.0, -1.0):
        _, _, at_limit = scara_plant.derivative(q, qdot, current, sign * v_max)
        _, _, beyond = scara_plant.derivative(q, qdot, current, sign * 3.0 * v_max)
        _, _, inside = scara_plant.derivative(q, qdot, current, sign * 0.99 * v_max)
        np.testing.assert_array_equal(beyond, at_limit)
        assert np.all(np.abs(inside - at_limit) > 0)
        # İ_a = (v − R I − K_b r⁻¹ q̇)/L at the limit (eq. 4), by hand
        m = scara_plant.motors
        expected = (sign * v_max - m.resistance * current - m.k_r * qdot) / m.inductance
        np.testing.assert_allclose(at_limit, expected, rtol=1e-12)
