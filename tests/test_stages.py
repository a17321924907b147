"""The stages of a run (robot → path and start → plant → controller → sensing), each on its own,
and build_run as exactly their composition."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import lcp_control as lc
from lcp_control.experiment import scenarios, stages
from lcp_control.experiment.scenarios import ALL_SCENARIOS

ROBOTS = Path(__file__).parent / "robots"
SHORT = lc.Experiment().replace({"sim.duration": 0.2})


@pytest.fixture(scope="module")
def planar():
    return lc.load_robot(ROBOTS / "planar2.urdf")  # task axes 'xyz', as loaded


@pytest.fixture(scope="module")
def planar_experiment(planar):
    return scenarios.arm_experiment(planar, changes={"sim.duration": 0.2})


# --- 1. robot -------------------------------------------------------------------------------------
def test_robot_stage_loads_by_name_and_keeps_a_robot_on_the_experiments_axes(scara):
    assert stages.setup_robot(lc.Experiment()).name == "scara"
    assert stages.setup_robot(lc.Experiment(), scara) is scara  # already on 'xyz': not rebuilt


def test_robot_stage_puts_a_given_robot_on_the_experiments_axes(planar, planar_experiment):
    assert planar_experiment.robot.axes == "xy"
    robot = stages.setup_robot(planar_experiment, planar)
    assert robot.model is planar.model
    np.testing.assert_array_equal(robot.task_axes, [0, 1])


def test_robot_stage_checks_the_experiment_against_the_robot(scara):
    with pytest.raises(lc.ParameterError, match=r"start\.q0\[0\] = 3 is outside the limits"):
        stages.setup_robot(lc.Experiment().replace({"start.q0": (3.0, 0.5, 0.1)}), scara)


# --- 2. path and start ----------------------------------------------------------------------------
def test_paper_path_starts_on_the_circle_and_q0_puts_the_tip_offset_from_it(scara):
    experiment = lc.Experiment().replace({"start.offset": 0.003})  # plane 'xy': along x
    trajectory, q0 = stages.plan_path(experiment, scara)
    start = trajectory.sample(np.array([0.0]))[0][0]
    path = experiment.path
    np.testing.assert_allclose(start, np.add(path.center, [path.radius, 0.0, 0.0]), atol=1e-15)
    np.testing.assert_allclose(scara.tip_position(q0) - start, [0.003, 0.0, 0.0], atol=1e-6)
    assert np.all(q0 >= scara.lower_limits) and np.all(q0 <= scara.upper_limits)
    # the elbow branch of start.guess, not the mirrored one
    assert np.sign(q0[1]) == np.sign(experiment.start.guess[1])


def test_grown_path_starts_at_the_tip_of_q0_minus_the_offset(planar, planar_experiment):
    experiment = planar_experiment.replace({"start.offset": 0.002})
    robot = stages.setup_robot(experiment, planar)
    trajectory, q0 = stages.plan_path(experiment, robot)
    np.testing.assert_array_equal(q0, experiment.start.q0)
    offset = 0.002 * np.eye(3)["xyz".index(experiment.path.plane[0])]
    start = trajectory.sample(np.array([0.0]))[0][0]
    np.testing.assert_allclose(start, robot.tip_position(q0) - offset, atol=1e-15)
    assert np.all(q0 >= robot.lower_limits) and np.all(q0 <= robot.upper_limits)


def test_path_stage_checks_reachability_unless_told_not_to(scara):
    # its start is reachable, the far side passes through the column
    experiment = lc.Experiment().replace({"path.center": (0.3, 0.0, 0.37), "path.radius": 0.35})
    trajectory, q0 = stages.plan_path(experiment, scara, check=False)
    assert scara.tip_position(q0)[0] == pytest.approx(0.65, abs=1e-6)
    with pytest.raises(lc.TrajectoryError, match=r"leaves the workspace of 'scara'"):
        stages.plan_path(experiment, scara)


def test_unreachable_start_is_refused_with_the_distance(scara):
    with pytest.raises(lc.TrajectoryError, match=r"start point \[0\.75, 0\.15, 0\.37\] m is "
                                                  r"not reachable by 'scara'.*mm away"):
        stages.plan_path(lc.Experiment().replace({"path.radius": 0.3}), scara, check=False)


# --- 3. plant -------------------------------------------------------------------------------------
def test_plant_stage_builds_the_experiments_motors_disturbance_and_payload(scara):
    geared = lc.MotorParameters(gear=0.01)
    experiment = lc.Experiment().replace({
        "plant.motors": {"elbow": geared}, "plant.disturbance": "step:0.5@2",
        "plant.payload.mass": 0.8, "plant.payload.time": 1.5})
    plant = stages.build_plant(experiment, scara)
    assert plant.robot is scara
    assert plant.motors.motors == (lc.PAPER_MOTOR, geared, lc.PAPER_PRISMATIC_MOTOR)
    np.testing.assert_array_equal(plant.disturbance.table(np.array([1.9, 2.0])),
                                  [[0.0] * 3, [0.5] * 3])
    assert (plant.payload.mass, plant.payload.time) == (0.8, 1.5)
    bare = stages.build_plant(lc.Experiment(), scara)
    assert bare.disturbance is None and bare.payload is None
    assert bare.motors.motors == (lc.PAPER_MOTOR, lc.PAPER_MOTOR, lc.PAPER_PRISMATIC_MOTOR)


def test_plant_stage_checks_the_step_against_the_motors(scara):
    with pytest.raises(lc.ParameterError, match=r"dt=0\.05 s is too large for the motors"):
        stages.build_plant(lc.Experiment().replace({"sim.dt": 0.05}), scara)


def test_true_disturbance_bound_is_the_largest_norm_at_the_stage_times(scara):
    # |φ| = 0.5 sin(6πt) on 3 motors
    experiment = SHORT.replace({"plant.disturbance": "sine:0.5:3"})
    plant = stages.build_plant(experiment, scara)
    times = np.arange(0, 201) * 1e-3  # the RK4 stage times of 0.2 s at dt = 2 ms
    expected = np.max(np.abs(0.5 * np.sin(2 * np.pi * 3 * times))) * np.sqrt(3)
    assert stages.true_disturbance_bound(experiment, plant) == pytest.approx(expected, rel=1e-12)
    assert stages.true_disturbance_bound(SHORT, stages.build_plant(SHORT, scara)) == 0.0


# --- 4. controller --------------------------------------------------------------------------------
LAW_CLASS = {"legendre": lc.LegendreRobustLaw, "no-robust": lc.TaskSpaceLaw,
             "conventional": lc.ConventionalRobustLaw}


@pytest.mark.parametrize("scenario", ALL_SCENARIOS)
def test_controller_stage_builds_the_scenarios_law_on_its_nominal_model(scara, scenario):
    experiment = SHORT.replace({"law.nominal.k_r_factors": (0.6, 1.4)}).with_scenario(scenario)
    plant = stages.build_plant(experiment, scara)
    controller = stages.build_controller(experiment, scara, plant)
    model, law = scenarios.scenario_parts(scenario)
    assert type(controller) is LAW_CLASS[law]
    nominal = controller.nominal
    assert nominal.motors is plant.motors
    jacobian_scale, k_r_scale = {
        "exact": (1.0, 1.0), "kinematic": (1.0, 1.0), "uncertain": (0.5, 0.25),
        "motor": (1.0, np.array([0.6, 1.4, 0.6])),  # k_r_factors cycled over the joints
    }[model]
    assert nominal.jacobian_scale == jacobian_scale
    np.testing.assert_array_equal(nominal.k_r_scale, k_r_scale)
    np.testing.assert_array_equal(nominal.k_r, plant.motors.k_r * k_r_scale)
    q = np.array([0.3, 1.2, 0.1])
    moved = not np.allclose(nominal.robot.tip_position(q), scara.tip_position(q), atol=1e-3)
    assert moved == (model == "kinematic")  # link lengths off by ±link_error
    np.testing.assert_array_equal(np.diag(controller.kp), [experiment.law.kp] * 3)
    if law == "conventional":
        assert controller.true_robot is scara and controller.true_motors is plant.motors


def test_legendre_stage_takes_basis_size_window_and_seeded_start(scara):
    experiment = SHORT.replace({"law.basis_horizon": 0.1, "law.initial_scale": 0.02,
                                "law.seed": 3, "law.gamma": 5e3, "law.terms": 7,
                                "law.basis": "chebyshev"})
    plant = stages.build_plant(experiment, scara)
    controller = stages.build_controller(experiment, scara, plant)
    assert isinstance(controller.basis, lc.ChebyshevBasis)
    assert (controller.basis.terms, controller.basis.window) == (7, (0.0, 0.1))
    assert controller.gamma == 5e3
    np.testing.assert_array_equal(controller.p0, 0.02 * np.random.default_rng(3).random(7))
    default = stages.build_controller(SHORT, scara, plant)
    assert isinstance(default.basis, lc.LegendreBasis)
    assert (default.basis.terms, default.basis.window) == (11, (0.0, 0.2))  # window: the run


def test_conventional_stage_states_the_experiments_bound_else_the_true_one(scara):
    experiment = SHORT.replace({"plant.disturbance": "step:0.5@0.1"}).with_scenario(
        "conventional")
    plant = stages.build_plant(experiment, scara)
    true_norm = 0.5 * np.sqrt(3)
    computed = stages.build_controller(experiment, scara, plant)
    assert computed.disturbance_bound == pytest.approx(true_norm, rel=1e-15)
    given = stages.build_controller(experiment, scara, plant, disturbance_norm=0.7)
    assert given.disturbance_bound == 0.7
    stated = stages.build_controller(experiment.replace({"law.disturbance_bound": 2.0}),
                                     scara, plant, disturbance_norm=0.7)
    assert stated.disturbance_bound == 2.0


# --- 5. sensing -----------------------------------------------------------------------------------
def test_sensing_stage_is_none_for_the_papers_feedback_and_the_experiments_otherwise():
    assert stages.build_sensing(lc.Experiment()) == (None, None)
    sensing, sampling = stages.build_sensing(lc.Experiment().replace({
        "sampling.rate": 500.0, "sampling.delay": 1, "sensing.q.noise": 1e-4, "sim.dt": 1e-3,
        "sim.duration": 1.0}))
    assert (sampling.rate, sampling.delay) == (500.0, 1)
    inexact = [name for name in ("x", "q", "i") if not sensing.model(name).exact]
    assert inexact == ["q"] and sensing.q.noise == 1e-4


@pytest.mark.parametrize(("changes", "message"), [
    ({"sampling.rate": 300.0}, r"rate=300 Hz: T_s = .* is not a whole multiple of dt=0\.002"),
    ({"sampling.rate": 1000.0}, r"rate=1000 Hz is above the simulation's 1/dt = 500 Hz"),
])
def test_sensing_stage_refuses_sampling_that_does_not_fit_the_step(changes, message):
    with pytest.raises(lc.ParameterError, match=message):
        stages.build_sensing(lc.Experiment().replace(changes))


def test_a_computation_delay_without_digital_control_is_refused():
    with pytest.raises(lc.ParameterError, match=r"sampling\.rate: required"):
        lc.Experiment().replace({"sampling.delay": 1})


# --- build_run: the composition ------------------------------------------------------------------
# (scenario, experiment, the law's basis and size: none for a law without a basis)
COMPOSED = [
    ("nominal", SHORT, "legendre", 11),
    ("uncertain-conventional", SHORT.replace({
        "plant.disturbance": "step:0.5@0.1+noise:0.2:20", "plant.payload.mass": 0.5,
        "plant.payload.time": 0.1}), None, None),
    ("motor", SHORT.replace({"sampling.rate": 500.0, "sensing.x.noise": 1e-5,
                             "sensing.estimator": "dirty", "start.offset": 0.001}),
     "legendre", 11),
    # a study's shared law.terms, narrowed to what u_r = 0 takes: nothing
    ("kinematic-no-robust", stages.for_law(SHORT.replace({"law.terms": 13}).with_scenario(
        "kinematic-no-robust")), None, None),
]


@pytest.mark.parametrize(("scenario", "experiment", "basis", "terms"), COMPOSED,
                         ids=[c[0] for c in COMPOSED])
def test_build_run_is_the_composition_of_the_stages(scara, scenario, experiment, basis, terms):
    experiment = experiment.with_scenario(scenario)
    run = scenarios.build_run(experiment, robot=scara)
    robot = stages.setup_robot(experiment, scara)
    trajectory, q0 = stages.plan_path(experiment, robot)
    plant = stages.build_plant(experiment, robot)
    controller = stages.build_controller(experiment, robot, plant)
    sensing, sampling = stages.build_sensing(experiment)
    composed = scenarios.Run(
        scenarios.run_name(scenario, basis, terms), scenario, experiment, robot, plant,
        controller, trajectory, q0, basis, terms, sensing, sampling,
        stages.true_disturbance_bound(experiment, plant))
    assert run.name == composed.name
    assert (run.basis, run.terms) == (basis, terms)
    np.testing.assert_array_equal(run.q0, q0)
    assert run.disturbance_norm == composed.disturbance_norm
    assert run.controller.describe() == controller.describe()
    built, stacked = run.simulate(), composed.simulate()
    for name in ("q", "q_dot", "current", "voltage_command", "x", "xd", "law_state"):
        np.testing.assert_allclose(getattr(built, name), getattr(stacked, name), rtol=0,
                                   atol=1e-15, err_msg=name)
    assert np.ptp(built.voltage_command) > 0  # the loop ran


def test_run_names_carry_basis_and_size_for_the_legendre_law_only(scara):
    uncertain = SHORT.with_scenario("uncertain").replace({"law.terms": 13})
    assert scenarios.build_run(uncertain, robot=scara).name == "uncertain-legendre-13"
    conventional = SHORT.with_scenario("motor-conventional")
    assert scenarios.build_run(conventional, robot=scara).name == "motor-conventional"
