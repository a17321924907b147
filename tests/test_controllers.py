"""The control laws against hand computations of eq. (8), (9), (11), (15)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import lcp_control as lc
from lcp_control.control import FEEDBACK_SIGNALS, Inputs
from lcp_control.experiment import scenarios


def reads(ctrl, state, p_hat=None) -> set[str]:
    """The signals the compiled law of ``ctrl`` uses: each signal in turn is replaced by NaN
    (all others given their value) and the law's voltage and state rate checked for NaN."""
    p_hat = np.empty(0) if p_hat is None else p_hat
    ctrl.prepare(np.array([state["t"]]))
    law = ctrl.compiled(lc.ElectricPlant(ctrl.nominal.robot, ctrl.nominal.motors))
    nv = ctrl.nominal.robot.nv
    values = {"x": state["x"], "q": state["q"], "x_dot": state.get("x_dot", np.zeros(3)),
              "q_dot": np.zeros(nv), "i": state.get("i", np.zeros(nv)),
              "di": state.get("di", np.zeros(nv))}
    used = set()
    for name in FEEDBACK_SIGNALS:
        signals = {k: (np.full_like(v, np.nan) if k == name else v) for k, v in values.items()}
        v, rate, *_ = law.evaluate(0, state["t"], state["xd"], state["xd_dot"],
                                   *(signals[k] for k in FEEDBACK_SIGNALS), p_hat)
        if not (np.all(np.isfinite(v)) and np.all(np.isfinite(rate))):
            used.add(name)
    return used


def _inputs(feedback, **signals):
    inputs = Inputs(tuple(feedback))
    for name, value in signals.items():
        setattr(inputs, name, value)
    return inputs


@pytest.fixture()
def state(scara):
    q = np.array([0.2, 1.1, 0.08])
    x = scara.tip_position(q)
    return {
        "q": q, "x": x, "xd": x + np.array([1e-3, -2e-3, 5e-4]),
        "xd_dot": np.array([0.05, 0.02, -0.01]), "t": 1.5,
    }


def test_legendre_law_matches_hand_computation(scara, scara_motors, state):
    nominal = lc.NominalModel(scara, scara_motors, jacobian_scale=0.5, k_r_scale=0.25)
    basis = lc.LegendreBasis(11, (0.0, 10.0))
    kp = np.diag([20.0, 25.0, 30.0])
    ctrl = lc.LegendreRobustLaw(nominal, basis, kp, gamma=1000.0, lam=1e-4, beta=0.3)
    p_hat = np.linspace(0.1, 0.6, 11)
    out = ctrl.voltage(_inputs(ctrl.feedback, **state), p_hat)
    v, rate = out.voltage, out.state_rate

    # by hand, with explicit inverses
    jhat = 0.5 * scara.task_jacobian(state["q"])
    krhat = 0.25 * scara_motors.k_b / scara_motors.gear
    err = state["xd"] - state["x"]
    v_nominal = np.diag(krhat) @ np.linalg.inv(jhat) @ (state["xd_dot"] + kp @ err)  # eq. (9)
    mu = err @ jhat @ np.linalg.inv(np.diag(krhat))  # μ = X̃ᵀ Ĵ K̂_r⁻¹
    tau = 2 * 1.5 / 10 - 1
    xi = np.polynomial.legendre.legvander([tau], 10)[0]
    eta = p_hat @ xi  # eq. (11)
    y = eta * mu  # ŷ = η̂ μᵀ
    u_r = y * eta / (np.linalg.norm(y) + 1e-4 * math.exp(-0.3 * 1.5))
    np.testing.assert_allclose(v, v_nominal + u_r, rtol=1e-10)
    np.testing.assert_allclose(rate, 1000.0 * np.linalg.norm(mu) * xi, rtol=1e-10)
    assert out.bound == pytest.approx(eta, rel=1e-12)
    assert out.robust_voltage == pytest.approx(np.linalg.norm(u_r), rel=1e-10)
    # The compiled law, offered NaN for every signal but X and q, stays finite: it reads X and
    # q only (the paper's reduced feedback); NaN in X poisons it.
    assert reads(ctrl, state, p_hat) == {"x", "q"}


def test_conventional_bound_matches_eq8(scara, scara_motors, state):
    nominal = lc.NominalModel(scara, scara_motors, jacobian_scale=0.5, k_r_scale=0.25)
    ctrl = lc.ConventionalRobustLaw(nominal, scara_motors, 20.0, disturbance_bound=0.2)
    i, di = np.array([0.1, -0.2, 0.05]), np.array([3.0, 1.0, -2.0])
    jac = scara.task_jacobian(state["q"])
    x_dot = jac @ np.array([0.1, -0.2, 0.01])
    inputs = _inputs(ctrl.feedback, **state, i=i, di=di, x_dot=x_dot)
    out = ctrl.voltage(inputs, np.empty(0))
    kr, krhat = scara_motors.k_r, 0.25 * scara_motors.k_r
    mismatch = np.diag(kr) @ np.linalg.inv(jac) - np.diag(krhat) @ np.linalg.inv(0.5 * jac)
    expected = (1.6 * np.linalg.norm(i) + 4.8e-3 * np.linalg.norm(di)
                + np.linalg.norm(mismatch, "fro") * np.linalg.norm(x_dot) + 0.2)
    assert out.bound == pytest.approx(expected, rel=1e-10)
    # The compiled law reads what eq. (8) and (9) use: X, q, Ẋ, I_a, İ_a, not q̇.
    assert reads(ctrl, {**state, "i": i, "di": di, "x_dot": x_dot}) == {
        "x", "q", "x_dot", "i", "di"}
    # With the spectral norm (the induced 2-norm, the largest singular value), by hand too; it
    # is smaller than Frobenius unless the mismatch has rank one.
    tight = lc.ConventionalRobustLaw(nominal, scara_motors, 20.0, disturbance_bound=0.2,
                                            matrix_norm="spectral")
    spectral = tight.voltage(inputs, np.empty(0)).bound
    assert spectral == pytest.approx(
        expected + (np.linalg.norm(mismatch, 2) - np.linalg.norm(mismatch, "fro"))
        * np.linalg.norm(x_dot), rel=1e-10)
    assert spectral < out.bound
    with pytest.raises(lc.ParameterError, match=r"matrix_norm='max': expected one of"):
        lc.ConventionalRobustLaw(nominal, scara_motors, matrix_norm="max")


def test_no_robust_law_is_eq9_without_ur(scara, scara_motors, state):
    nominal = lc.NominalModel(scara, scara_motors)
    ctrl = lc.TaskSpaceLaw(nominal, 20.0)
    out = ctrl.voltage(_inputs(ctrl.feedback, **state), np.empty(0))
    v = out.voltage
    assert out.state_rate.shape == (0,)
    assert math.isnan(out.bound) and math.isnan(out.robust_voltage)
    jac = scara.task_jacobian(state["q"])
    expected = scara_motors.k_r * np.linalg.solve(
        jac, state["xd_dot"] + 20.0 * (state["xd"] - state["x"])
    )
    np.testing.assert_allclose(v, expected, rtol=1e-10)


def test_undeclared_feedback_is_refused(scara, scara_motors, state):
    inputs = _inputs(("x", "q"), **state)
    with pytest.raises(lc.FeedbackError, match="reads 'i' but declares only"):
        inputs.i  # noqa: B018


def test_simulator_gives_only_declared_feedback(scara_plant, scara, scara_motors):
    seen = {}

    class Probe(lc.OneRunLaw):
        feedback = ("q",)

        def voltage(self, inputs, state):
            seen["q"] = inputs.q.copy()
            try:
                inputs.x  # noqa: B018
            except lc.FeedbackError:
                seen["x refused"] = True
            return np.zeros(3)

    traj = lc.Circle((0.45, 0.15, 0.37), 0.1, 5.0)
    lc.Simulator(scara_plant, Probe(), traj).simulate(0.01, 1e-3, np.array([0.1, 1.0, 0.1]))
    assert seen["x refused"]


@settings(max_examples=50, deadline=None)
@given(
    q=st.tuples(st.floats(-2.5, 2.5), st.floats(-2.6, 2.6), st.floats(0.0, 0.2)),
    err=st.tuples(*[st.floats(-1.0, 1.0)] * 3),
    p=st.floats(-1e3, 1e3),
    t=st.floats(0.0, 100.0),
)
def test_legendre_output_is_finite_for_finite_inputs(scara, scara_motors, q, err, p, t):
    nominal = lc.NominalModel(scara, scara_motors)
    ctrl = lc.LegendreRobustLaw(nominal, lc.LegendreBasis(11, (0, 10)), 20.0, beta=1.0)
    q = np.array(q)
    x = scara.tip_position(q)
    inputs = _inputs(ctrl.feedback, q=q, x=x, xd=x + np.array(err), xd_dot=np.zeros(3), t=t)
    out = ctrl.voltage(inputs, np.full(11, p))
    v, rate = out.voltage, out.state_rate
    assert rate.shape == (11,)
    assert np.all(np.isfinite(v)) and np.all(np.isfinite(rate))


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"gamma": 0.0}, "gamma=0.0: expected a finite number > 0"),
        ({"lam": -1.0}, "lambda=-1.0: expected a finite number > 0"),
        ({"beta": -0.1}, r"beta=-0.1: expected a finite number ≥ 0"),
        ({"kp": np.diag([1.0, -1.0, 1.0])}, "K_p is not positive definite"),
        ({"kp": [[1.0, 2.0, 0], [0, 1.0, 0], [0, 0, 1.0]]}, "K_p is not symmetric"),
        ({"kp": [1.0, 2.0]}, "K_p has 2 entries: expected 3"),
        ({"initial_coefficients": np.ones(3)}, "initial_coefficients: expected 11 finite"),
    ],
)
def test_bad_controller_parameters(scara, scara_motors, kwargs, message):
    nominal = lc.NominalModel(scara, scara_motors)
    with pytest.raises(lc.ParameterError, match=message):
        lc.LegendreRobustLaw(nominal, lc.LegendreBasis(11, (0, 10)), **kwargs)


def test_near_singular_jacobian_is_damped_and_flagged(scara, scara_motors):
    nominal = lc.NominalModel(scara, scara_motors)
    q = np.array([0.0, 1e-4, 0.1])  # arm stretched out: J loses rank
    jac = nominal.jacobian(q)
    qdot, singular = nominal.solve(jac, np.array([0.0, 0.01, 0.0]))
    assert singular and np.all(np.isfinite(qdot)) and np.linalg.norm(qdot) < 1e3
    _, singular = nominal.solve(nominal.jacobian(np.array([0.0, 1.2, 0.1])), np.ones(3))
    assert not singular


def test_simulator_sensors_match_independent_kinematics(scara_plant, scara):
    checks = []

    class Probe(lc.OneRunLaw):
        feedback = ("x", "q", "x_dot", "q_dot", "i", "di")

        def voltage(self, inputs, state):
            q, qd = inputs.q.copy(), inputs.q_dot.copy()
            checks.append((q, qd, inputs.x.copy(), inputs.x_dot.copy()))
            return np.array([3.0, -2.0, 1.0])

    traj = lc.Circle((0.45, 0.15, 0.37), 0.1, 5.0)
    lc.Simulator(scara_plant, Probe(), traj).simulate(0.05, 1e-3, np.array([0.1, 1.0, 0.1]))
    assert len(checks) > 100
    for q, qd, x, x_dot in checks[::17]:
        np.testing.assert_allclose(x, scara.tip_position(q), atol=1e-12)
        np.testing.assert_allclose(x_dot, scara.task_jacobian(q) @ qd, atol=1e-12)
    assert np.linalg.norm(checks[-1][3]) > 1e-4  # the arm moves, so Ẋ is really checked


@pytest.mark.parametrize(("jacobian_scale", "k_r_scale"), [(1.0, 1.0), (0.8, 0.7)])
def test_conventional_bound_bounds_the_lumped_uncertainty(jacobian_scale, k_r_scale):
    """η of eq. (8), as the simulated controller used it, is ≥ ‖F‖ of eq. (6)–(7) at every sample.

    F = v − K̂_b r̂⁻¹ Ĵ⁻¹ Ẋ is recomputed from the recorded voltage and joint state alone.
    """
    from lcp_control.experiment import scenarios

    run = scenarios.build_run(lc.Experiment().replace({"sim.duration": 2.0}))
    robot, motors = run.robot, run.plant.motors
    nominal = lc.NominalModel(robot, motors, jacobian_scale=jacobian_scale, k_r_scale=k_r_scale)
    ctrl = lc.ConventionalRobustLaw(nominal, motors, 20.0)
    res = lc.Simulator(run.plant, ctrl, run.trajectory).simulate(2.0, 2e-3, run.q0)
    lumped = np.array([
        np.linalg.norm(res.voltage[k] - nominal.k_r * np.linalg.solve(
            nominal.jacobian(res.q[k]), robot.task_jacobian(res.q[k]) @ res.q_dot[k]))
        for k in range(len(res.t))
    ])
    assert lumped.max() > 0.05  # a real uncertainty [V]
    assert np.all(res.bound >= lumped - 1e-8)


@pytest.mark.parametrize("value", [0.0, -1e-3, float("nan"), float("inf"), True])
def test_a_bad_singular_threshold_is_refused_by_name(value):
    robot = lc.load_robot("scara")
    with pytest.raises(lc.ParameterError, match=r"singular_threshold=.*expected a finite"):
        lc.NominalModel(robot, lc.MotorSet.for_robot(robot), singular_threshold=value)


def test_the_singular_threshold_is_recorded_with_the_controller():
    run = scenarios.build_run(lc.Experiment().replace({"sim.duration": 0.1}))
    assert scenarios.record(run, run.simulate())["controller_parameters"][
        "singular_threshold"] == run.controller.nominal.singular_threshold == 1e-2


# --- voltage() off the engine: the compiled law built once per parameters ------------------------
def _controllers(scara, scara_motors):
    """The three built-in laws, each on a nominal model of its own."""
    def nominal():
        return lc.NominalModel(scara, scara_motors, jacobian_scale=0.5, k_r_scale=0.25)

    return [
        lc.TaskSpaceLaw(nominal(), 20.0),
        lc.ConventionalRobustLaw(nominal(), scara_motors, 20.0, true_robot=scara,
                                        disturbance_bound=0.2, beta=0.3),
        lc.LegendreRobustLaw(nominal(), lc.LegendreBasis(5, (0.0, 10.0)), 20.0,
                                    gamma=1e3, beta=0.3),
    ]


def _all_inputs(ctrl, state, t):
    return _inputs(ctrl.feedback, t=t, xd=state["xd"], xd_dot=state["xd_dot"],
                   **{name: value for name, value in (
                       ("x", state["x"]), ("q", state["q"]), ("x_dot", np.full(3, 0.01)),
                       ("i", np.full(3, 0.1)), ("di", np.ones(3))) if name in ctrl.feedback})


def _fresh(ctrl, state, t, tick=0, at=None):
    """The voltages of a law built anew from the controller's spec: what voltage() gave before
    it kept its law (voltages, state rate, bound, ‖u_r‖, near_singular). ``tick`` is the index
    of ``t`` in the grid given to prepare (the compiled law's own argument), ``at`` the single
    time of an off-grid law."""
    law = lc._engine.CompiledLaw(ctrl._spec(None, at=at))
    inputs = _all_inputs(ctrl, state, t)
    signals = [getattr(inputs, n) if n in ctrl.feedback else None for n in FEEDBACK_SIGNALS]
    return law.evaluate(tick, t, inputs.xd, inputs.xd_dot, *signals,
                        np.linspace(0.1, 0.5, ctrl.state_size))


def _call(ctrl, state, t):
    """voltage() at ``inputs.t = t``: the prepared grid's row where t is on it, else at t."""
    out = ctrl.voltage(_all_inputs(ctrl, state, t), np.linspace(0.1, 0.5, ctrl.state_size))
    return out.voltage, out.state_rate, out.bound, out.robust_voltage, out.near_singular


def _same(a, b):
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x, y)


@pytest.fixture()
def builds(monkeypatch):
    """Counts the compiled laws built (lcp_control._engine.CompiledLaw constructions)."""
    made = []
    real = lc._engine.CompiledLaw

    def counting(spec):
        made.append(spec)
        return real(spec)

    monkeypatch.setattr(lc._engine, "CompiledLaw", counting)
    return made


def test_off_grid_voltages_reuse_one_compiled_law(scara, scara_motors, state, builds):
    """Called off a prepared grid, every built-in law builds its compiled law once for its
    parameters, and gives the voltages a law built anew gives, to the last bit. The laws whose
    spec does not depend on t keep one law for every t; the Legendre law tabulates ξ(t) in
    its spec, so it keeps the law of the last t it was called at."""
    for ctrl in _controllers(scara, scara_motors):
        builds.clear()
        first = [_call(ctrl, state, t) for t in (1.5, 1.5, 1.5)]
        assert len(builds) == 1, ctrl.label
        for out in first:
            _same(out, _fresh(ctrl, state, 1.5, at=1.5))
        builds.clear()
        for t in (0.2, 3.7, 8.1):
            _same(_call(ctrl, state, t), _fresh(ctrl, state, t, at=t))
            _same(_call(ctrl, state, t), _fresh(ctrl, state, t, at=t))
        per_time = isinstance(ctrl, lc.LegendreRobustLaw)
        assert len(builds) == (3 if per_time else 0) + 3 * 2  # + the laws _fresh built


def test_on_grid_voltages_reuse_one_law_until_prepared_again(scara, scara_motors, state, builds):
    for ctrl in _controllers(scara, scara_motors):
        ctrl.prepare(np.array([0.0, 0.5, 1.0, 1.5]))
        builds.clear()
        for tick, t in enumerate((0.0, 0.5, 1.0, 1.5)):
            _same(_call(ctrl, state, t), _fresh(ctrl, state, t, tick))
        assert len(builds) == 1 + 4
        ctrl.prepare(np.array([2.0, 2.5]))
        builds.clear()
        _call(ctrl, state, 2.5)
        _call(ctrl, state, 2.0)
        assert len(builds) == 1
        # a time off the prepared grid is evaluated at that time alone
        _same(_call(ctrl, state, 2.25), _fresh(ctrl, state, 2.25, at=2.25))


@pytest.mark.parametrize("change", ["kp", "kp in place", "lam", "nominal", "jacobian_scale"])
def test_a_changed_parameter_rebuilds_the_kept_law(scara, scara_motors, state, builds, change):
    """The kept law is rebuilt when a parameter it was built from changes, however it changes
    (an attribute set, an array changed in place, the nominal model's own fields), so a call
    never evaluates stale parameters."""
    for ctrl in _controllers(scara, scara_motors):
        before = _call(ctrl, state, 1.5)
        if change == "kp":
            ctrl.kp = 2.0 * ctrl.kp
        elif change == "kp in place":
            ctrl.kp[0, 0] = 35.0
        elif change == "lam":
            if not hasattr(ctrl, "lam"):
                continue
            ctrl.lam = 1e-2
        elif change == "nominal":
            ctrl.nominal = lc.NominalModel(scara, scara_motors)
        else:
            ctrl.nominal.jacobian_scale = 0.7
        builds.clear()
        after = _call(ctrl, state, 1.5)
        assert len(builds) == 1, (ctrl.label, change)
        _same(after, _fresh(ctrl, state, 1.5, at=1.5))
        assert not np.array_equal(after[0], before[0])  # the change reached the voltages
