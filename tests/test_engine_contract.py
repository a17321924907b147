"""What any closed-loop engine must do, checked through the public API only.

These tests use nothing but ``Simulator(plant, controller, trajectory).simulate(duration, dt, q0)``,
the arrays of :class:`~lcp_control.SimulationResult`, laws written on
:class:`~lcp_control.OneRunLaw` (``feedback``, ``state_size``, ``prepare(times)``,
``voltage(inputs, state)`` returning the voltages or a :class:`~lcp_control.LawOutput` with the
state rate) and a built-in law's ``voltage(inputs, state)``, so they hold for any integrator
behind that interface:

* the stage times ``inputs.t`` the law sees, the grid handed to ``prepare``, and the built-in
  law evaluated at a prepared time giving the recorded command;
* the order of convergence of the closed loop, with a controller state and with İ_a feedback;
* the response to a voltage disturbance φ(t) of eq. (4) against a closed-form solution.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from scipy.linalg import expm

import lcp_control as lc
from lcp_control.core.time_grid import tick_times
from lcp_control.experiment import scenarios

CIRCLE = lc.Circle((0.45, 0.15, 0.37), 0.1, 5.0)
Q0 = np.array([0.1, 1.0, 0.1])
#: Joint set-point of the test controllers below (inside the SCARA's limits).
Q_REF = np.array([0.4, 0.7, 0.15])


def _final_state(result: lc.SimulationResult) -> np.ndarray:
    """(q, q̇, I_a, controller state) at the last sample, as one vector."""
    return np.concatenate([result.q[-1], result.q_dot[-1], result.current[-1],
                           result.law_state[-1]])


def _halving_ratios(errors: list[float]) -> list[float]:
    return [errors[k] / errors[k + 1] for k in range(len(errors) - 1)]


# --- the stage-time grid ---------------------------------------------------------------------
class _Recorder(lc.OneRunLaw):
    """Records every call: (t, X_d) and the grid ``prepare`` was given."""

    feedback = ("q",)

    def __init__(self) -> None:
        super().__init__()
        self.grids: list[np.ndarray] = []
        self.calls: list[tuple[float, np.ndarray]] = []

    def prepare(self, times: np.ndarray) -> None:
        assert not self.calls, "prepare must come before the first voltage call"
        self.grids.append(np.array(times, dtype=float))

    def voltage(self, inputs, state):
        self.calls.append((inputs.t, np.array(inputs.xd, dtype=float)))
        return 2.0 * (Q_REF - inputs.q)


@pytest.mark.parametrize("t0", [0.0, 0.37])
def test_the_law_sees_the_stage_ticks_times_and_prepare_gets_their_grid(scara_plant, t0):
    """``inputs.t`` is, at every call, the time of the stage's tick on the grid ``prepare`` was
    given, t0 + tick·h/2, in the tick pattern 2k, 2k + 1, 2k + 1, 2k + 2 of step k.

    One RK4 step from t_k = t0 + k h evaluates the controller at t_k, t_k + h/2 (twice) and
    t_k + h; the run ends with one evaluation at the last sample (the recorded command).
    ``prepare`` gets the grid (one entry per stage tick, time_grid.tick_times) once, before any
    call, and X_d handed to the controller is the trajectory at the call's time.
    """
    dt, steps = 1e-3, 40
    ctrl = _Recorder()
    result = lc.Simulator(scara_plant, ctrl, CIRCLE).simulate(steps * dt, dt, Q0, t0=t0)
    [times] = ctrl.grids
    t = np.array([c[0] for c in ctrl.calls])

    assert times.shape == (2 * steps + 1,)
    np.testing.assert_array_equal(times, tick_times(t0, dt, 0, steps))
    ticks = np.array([2 * k + offset for k in range(steps) for offset in (0, 1, 1, 2)]
                     + [2 * steps])
    assert t.shape == (4 * steps + 1,)
    np.testing.assert_array_equal(t, times[ticks])  # to the last bit

    expected = [t0 + k * dt + offset for k in range(steps) for offset in (0, dt / 2, dt / 2, dt)]
    expected.append(t0 + steps * dt)
    np.testing.assert_allclose(t, expected, rtol=0, atol=1e-12)
    np.testing.assert_allclose(result.t, t0 + dt * np.arange(steps + 1), rtol=0, atol=1e-12)

    xd_at_calls = np.array([c[1] for c in ctrl.calls])
    xd, _ = CIRCLE.sample(t)
    np.testing.assert_allclose(xd_at_calls, xd[:, scara_plant.robot.task_axes], atol=1e-12)


def test_every_time_the_law_is_evaluated_at_is_on_the_grid_given_to_prepare(scara_plant):
    """``prepare`` is given "every time the law will be evaluated at", and a built-in law's
    ``voltage(inputs, state)`` reads its tabulated ξ(t) only where ``inputs.t`` is on that grid
    exactly (elsewhere it evaluates ξ at t alone): so each ``inputs.t`` must be a grid entry
    to the last bit, midpoints and fourth stages included."""
    dt, steps = 2e-3, 40
    ctrl = _Recorder()
    lc.Simulator(scara_plant, ctrl, CIRCLE).simulate(steps * dt, dt, Q0)
    [times] = ctrl.grids
    t = np.array([c[0] for c in ctrl.calls])
    off = t[~np.isin(t, times)]
    assert off.size == 0, (f"{off.size} of {t.size} evaluation times are off the grid: "
                           f"{off[:4].tolist()}")


def test_a_built_in_law_at_a_prepared_time_gives_the_recorded_command(monkeypatch,
                                                                      short_experiment):
    """The compiled run's recorded command at every sample is, to the last bit, the built-in
    law's ``voltage(inputs, state)`` at that sample's t (a time of the grid the run prepared it
    on) on the recorded X, q, X_d, Ẋ_d and P̂; and the law reads its prepared table there: no
    compiled law is built per call (an off-grid t builds one for that t)."""
    built: list[dict] = []
    real = lc._engine.CompiledLaw

    def counting(spec):
        built.append(spec)
        return real(spec)

    for scenario in ("nominal", "uncertain"):  # the Legendre law: ξ(t) is tabulated
        run = scenarios.build_run(short_experiment.with_scenario(scenario))
        result = run.simulate()
        law, axes = run.controller, result.task_axes
        assert law.feedback == ("x", "q")
        built.clear()
        monkeypatch.setattr(lc._engine, "CompiledLaw", counting)
        for k in range(len(result.t)):
            inputs = lc.Inputs(law.feedback)
            inputs.t = float(result.t[k])
            inputs.xd, inputs.xd_dot = result.xd[k, axes], result.xd_dot[k, axes]
            inputs.x, inputs.q = result.x[k, axes], result.q[k]
            out = law.voltage(inputs, result.law_state[k])
            np.testing.assert_array_equal(out.voltage, result.voltage_command[k])
            assert out.state_rate.shape == (law.state_size,)
        monkeypatch.undo()
        assert len(built) <= 1, scenario  # the law of the prepared grid, built once


# --- order of convergence --------------------------------------------------------------------
class _IntegralControl(lc.OneRunLaw):
    """Joint-space PI voltage law with the integral as a controller state s [V].

    v = 30 (q_ref − q) − 2 q̇ + s,  ṡ = 40 (q_ref − q): smooth, and far from saturation.
    """

    feedback = ("q", "q_dot")

    @property
    def state_size(self) -> int:
        return 3

    def voltage(self, inputs, state):
        error = Q_REF - inputs.q
        return lc.LawOutput(30.0 * error - 2.0 * inputs.q_dot + state, state_rate=40.0 * error)


def test_closed_loop_with_a_controller_state_is_fourth_order(scara_plant):
    """Halving dt divides the error in (q, q̇, I_a, s) against dt = 31 µs by ≈ 16."""
    def final(dt: float) -> np.ndarray:
        return _final_state(lc.Simulator(scara_plant, _IntegralControl(), CIRCLE)
                            .simulate(0.2, dt, Q0))

    reference = final(0.2 / 6400)
    finals = [final(dt) for dt in (1e-3, 5e-4, 2.5e-4)]
    ratios = _halving_ratios([np.linalg.norm(f - reference) for f in finals])
    assert all(12.0 < r < 20.0 for r in ratios), ratios
    assert np.linalg.norm(finals[0][9:]) > 1.0  # the state s really moved [V]


def test_legendre_law_with_its_coefficient_state_is_fourth_order(short_experiment):
    """The paper's law, P̂ included in the error: ≈ 16× per halving of dt (0.2 s run)."""
    experiment = short_experiment

    def run(dt: float) -> lc.SimulationResult:
        result = lc.simulate(experiment.replace({"sim.dt": dt}))
        assert not np.any(result.saturation)  # a smooth closed loop
        return result

    reference = _final_state(run(0.2 / 6400))
    results = [run(dt) for dt in (1e-3, 5e-4, 2.5e-4)]
    ratios = _halving_ratios([np.linalg.norm(_final_state(r) - reference) for r in results])
    assert all(12.0 < r < 20.0 for r in ratios), ratios
    p_hat = results[0].coefficients
    assert p_hat.shape[1] == 11 and np.linalg.norm(p_hat[-1] - p_hat[0]) > 1e-3  # P̂ adapts


#: Share c of the inductive drop L İ_a that the current-derivative law below feeds forward.
_DI_GAIN = 0.3


def _joint_pd(inputs) -> np.ndarray:
    """u = 30 (q_r(t) − q) − 2 q̇ [V], q_r = q_ref + 0.1 sin(2π 5 t): İ_a never settles."""
    reference = Q_REF + 0.1 * np.sin(10.0 * np.pi * inputs.t)
    return 30.0 * (reference - inputs.q) - 2.0 * inputs.q_dot


class _CurrentDerivativeControl(lc.OneRunLaw):
    """v = u + c L İ_a: the law reads the İ_a that its own voltage causes."""

    feedback = ("q", "q_dot", "di")

    def __init__(self, inductance: np.ndarray) -> None:
        super().__init__()
        self.inductance = inductance

    def voltage(self, inputs, state):
        return _joint_pd(inputs) + _DI_GAIN * self.inductance * inputs.di


class _LoopSolved(lc.OneRunLaw):
    """The same law with its algebraic loop solved by hand, so it needs no İ_a.

    From L İ_a = v − R I_a − K_b r⁻¹ q̇ (eq. 4, φ = 0) and v = u + c L İ_a:
    v = (u − c (R I_a + K_b r⁻¹ q̇)) / (1 − c).
    """

    feedback = ("q", "q_dot", "i")

    def __init__(self, motors: lc.MotorSet, gain: float) -> None:
        super().__init__()
        self.motors, self.gain = motors, gain

    def voltage(self, inputs, state):
        back = self.motors.resistance * inputs.i + self.motors.k_r * inputs.q_dot
        return (_joint_pd(inputs) - self.gain * back) / (1.0 - self.gain)


def test_current_derivative_feedback_converges_at_first_order(scara_plant):
    """A law reading İ_a converges to the solution of its algebraic loop, at first order.

    An ideal İ_a at a stage depends on the voltage being computed there, so the engine hands
    the controller the İ_a of the previous stage. Inside one RK4 step the stages at t + h/2
    and t + h then see İ_a from h/2 earlier: an O(h) error in those stage voltages, weighted
    by 1/3 + 1/6 in the RK4 sum, which makes the local error O(h²) and the global error O(h).
    Measured (0.2 s run, dt = 1, 0.5, 0.25 ms, against the loop-solved law at dt = 10 µs,
    which agrees with dt = 20 µs to 1e-13): the error halves with dt (ratios 2.08 and 2.04),
    first order, not RK4's fourth; dropping the İ_a term moves the final state 400 times
    farther than the lag does at 0.25 ms. Asserted: every halving divides the error by more than 1.6
    (order > 0.68) and the limit is the loop-solved law, so a stale, zero or wrongly signed
    İ_a fails, while an engine that resolves the loop more accurately still passes.
    """
    motors = scara_plant.motors

    def final(controller: lc.Law, dt: float) -> np.ndarray:
        return _final_state(lc.Simulator(scara_plant, controller, CIRCLE).simulate(0.2, dt, Q0))

    reference = final(_LoopSolved(motors, _DI_GAIN), 1e-5)
    finals = [final(_CurrentDerivativeControl(motors.inductance), dt)
              for dt in (1e-3, 5e-4, 2.5e-4)]
    errors = [np.linalg.norm(f - reference) for f in finals]
    assert all(r > 1.6 for r in _halving_ratios(errors)), errors
    # The İ_a term matters: without it (c = 0) the run ends far from the reference.
    without = final(_LoopSolved(motors, 0.0), 1e-5)
    assert np.linalg.norm(without - reference) > 100 * errors[-1]


# --- a disturbance against a closed-form solution --------------------------------------------
#: Link of the 1-DOF arm: 2 kg, centre of mass 0.3 m from a vertical joint axis.
_LINK = pin.Inertia(2.0, np.array([0.3, 0.0, 0.0]), np.diag([0.01, 0.02, 0.03]))
_KP, _KD = 200.0, 10.0  # the holding law v = −K_p q − K_d q̇ [V/rad, V·s/rad]


def _turntable() -> lc.Robot:
    """One revolute joint about the vertical z axis: gravity does no work on it."""
    model = pin.Model()
    model.name = "turntable"
    joint = model.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "yaw")
    model.appendBodyToJoint(joint, _LINK, pin.SE3.Identity())
    model.addBodyFrame("link", joint, pin.SE3.Identity(), 0)
    model.addFrame(pin.Frame("tip", joint, model.getFrameId("link"),
                             pin.SE3(np.eye(3), np.array([0.5, 0.0, 0.0])),
                             pin.FrameType.OP_FRAME))
    model.lowerPositionLimit[:] = -np.pi
    model.upperPositionLimit[:] = np.pi
    return lc.Robot(model, "tip", axes="x")


class _Hold(lc.OneRunLaw):
    feedback = ("q", "q_dot")

    def voltage(self, inputs, state):
        return -_KP * inputs.q - _KD * inputs.q_dot


def _closed_loop_matrix(motors: lc.MotorSet) -> np.ndarray:
    """A of ż = A z + b φ for z = (q, q̇, I_a), by hand from eq. (2) and (4).

    J q̈ = (K_b/r) I_a − (B_m/r²) q̇ with J = I_zz + m ℓ² + J_m/r² (link inertia about the axis,
    Steiner's term, reflected rotor inertia); L İ_a = v − φ − R I_a − (K_b/r) q̇, v = −K_p q −
    K_d q̇; b = (0, 0, −1/L).
    """
    [m] = motors.motors
    inertia = 0.03 + 2.0 * 0.3**2 + m.rotor_inertia / m.gear**2
    k_r, damping = m.k_b / m.gear, m.damping / m.gear**2
    L, R = m.inductance, m.resistance  # noqa: N806 (the paper's symbols)
    return np.array([
        [0.0, 1.0, 0.0],
        [0.0, -damping / inertia, k_r / inertia],
        [-_KP / L, -(_KD + k_r) / L, -R / L],
    ])


def test_sinusoidal_disturbance_matches_the_closed_form_response():
    """φ(t) = a sin ωt on a held turntable: (q, q̇, I_a) against the exact linear response.

    The closed loop is linear, ż = A z + b φ, z(0) = 0, so
    z(t) = a Im[(iωI − A)⁻¹ (e^{iωt} I − e^{At}) b] (a matrix exponential, no integrator).
    """
    robot = _turntable()
    motors = lc.MotorSet([lc.PAPER_MOTOR])
    amplitude, omega = 5.0, 2 * np.pi * 3.0
    plant = lc.ElectricPlant(robot, motors,
                             disturbance=lambda t: np.array([amplitude * np.sin(omega * t)]))
    result = lc.Simulator(plant, _Hold(), CIRCLE).simulate(1.0, 2e-4, np.zeros(1))

    a = _closed_loop_matrix(motors)
    assert np.all(np.linalg.eigvals(a).real < 0)
    b = np.array([0.0, 0.0, -1.0 / lc.PAPER_MOTOR.inductance])
    resolvent = np.linalg.inv(1j * omega * np.eye(3) - a)
    exact = np.array([amplitude * (resolvent @ ((np.exp(1j * omega * t) * np.eye(3)
                                                 - expm(a * t)) @ b)).imag
                      for t in result.t[::50]])
    simulated = np.column_stack([result.q, result.q_dot, result.current])[::50]
    scale = np.max(np.abs(exact), axis=0)
    assert np.all(scale > [1e-3, 1e-2, 1e-2])  # the disturbance really moves the arm
    np.testing.assert_allclose(simulated / scale, exact / scale, rtol=0, atol=1e-7)
    assert np.max(np.abs(result.voltage_command)) < lc.PAPER_MOTOR.v_max  # no saturation


def test_constant_disturbance_is_held_off_by_the_proportional_term():
    """A constant φ₀: at rest q̇ = 0 forces I_a = 0 (eq. 2), so v = φ₀ and q → −φ₀ / K_p (eq. 4).

    The transient is the exact step response z(t) = A⁻¹ (e^{At} − I) b φ₀.
    """
    robot = _turntable()
    motors = lc.MotorSet([lc.PAPER_MOTOR])
    phi = 3.0
    plant = lc.ElectricPlant(robot, motors, disturbance=lambda t: np.array([phi]))
    result = lc.Simulator(plant, _Hold(), CIRCLE).simulate(3.0, 2e-4, np.zeros(1))

    a = _closed_loop_matrix(motors)
    b = np.array([0.0, 0.0, -1.0 / lc.PAPER_MOTOR.inductance])
    for k in (25, 500, 2500, len(result.t) - 1):
        exact = np.linalg.solve(a, (expm(a * result.t[k]) - np.eye(3)) @ b) * phi
        np.testing.assert_allclose([result.q[k, 0], result.q_dot[k, 0], result.current[k, 0]],
                                   exact, rtol=1e-6, atol=1e-9)
    assert result.q[-1, 0] == pytest.approx(-phi / _KP, rel=1e-4)
    assert abs(result.current[-1, 0]) < 1e-4 and abs(result.q_dot[-1, 0]) < 1e-4
    np.testing.assert_allclose(result.voltage[-1], [phi], rtol=1e-4)
