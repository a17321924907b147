"""Uncertainty that is not a scalar gain, the scenario grid, and the leakage extensions of the
adaptation law, against finite differences, hand computations of eq. (8) and closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import lcp_control as lc
from lcp_control.control import Inputs
from lcp_control.experiment import scenarios

Q = np.array([0.2, 1.1, 0.08])


# --- the kinematic error -------------------------------------------------------------------------
def test_perturbed_kinematics_jacobian_is_the_derivative_of_its_tip(scara, scara_motors):
    """Ĵ of the nominal model with wrong link lengths is the derivative of that model's own tip
    position (central differences), and it is not a multiple of the true J."""
    wrong = scara.with_link_errors(0.1)
    nominal = lc.NominalModel(wrong, scara_motors)
    jac = nominal.jacobian(Q)
    h = 1e-6
    columns = [(wrong.tip_position(Q + h * e) - wrong.tip_position(Q - h * e)) / (2 * h)
               for e in np.eye(3)]
    np.testing.assert_allclose(jac, np.array(columns).T, rtol=0, atol=1e-8)
    true = scara.task_jacobian(Q)
    # not a scale of J: the shoulder's column turns, and the columns change length unequally
    turn = math.degrees(abs(math.atan2(jac[1, 0], jac[0, 0]) - math.atan2(true[1, 0], true[0, 0])))
    assert turn > 2.0
    stretch = np.linalg.norm(jac[:2, :2], axis=0) / np.linalg.norm(true[:2, :2], axis=0)
    assert stretch[1] == pytest.approx(0.9) and abs(stretch[0] - stretch[1]) > 0.05
    # the lengths are off by +10 %, −10 %, +10 % link after link
    lengths = [np.linalg.norm(m.jointPlacements[2].translation) for m in (scara.model, wrong.model)]
    assert lengths[1] == pytest.approx(1.1 * lengths[0])
    lengths = [np.linalg.norm(m.jointPlacements[3].translation) for m in (scara.model, wrong.model)]
    assert lengths[1] == pytest.approx(0.9 * lengths[0])


def test_conventional_bound_with_other_kinematics_inverts_the_true_jacobian(scara, scara_motors):
    wrong = scara.with_link_errors(0.1)
    nominal = lc.NominalModel(wrong, scara_motors)
    ctrl = lc.ConventionalRobustLaw(nominal, scara_motors, 20.0, true_robot=scara,
                                           disturbance_bound=0.3)
    x = scara.tip_position(Q)
    i, di, x_dot = np.array([0.1, -0.2, 0.05]), np.array([3.0, 1.0, -2.0]), np.array(
        [0.02, -0.05, 0.01])
    inputs = Inputs(ctrl.feedback)
    inputs.t = 0.5
    inputs.xd, inputs.xd_dot = x + np.array([1e-3, 0, 0]), np.zeros(3)
    inputs.x, inputs.q, inputs.x_dot, inputs.i, inputs.di = x, Q, x_dot, i, di
    out = ctrl.voltage(inputs, np.empty(0))
    k_r = scara_motors.k_r
    mismatch = (np.diag(k_r) @ np.linalg.inv(scara.task_jacobian(Q))
                - np.diag(k_r) @ np.linalg.inv(nominal.jacobian(Q)))
    expected = (1.6 * np.linalg.norm(i) + 4.8e-3 * np.linalg.norm(di)
                + np.linalg.norm(mismatch, "fro") * np.linalg.norm(x_dot) + 0.3)
    assert out.bound == pytest.approx(expected, rel=1e-10)
    assert np.linalg.norm(mismatch) > 0.1  # the kinematic error is in the bound


def _bound(ctrl, robot):
    """η of eq. (8) that ``ctrl`` gives at Q (off its grid), with fixed I_a, İ_a, Ẋ."""
    inputs = Inputs(ctrl.feedback)
    inputs.t = 0.5
    x = robot.tip_position(Q)
    inputs.xd, inputs.xd_dot = x + np.array([1e-3, 0, 0]), np.zeros(3)
    inputs.x, inputs.q = x, Q
    inputs.x_dot, inputs.i, inputs.di = np.array([0.02, -0.05, 0.01]), np.full(3, 0.1), np.ones(3)
    return ctrl.voltage(inputs, np.empty(0)).bound


def _hand_bound(k_r_true, jac_true, k_r_hat, jac_hat):
    mismatch = np.diag(k_r_true) @ np.linalg.inv(jac_true) - np.diag(k_r_hat) @ np.linalg.inv(
        jac_hat)
    return (1.6 * np.linalg.norm(np.full(3, 0.1)) + 4.8e-3 * np.linalg.norm(np.ones(3))
            + np.linalg.norm(mismatch, "fro") * np.linalg.norm([0.02, -0.05, 0.01]))


def test_a_true_jacobian_scale_with_a_true_robot_of_other_kinematics_is_refused(scara,
                                                                                 scara_motors):
    """The bound takes J from a true robot of other kinematics, so a true_jacobian_scale ≠ 1
    beside it used to be dropped without a word; it is refused, naming both fields, also when
    set after construction."""
    nominal = lc.NominalModel(scara.with_link_errors(0.1), scara_motors)
    words = r"true_jacobian_scale=0\.8 with true_robot='scara', whose kinematics differ"
    with pytest.raises(lc.ParameterError, match=words):
        lc.ConventionalRobustLaw(nominal, scara_motors, true_robot=scara,
                                        true_jacobian_scale=0.8)
    ctrl = lc.ConventionalRobustLaw(nominal, scara_motors, true_robot=scara)
    ctrl.true_jacobian_scale = 0.8
    with pytest.raises(lc.ParameterError, match=words):
        _bound(ctrl, scara)
    with pytest.raises(lc.ParameterError, match=words):
        ctrl.compiled(lc.ElectricPlant(scara, scara_motors))


def test_jacobian_scales_reach_the_bound_whenever_they_can_apply(scara, scara_motors):
    """Ĵ's scale applies with other true kinematics too (Ĵ = 0.5 J of the wrong arm), and
    true_jacobian_scale applies with the nominal robot's kinematics (J = 0.8 J of the arm)."""
    wrong = scara.with_link_errors(0.1)
    k_r = scara_motors.k_r
    ctrl = lc.ConventionalRobustLaw(lc.NominalModel(wrong, scara_motors, jacobian_scale=0.5),
                                           scara_motors, true_robot=scara)
    expected = _hand_bound(k_r, scara.task_jacobian(Q), k_r, 0.5 * wrong.task_jacobian(Q))
    assert _bound(ctrl, scara) == pytest.approx(expected, rel=1e-10)
    for true_robot in (None, scara):  # the nominal kinematics: the true robot changes nothing
        ctrl = lc.ConventionalRobustLaw(lc.NominalModel(scara, scara_motors),
                                               scara_motors, true_robot=true_robot,
                                               true_jacobian_scale=0.8)
        expected = _hand_bound(k_r, 0.8 * scara.task_jacobian(Q), k_r, scara.task_jacobian(Q))
        assert _bound(ctrl, scara) == pytest.approx(expected, rel=1e-10)


# --- the grid ------------------------------------------------------------------------------------
@pytest.mark.parametrize("scenario", scenarios.ALL_SCENARIOS)
def test_grid_builds_each_model_and_law(short_experiment, scenario):
    experiment = short_experiment.with_scenario(scenario)
    run = scenarios.build_run(experiment, check_path=False)
    model, law = scenarios.scenario_parts(scenario)
    controller = run.controller
    kind = {"legendre": lc.LegendreRobustLaw, "no-robust": lc.TaskSpaceLaw,
            "conventional": lc.ConventionalRobustLaw}[law]
    assert type(controller) is kind
    nominal = controller.nominal
    true_k_r = run.plant.motors.k_r
    expected_scale = {"exact": 1.0, "uncertain": 0.5, "kinematic": 1.0, "motor": 1.0}[model]
    assert nominal.jacobian_scale == expected_scale
    factors = {"exact": np.ones(3), "uncertain": np.full(3, 0.25), "kinematic": np.ones(3),
               "motor": np.array([0.6, 1.4, 1.0])}[model]
    np.testing.assert_allclose(nominal.k_r, factors * true_k_r, rtol=1e-15)
    same = lc.model.model_spec.same_kinematics(nominal.spec, run.plant.spec)
    assert same == (model != "kinematic")
    if law == "conventional":
        assert (controller._true_body() is not None) == (model == "kinematic")
    result = run.simulate()
    assert result.diverged is None


def test_default_study_is_the_full_grid():
    assert {scenarios.scenario_parts(s) for s in scenarios.SCENARIOS} == {
        (m, law) for m in ("exact", "uncertain") for law in scenarios.LAWS}


def test_initial_offset_starts_the_arm_off_the_path():
    run = scenarios.build_run(lc.Experiment().replace({"sim.duration": 0.2,
                                                       "start.offset": 0.02}))
    start = run.trajectory.sample(np.array([0.0]))[0][0]
    np.testing.assert_allclose(run.robot.tip_position(run.q0) - start, [0.02, 0, 0], atol=1e-9)
    result = run.simulate()
    assert result.error[0] == pytest.approx(0.02, rel=1e-6)
    assert result.error[-1] < 2e-3  # the law pulls the error in


# --- leakage -------------------------------------------------------------------------------------
def _law_rate(leakage: str, *, gain=0.0, bound=np.inf, offset=None):
    """P̂ ↦ dP̂/dt of the compiled law with one constant basis function (m = 1), the arm at Q and
    X_d − X = offset (so ‖μ‖ is constant), and that ‖μ‖."""
    offset = np.zeros(3) if offset is None else offset
    scara = lc.load_robot("scara")
    motors = lc.MotorSet.for_robot(scara)
    nominal = lc.NominalModel(scara, motors)
    basis = lc.LegendreBasis(1, (0.0, 10.0))
    ctrl = lc.LegendreRobustLaw(nominal, basis, 20.0, gamma=3e4, leakage=leakage,
                                       leakage_gain=gain, projection_bound=bound,
                                       initial_coefficients=np.zeros(1))
    x = scara.tip_position(Q)
    mu = np.linalg.norm(scara.task_jacobian(Q).T @ offset / motors.k_r)
    xi = float(basis.values(0.0)[0])

    def rate(t, p):
        inputs = Inputs(ctrl.feedback)
        inputs.t = float(t)
        inputs.xd, inputs.xd_dot = x + offset, np.zeros(3)
        inputs.x, inputs.q = x, Q
        return ctrl.voltage(inputs, np.asarray(p, dtype=float)).state_rate

    return rate, mu, xi, ctrl.gamma


def _solve(rate, p0, t):
    return solve_ivp(rate, (0, t[-1]), [p0], t_eval=t, rtol=1e-11, atol=1e-13).y[0]


T = np.linspace(0.0, 2.0, 21)


def test_sigma_modification_closed_form():
    sigma, p0 = 1.5, 0.8
    rate, _, _, _ = _law_rate("sigma", gain=sigma)  # μ = 0: pure decay
    np.testing.assert_allclose(_solve(rate, p0, T), p0 * np.exp(-sigma * T), rtol=1e-8)
    rate, mu, xi, gamma = _law_rate("sigma", gain=sigma, offset=np.array([2e-3, 0, 0]))
    assert mu > 0
    p_inf = gamma * mu * xi / sigma
    np.testing.assert_allclose(_solve(rate, p0, T), p_inf + (p0 - p_inf) * np.exp(-sigma * T),
                               rtol=1e-8)


def test_e_modification_closed_form():
    sigma, p0 = 1e4, 0.8  # ‖μ‖ ≈ 7e-5 for a 2 mm error: σ_e‖μ‖ ≈ 0.7 /s
    rate, _, _, _ = _law_rate("e-mod", gain=sigma)  # μ = 0: no adaptation, no leakage
    np.testing.assert_allclose(_solve(rate, p0, T), p0, rtol=1e-12)
    rate, mu, xi, gamma = _law_rate("e-mod", gain=sigma, offset=np.array([2e-3, 0, 0]))
    p_inf = gamma * xi / sigma
    decay = np.exp(-sigma * mu * T)
    np.testing.assert_allclose(_solve(rate, p0, T), p_inf + (p0 - p_inf) * decay, rtol=1e-8)
    assert mu * T[-1] * sigma > 0.1  # the leakage term acts over the interval


def test_projection_closed_form():
    bound, p0 = 1.0, 0.2
    rate, _, _, _ = _law_rate("projection", bound=bound)
    np.testing.assert_allclose(_solve(rate, p0, T), p0, rtol=1e-12)
    rate, mu, xi, gamma = _law_rate("projection", bound=bound, offset=np.array([2e-3, 0, 0]))
    slope = gamma * mu * xi
    assert 0 < (bound - p0) / slope < T[-1]  # the bound is reached within the interval
    expected = np.minimum(p0 + slope * T, bound)
    np.testing.assert_allclose(_solve(rate, p0, T), expected, rtol=1e-6, atol=1e-6)
    assert rate(0.0, [bound])[0] == 0.0 and rate(0.0, [0.5])[0] == pytest.approx(slope)


def test_leakage_parameters_are_checked():
    nominal = lc.NominalModel(lc.load_robot("scara"), lc.MotorSet.for_robot(lc.load_robot("scara")))
    basis = lc.LegendreBasis(3, (0.0, 1.0))
    with pytest.raises(lc.ParameterError, match="leakage='leaky'"):
        lc.LegendreRobustLaw(nominal, basis, leakage="leaky")
    with pytest.raises(lc.ParameterError, match="leakage_gain"):
        lc.LegendreRobustLaw(nominal, basis, leakage="sigma")
    with pytest.raises(lc.ParameterError, match="outside the set"):
        lc.LegendreRobustLaw(nominal, basis, leakage="projection", projection_bound=1e-4)
    with pytest.raises(lc.ParameterError, match="projection_bound"):
        scenarios.build_run(lc.Experiment().replace({"law.leakage": "projection"}))
    assert math.isinf(lc.LegendreRobustLaw(nominal, basis).projection_bound)


@pytest.mark.parametrize("rate", [None, 500.0])
def test_projection_keeps_the_coefficients_on_the_ball_in_a_run(rate):
    """A run whose P̂ reaches the bound (uncertain model, γ = 10⁵): ‖P̂‖ never exceeds P_max,
    continuous-time or sampled (a step along the sphere would otherwise leave it by O(step²))."""
    experiment = lc.Experiment(sampling=None if rate is None else lc.Sampling(rate)).replace({
        "sim.duration": 3.0, "law.gamma": 1e5, "law.leakage": "projection",
        "law.projection_bound": 3.0})
    result = lc.simulate(experiment.with_scenario("uncertain"))
    norms = np.linalg.norm(result.coefficients, axis=1)
    assert norms.max() <= 3.0 * (1 + 1e-12)
    assert norms.max() > 3.0 * (1 - 1e-6)  # the bound was reached
