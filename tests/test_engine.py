"""The compiled engine against Pinocchio and against itself: rebuilt models, batches = solo runs,
threads, divergence inside a batch, the Python-controller adapter, perturbed plants."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from custom_laws import NaNAfter  # tests/custom_laws.py

import lcp_control as lc
from lcp_control.core.linalg import damped_solve
from lcp_control.experiment import scenarios
from lcp_control.model.variations import VariationSpec, perturbed_motors, perturbed_robot
from lcp_control.sim.engine import ClosedLoop, simulate_loops

ARRAYS = ("q", "q_dot", "current", "voltage_command", "law_state", "x", "bound",
          "robust_voltage", "near_singular")


def _random_state(robot, rng):
    q = pin.randomConfiguration(robot.model, np.maximum(robot.lower_limits, -3.0),
                                np.minimum(robot.upper_limits, 3.0))
    return q, rng.normal(size=robot.nv), rng.normal(size=robot.nv), rng.normal(size=robot.nv) * 10


@pytest.mark.parametrize("name", ["scara", "ur5", "panda", "kinova"])
def test_compiled_plant_is_pinocchio(name):
    """ABA with the rotor armature, the motor circuit and the tip position of the rebuilt model
    equal Pinocchio's on the Python model (kinova has continuous joints, nq ≠ nv). The tip
    position is the one the engine records at the first sample of a run started at q."""
    robot = lc.load_robot(name)
    motors = lc.MotorSet.for_robot(robot)
    plant = lc.ElectricPlant(robot, motors)
    rng = np.random.default_rng(1)
    model = pin.Model(robot.model)
    model.armature = motors.armature
    data = model.createData()
    for _ in range(5):
        q, qdot, current, volts = _random_state(robot, rng)
        _, qddot, di = plant.derivative(q, qdot, current, volts)
        tau = motors.k_r * current - (motors.joint_damping + robot.model.damping) * qdot
        np.testing.assert_allclose(qddot, pin.aba(model, data, q, qdot, tau), rtol=1e-10,
                                   atol=1e-10)
        applied = np.clip(volts, -motors.v_max, motors.v_max)
        back_emf = motors.k_r * qdot
        expected_di = (applied - motors.resistance * current - back_emf) / motors.inductance
        np.testing.assert_allclose(di, expected_di, rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(_recorded_tip(plant, q), robot.tip_position(q), atol=1e-14)


def _recorded_tip(plant, q):
    """X the compiled loop records at t = 0 for a run started at q (one step of u_r = 0)."""
    controller = lc.TaskSpaceLaw(lc.NominalModel(plant.robot, plant.motors))
    path = lc.Circle(plant.robot.tip_position(q), 0.01, 1.0)
    [result] = simulate_loops([ClosedLoop(plant, controller, path, q)], 1e-4, 1e-4)
    return result.x[0]


def _loops(experiment, robot, cases):
    loops = []
    for scenario, changes in cases:
        run = scenarios.build_run(experiment.replace(changes).with_scenario(scenario),
                                  robot=robot)
        loops.append(ClosedLoop(run.plant, run.controller, run.trajectory, run.q0))
    return loops


CASES = [
    ("nominal", {"law.seed": 3}),
    ("uncertain", {"law.terms": 5, "law.basis": "chebyshev"}),
    ("conventional", {"law.kp": 15.0}),
    ("no-robust", {}),
    ("nominal", {"law.basis": "fourier", "law.gamma": 1e4}),
]


def test_each_run_of_a_batch_equals_the_same_run_alone(scara):
    """Runs differing in scenario, basis kind and size, gains and seeds share one batch (and
    two threads) without touching each other's state."""
    experiment = lc.Experiment().replace({"sim.duration": 0.4})
    dt = experiment.sim.dt
    batch = simulate_loops(_loops(experiment, scara, CASES), 0.4, dt, threads=2)
    for loop, together in zip(_loops(experiment, scara, CASES), batch, strict=True):
        [alone] = simulate_loops([loop], 0.4, dt)
        for name in ARRAYS:
            np.testing.assert_allclose(getattr(together, name), getattr(alone, name),
                                       rtol=1e-12, atol=0, err_msg=name)
    # the cases really differ: the batch is not five copies of one run
    costs = [r.metrics()["C_f_mm"] for r in batch]
    assert len({round(c, 9) for c in costs}) == len(costs)


def test_recorded_x_is_the_forward_kinematics_of_recorded_q(short_experiment, scara):
    run = scenarios.build_run(short_experiment, robot=scara)
    result = run.simulate()
    for k in (0, 37, len(result.t) - 1):
        np.testing.assert_allclose(result.x[k], scara.tip_position(result.q[k]), atol=1e-15)


def test_a_diverged_run_keeps_its_samples_and_the_batch_goes_on(scara):
    experiment = lc.Experiment().replace({"sim.duration": 0.5})
    dt = experiment.sim.dt
    good = _loops(experiment, scara, [("nominal", {})])[0]
    bad = ClosedLoop(good.plant, NaNAfter(0.1005), good.trajectory, good.q0)
    [r_good, r_bad] = simulate_loops([good, bad], 0.5, dt)
    assert r_good.diverged is None and len(r_good.t) == 251
    # the first NaN voltage is returned at the stage t = 0.101 s of the step from 0.100 s: the
    # run stops there, at once, naming the law; its samples up to 0.100 s are kept, all finite
    assert r_bad.diverged == ("simulation diverged at t = 0.101 s: non-finite voltage of the "
                              "law 'NaN after t_bad'")
    np.testing.assert_allclose(r_bad.t, np.arange(51) * dt, rtol=0, atol=1e-15)
    assert np.all(np.isfinite(r_bad.q)) and np.all(np.isfinite(r_bad.current))
    [alone] = simulate_loops([good], 0.5, dt)
    np.testing.assert_array_equal(r_good.q, alone.q)
    match = "t = 0.101 s: non-finite voltage of the law 'NaN after t_bad'"
    with pytest.raises(lc.SimulationDivergedError, match=match) as info:
        lc.Simulator(bad.plant, bad.controller, bad.trajectory).simulate(0.5, dt, good.q0)
    assert len(info.value.result.t) == len(r_bad.t)


class _Wrapped(lc.OneRunLaw):
    """A controller written in Python for one run: it delegates to a built-in law's voltage."""

    def __init__(self, inner):
        super().__init__()
        self.inner = inner
        self.feedback = inner.feedback
        self.calls = 0

    @property
    def state_size(self):
        return self.inner.state_size

    def initial_state(self):
        return self.inner.initial_state()

    def prepare(self, times):
        self.inner.prepare(times)

    def voltage(self, inputs, state):
        self.calls += 1
        return self.inner.voltage(inputs, state)


@pytest.mark.parametrize("scenario", ["uncertain", "conventional"])
def test_adapter_plumbing_gives_a_wrapped_compiled_law_its_own_run(short_experiment, scara,
                                                                    scenario):
    """Plumbing, not physics: the adapter hands a Python controller the declared feedback at
    every stage, the stage time t (the wrapped law looks it up in the grid given to prepare)
    and its own state, takes back the state rate the law returns, and uses the
    same integrator. The controller here wraps the compiled law, so the runs agree; the laws'
    arithmetic is checked against hand computations in test_controllers."""
    experiment = short_experiment.with_scenario(scenario)
    run = scenarios.build_run(experiment, robot=scara)
    compiled = run.simulate()
    wrapped = _Wrapped(run.controller)
    python = lc.Simulator(run.plant, wrapped, run.trajectory).simulate(0.2, experiment.sim.dt,
                                                                  run.q0)
    assert wrapped.calls == 4 * 100 + 1  # every RK4 stage of 100 steps, and the last sample
    for name in ARRAYS:
        np.testing.assert_allclose(getattr(python, name), getattr(compiled, name), rtol=1e-12,
                                   atol=1e-15, err_msg=name)


def test_perturbed_masses_reach_the_compiled_plant(scara):
    """The plant of a drawn run simulates a Pinocchio model with exactly the drawn masses and
    payload: its ABA equals that of a fresh model built from the URDF and changed by hand."""
    spec = VariationSpec.parse(["mass=30%", "payload=0.5:1", "R=10%", "k_b=5%"])
    draws = spec.draw(scara, seed=7, index=2)
    true_robot = perturbed_robot(scara, draws["mass"], draws["payload"])
    motors = lc.MotorSet.for_robot(scara)
    true_motors = perturbed_motors(motors, draws)
    plant = lc.ElectricPlant(true_robot, true_motors)

    fresh = lc.load_robot("scara").model
    for j in range(1, fresh.njoints):
        body = fresh.inertias[j]
        f = draws["mass"][j - 1]
        fresh.inertias[j] = pin.Inertia(body.mass * f, body.lever, body.inertia * f)
    tip = fresh.frames[scara.tip_id]
    fresh.inertias[tip.parentJoint] += pin.Inertia(draws["payload"], tip.placement.translation,
                                                   np.zeros((3, 3)))
    fresh.armature = true_motors.armature
    data = fresh.createData()
    assert pin.computeTotalMass(fresh) == pytest.approx(
        sum(scara.model.inertias[j].mass * draws["mass"][j - 1]
            for j in range(1, fresh.njoints)) + draws["payload"], rel=1e-14)
    np.testing.assert_allclose(true_motors.resistance, motors.resistance * draws["R"])
    rng = np.random.default_rng(0)
    for _ in range(3):
        q, qdot, current, volts = _random_state(scara, rng)
        _, qddot, di = plant.derivative(q, qdot, current, volts)
        tau = true_motors.k_r * current - true_motors.joint_damping * qdot
        np.testing.assert_allclose(qddot, pin.aba(fresh, data, q, qdot, tau), rtol=1e-10)
        # and it is not the nominal plant's
        _, nominal_qddot, _ = lc.ElectricPlant(scara, motors).derivative(q, qdot, current,
                                                                             volts)
        assert not np.allclose(qddot, nominal_qddot, rtol=1e-3)


def test_damped_solve_exact_damped_and_flagged():
    rng = np.random.default_rng(3)
    square = rng.normal(size=(3, 3))
    w = rng.normal(size=3)
    x, near = damped_solve(square, w, 1e-3, 1e-6)
    np.testing.assert_allclose(square @ x, w, rtol=1e-12)
    assert not near
    singular = np.array([[1.0, 0, 0], [0, 1e-5, 0], [0, 0, 1.0]])
    x, near = damped_solve(singular, w, 1e-3, 1e-2)
    np.testing.assert_allclose(x, singular.T @ np.linalg.solve(singular @ singular.T
                                                               + 1e-6 * np.eye(3), w), rtol=1e-12)
    assert near
    wide = rng.normal(size=(3, 7))  # redundant: minimum-norm damped solution
    x, near = damped_solve(wide, w, 1e-3, 1e-2)
    np.testing.assert_allclose(x, wide.T @ np.linalg.solve(wide @ wide.T + 1e-6 * np.eye(3), w),
                               rtol=1e-12)
    assert not near


@pytest.mark.parametrize(
    ("words", "message"),
    [
        (["inertia=10%"], "unknown parameter 'inertia'"),
        (["mass=-5%"], "negative spread"),
        (["mass=100%"], "would make a mass or inertia ≤ 0"),
        (["R=normal:40%"], "would make the motors' R ≤ 0"),
        (["payload=2:1"], "expected 0 ≤ LO ≤ HI"),
        (["payload=normal:0.1:0.1"], "negative payload"),
        (["mass"], "expected NAME=SPREAD"),
    ],
)
def test_bad_variation_specs_name_the_parameter(words, message):
    with pytest.raises(lc.ParameterError, match=message):
        VariationSpec.parse(words)


def test_draws_are_per_run_streams(scara):
    """Run i's draw depends on (seed, i) only, and the spreads hold their ranges."""
    spec = VariationSpec.parse(["mass=20%", "L=normal:5%", "payload=0:1"])
    a = spec.draw(scara, 4, 10)
    b = spec.draw(scara, 4, 10)
    c = spec.draw(scara, 4, 11)
    np.testing.assert_array_equal(a["mass"], b["mass"])
    assert not np.allclose(a["mass"], c["mass"])
    many = np.array([spec.draw(scara, 0, i)["mass"] for i in range(400)])
    assert many.min() >= 0.8 and many.max() <= 1.2
    assert abs(many.mean() - 1.0) < 0.01  # uniform on [0.8, 1.2]: σ of the mean ≈ 0.0033
    normal = np.array([spec.draw(scara, 0, i)["L"] for i in range(400)]).ravel()
    assert np.all(np.abs(normal - 1.0) <= 0.15 + 1e-12)
    assert np.std(normal) == pytest.approx(0.05 * 0.986, rel=0.1)  # truncated at 3σ


@pytest.mark.parametrize(
    ("phi", "message"),
    [
        (lambda t: np.zeros(2), r"returned shape \(2,\): expected \(3,\)"),
        (lambda t: np.full(3, np.nan if t > 0.05 else 0.0), "not finite at t = 0.051 s"),
    ],
)
def test_a_bad_disturbance_is_named_before_the_run(scara, phi, message):
    run = scenarios.build_run(lc.Experiment().replace({"sim.duration": 0.1}), robot=scara)
    plant = lc.ElectricPlant(scara, run.plant.motors, disturbance=phi)
    with pytest.raises(lc.ParameterError, match=message):
        lc.Simulator(plant, run.controller, run.trajectory).simulate(0.1, 2e-3, run.q0)


def test_derivative_refuses_a_disturbance_of_the_wrong_size(scara):
    plant = lc.ElectricPlant(scara, lc.MotorSet.for_robot(scara),
                             disturbance=lambda t: 0.5)
    q = scara.middle()
    with pytest.raises(lc.ParameterError, match=r"shape \(\): expected \(3,\)"):
        plant.derivative(q, np.zeros(3), np.zeros(3), np.ones(3))
    with pytest.raises(lc.ParameterError, match=r"phi has 1 entries, expected 3"):  # compiled
        plant.compiled.rates(q, np.zeros(3), np.zeros(3), np.ones(3), np.array([0.5]))
