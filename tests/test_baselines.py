"""The literature's baselines (lcp_control/control/baselines.py) against independent computations:
Pinocchio's CRBA and nonlinear effects for the computed torque, the closed form of the PI
current loop, the fixed bound's formula on both sides of its boundary layer, the Fourier law's
adaptation by hand, and each law tracking the SCARA circle on the exact model."""

from __future__ import annotations

import tomllib
from importlib import import_module
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from scipy.integrate import solve_ivp
from unit_keys import missing_units  # tests/unit_keys.py

import lcp_control as lc
from lcp_control.control import BatchInputs
from lcp_control.control.baselines import ComputedTorqueLaw, FixedBoundLaw, FunctionApproximationLaw
from lcp_control.experiment import scenarios

NO_ROBUST = lc.Experiment().with_scenario("no-robust")
KP = NO_ROBUST.law.kp  # K_p [1/s]


@pytest.fixture(scope="module")
def nominal():
    return scenarios.build_run(NO_ROBUST).controller.nominal


def inputs(law, **arrays) -> BatchInputs:
    out = BatchInputs(tuple(law.feedback) + tuple(law.provided))
    for name, value in arrays.items():
        setattr(out, name, np.asarray(value, dtype=float))
    return out


# --- computed torque --------------------------------------------------------------------------
def test_computed_torque_is_crba_times_acceleration_plus_nonlinear_effects(nominal):
    """τ = M̂ q̈ + ĥ with M̂ = D̂ + J_m/r², ĥ = C q̇ + G + B_m/r² q̇, from CRBA and NLE."""
    law = ComputedTorqueLaw(nominal, KP)
    model = nominal.robot.model
    data = model.createData()
    rng = np.random.default_rng(3)
    motors = nominal.motors
    for _ in range(5):
        q = pin.randomConfiguration(model)
        q_dot, q_ddot = rng.normal(size=model.nv), rng.normal(size=model.nv)
        mass = pin.crba(model, data, q)
        mass = np.triu(mass) + np.triu(mass, 1).T
        expected = (mass @ q_ddot + pin.nonLinearEffects(model, data, q, q_dot)
                    + motors.rotor_inertia / motors.gear**2 * q_ddot
                    + motors.damping / motors.gear**2 * q_dot)
        np.testing.assert_allclose(law.torque(q, q_dot, q_ddot), expected, rtol=1e-10,
                                   atol=1e-10)


def test_computed_torque_voltages_follow_the_cascade_by_hand(nominal):
    """q̈_ref = K_v(q̇_r − q̇), I_ref = τ/K̂_r (K_r = K_b/r: the joint torque per ampere),
    v = R̂ I_ref + K̂_r q̇ + K_P e + K_I ζ, dζ/dt = e, for a batch of two runs."""
    law = ComputedTorqueLaw(nominal, KP, speed_gain=80.0, current_kp=0.5, current_ki=30.0)
    model, rng = nominal.robot.model, np.random.default_rng(5)
    q = np.array([pin.randomConfiguration(model) for _ in range(2)])
    q_dot, rate, current, state = (rng.normal(size=(2, model.nv)) for _ in range(4))
    out = law.batch_voltage(0.0, inputs(law, q=q, q_dot=q_dot, rate_command=rate, i=current), state)
    for b in range(2):
        accel = 80.0 * (rate[b] - q_dot[b])
        tau = law.torque(q[b], q_dot[b], accel)
        i_ref = tau * nominal.motors.gear / nominal.motors.k_b  # r τ / K_b
        error = i_ref - current[b]
        volts = (nominal.motors.resistance * i_ref + nominal.k_r * q_dot[b] + 0.5 * error
                 + 30.0 * state[b])
        np.testing.assert_allclose(out.voltage[b], volts, rtol=1e-12)
        np.testing.assert_allclose(out.state_rate[b], error, rtol=1e-12)


@pytest.mark.parametrize("resistance_factor", [1.0, 1.25])
def test_pi_current_loop_reaches_its_reference_in_closed_form(nominal, resistance_factor):
    """A locked rotor (q̇ = 0) and a constant torque demand: e = I_ref − I_a obeys
    L ë + (R + K_P) ė + K_I e = 0 with e(0) = I_ref, ė(0) = −(R̂ + K_P) I_ref / L, and e → 0;
    with the true R = R̂·f the integral ends at ζ = (R − R̂) I_ref / K_I."""
    kp_i, ki_i = 0.8, 100.0
    law = ComputedTorqueLaw(nominal, KP, current_kp=kp_i, current_ki=ki_i)
    model, motors = nominal.robot.model, nominal.motors
    q = pin.neutral(model) + 0.3
    zero = np.zeros((1, model.nv))
    rate = np.array([[0.2, -0.1, 0.05]])  # q̈_ref = K_v q̇_r: a constant torque demand
    r_hat, inductance = motors.resistance, motors.inductance
    r_true = resistance_factor * r_hat
    i_ref = law.torque(q, zero[0], law.speed_gain * rate[0]) / nominal.k_r
    assert np.all(np.abs(i_ref) > 1e-3)

    def rates(t, y):
        current, zeta = y[: model.nv], y[model.nv:]
        out = law.batch_voltage(t, inputs(law, q=q[None], q_dot=zero, rate_command=rate,
                                     i=current[None]), zeta[None])
        return np.concatenate([(out.voltage[0] - r_true * current) / inductance,
                               out.state_rate[0]])

    times = np.array([0.002, 0.01, 0.05, 0.5])
    sol = solve_ivp(rates, (0.0, times[-1]), np.zeros(2 * model.nv), t_eval=times,
                    method="LSODA", rtol=1e-10, atol=1e-12)
    error = i_ref[:, None] - sol.y[: model.nv]
    if resistance_factor == 1.0:  # the closed form of the second-order error
        for j in range(model.nv):
            s1, s2 = np.roots([inductance[j], r_hat[j] + kp_i, ki_i])
            e0, de0 = i_ref[j], -(r_hat[j] + kp_i) * i_ref[j] / inductance[j]
            a = (de0 - s2 * e0) / (s1 - s2)
            closed = a * np.exp(s1 * times) + (e0 - a) * np.exp(s2 * times)
            np.testing.assert_allclose(error[j], closed, rtol=1e-6, atol=1e-9 * abs(e0))
    np.testing.assert_allclose(error[:, -1], 0.0, atol=1e-6 * np.max(np.abs(i_ref)))
    np.testing.assert_allclose(sol.y[model.nv:, -1], (r_true - r_hat) * i_ref / ki_i,
                               rtol=1e-4, atol=1e-9)


# --- fixed bound ------------------------------------------------------------------------------
def test_fixed_bound_is_rho_times_the_vector_saturation_of_mu(nominal):
    law = FixedBoundLaw(nominal, KP, rho=2.0, epsilon=1e-5)
    assert FixedBoundLaw(nominal, KP, rho=4.0, lam=2e-4).epsilon == pytest.approx(5e-5)
    direction = np.array([3.0, -4.0, 12.0]) / 13.0
    inside, outside = 0.3e-5 * direction, 7e-5 * direction
    # every component inside ε, the norm outside: per-component saturation would not clip it
    mixed = np.array([0.8e-5, 0.8e-5, 0.0])
    mu = np.array([inside, outside, mixed])
    rate = np.random.default_rng(1).normal(size=(3, 3))
    out = law.batch_voltage(0.0, inputs(law, mu=mu, rate_command=rate), np.zeros((3, 0)))
    expected = np.array([2.0 * inside / 1e-5, 2.0 * direction,
                         2.0 * mixed / np.linalg.norm(mixed)])
    np.testing.assert_allclose(out.voltage - nominal.k_r * rate, expected, rtol=1e-12)
    np.testing.assert_allclose(out.robust_voltage, [0.6, 2.0, 2.0], rtol=1e-12)
    assert out.bound == 2.0
    big = np.array([[2e-5, 0.0, 0.0]])  # on the edge: outside, ‖u_r‖ = ρ exactly
    assert np.linalg.norm(law.robust_term(big)) == pytest.approx(2.0, rel=1e-15)


# --- function approximation -------------------------------------------------------------------
def test_fourier_weights_adapt_as_gamma_z_mu_and_compensate(nominal):
    law = FunctionApproximationLaw(nominal, KP, fourier_terms=5, fundamental_period=4.0,
                                   gamma=123.0)
    t, w = 1.3, 2.0 * np.pi / 4.0
    z = np.array([1.0, np.cos(w * t), np.sin(w * t), np.cos(2 * w * t), np.sin(2 * w * t)])
    np.testing.assert_allclose(law.basis(t), z, rtol=1e-14)
    rng = np.random.default_rng(2)
    state, mu, rate = rng.normal(size=(2, 15)), rng.normal(size=(2, 3)), rng.normal(size=(2, 3))
    out = law.batch_voltage(t, inputs(law, mu=mu, rate_command=rate), state)
    for b in range(2):
        weights = state[b].reshape(5, 3)  # Ŵ: row k, term k of every joint
        by_hand = np.array([[123.0 * z[k] * mu[b, j] for j in range(3)] for k in range(5)])
        np.testing.assert_allclose(out.state_rate[b].reshape(5, 3), by_hand, rtol=1e-13)
        estimate = np.array([weights[:, j] @ z for j in range(3)])
        np.testing.assert_allclose(out.voltage[b], nominal.k_r * rate[b] + estimate, rtol=1e-12)
    assert law.state_size == 15 and not law.initial_state().any()


# --- the laws on the circle -------------------------------------------------------------------
def test_each_baseline_beats_the_uncompensated_law_on_the_exact_model():
    """On the exact model every baseline adds compensation to the same outer loop as u_r = 0
    (q̇_r = Ĵ⁻¹(Ẋ_d + K_p X̃)), so each must track the circle better than the u_r = 0 law
    (0.174 mm) and within 0.15 mm, below the Legendre law's 0.151 mm; a wrong sign, current
    convention or gain blows that up by orders of magnitude."""
    nominal, kp = scenarios.build_run(NO_ROBUST).controller.nominal, KP
    laws = [FunctionApproximationLaw(nominal, kp, fundamental_period=NO_ROBUST.path.period),
            ComputedTorqueLaw(nominal, kp),
            FixedBoundLaw(nominal, kp, rho=1.0)]
    results = lc.simulate_batch([NO_ROBUST] * (1 + len(laws)), laws=[None, *laws])
    reference, *rows = (r.summary() for r in results)
    for law, row in zip(laws, rows, strict=True):
        assert row["diverged"] is None, law.label
        assert row["C_f_mm"] < min(reference["C_f_mm"], 0.15), (law.label, row["C_f_mm"])
        assert max(row["saturation_fraction"]) == 0.0, law.label


def test_every_parameter_says_its_unit(nominal):
    for law in (FunctionApproximationLaw(nominal), FixedBoundLaw(nominal),
                ComputedTorqueLaw(nominal)):
        assert not missing_units({"controller_parameters": law.describe()}), law.label
        assert law.describe()["controller"] == law.label


def test_entry_points_name_the_classes():
    pyproject = Path(__file__).parent.parent / "pyproject.toml"
    group = tomllib.loads(pyproject.read_text())["project"]["entry-points"]["lcp_control.laws"]
    expected = {"fixed-bound": FixedBoundLaw, "function-approximation": FunctionApproximationLaw,
                "computed-torque": ComputedTorqueLaw}
    assert set(group) >= set(expected)
    for name, cls in expected.items():
        module, _, attribute = group[name].partition(":")
        assert getattr(import_module(module), attribute) is cls
