"""The paper's study as data: every choice the paper leaves open, and the scenarios.

The paper fixes the law, γ's role, the motors and the uncertainty cases; it does not give the
SCARA's links, the path, K_p, λ, β, the time normalisation of ξ, the run length or C_f. Each
such choice is a field of :class:`Setup` with its reason, and the README repeats the table.

Scenarios (names shared by the example, ``summary.json`` and ``lcp-bench``): the grid
{exact, uncertain nominal model} × {Legendre law, u_r = 0, conventional law}.

* ``nominal``      Legendre law, exact nominal model (Ĵ = J, K̂_r = K_r);
* ``uncertain``    Legendre law with Ĵ = 0.5 J and K̂_r = 0.25 K_r;
* ``no-robust``    the same law with u_r = 0, exact nominal model;
* ``conventional`` eq. (9) with the known bound η(t) of eq. (8), exact nominal model;
* ``uncertain-no-robust``, ``uncertain-conventional``: those two with the uncertain model
  (the conventional law's bound then covers the model error, eq. 8's third term).

Uncertainty that is not a scalar gain (not in the default study; :data:`ALL_SCENARIOS`):

* ``kinematic`` (and ``-no-robust``, ``-conventional``): the nominal model's link lengths are
  off by ±``kinematic_error`` (:meth:`~lcp_control.robot.Robot.with_link_errors`), which
  rotates Ĵ; the conventional law's bound then inverts the true J;
* ``motor`` (and ``-no-robust``, ``-conventional``): K̂_r off joint by joint, by the factors
  ``k_r_errors``.

A payload the nominal model does not know and a disturbance whose bound is stated wrongly to
the conventional law are plant-side fields (``payload``, ``disturbance``, ``disturbance_bound``)
that apply to every scenario.

Sensing, digital control and disturbances (:mod:`lcp_control.sensing`,
:mod:`lcp_control.disturbances`) are fields of :class:`Setup` too; their defaults are the
paper's ideal continuous-time feedback without disturbance.
"""

from __future__ import annotations

import numpy as np

from .bases import make_basis
from .choices import ARM_GEAR, Setup, arm_placement, arm_setup, validate_setup
from .controllers import (
    Controller,
    ConventionalRobustController,
    LegendreRobustController,
    NominalModel,
    TaskSpaceController,
)
from .disturbances import parse_disturbance
from .engine import check_step, disturbance_table
from .exceptions import ParameterError, TrajectoryError
from .feasibility import check_reachable
from .loading import load_robot
from .motors import MotorSet
from .plant import ElectricPlant, Payload
from .robot import AXES, Robot
from .run import Run, record
from .scenario_grid import (
    ALL_SCENARIOS,
    LAWS,
    MODELS,
    PAPER_TERMS,
    SCENARIOS,
    check_scenario,
    paper_study,
    scenario_parts,
)
from .sensing import NEEDS_RATE, Sampling, Sensing, SensorModel
from .trajectories import Circle

__all__ = [
    "ALL_SCENARIOS", "ARM_GEAR", "LAWS", "MODELS", "PAPER_TERMS", "Run", "SCENARIOS", "Setup",
    "arm_placement", "arm_setup", "build_run", "check_scenario", "nominal_model", "paper_study",
    "record", "scenario_parts", "sensing_of", "true_disturbance_bound", "validate_setup",
]


def _initial_configuration(robot: Robot, setup: Setup, target: np.ndarray | None) -> np.ndarray:
    if setup.q0 is not None:
        return np.asarray(setup.q0, dtype=float)
    guess = None if setup.q_guess is None else np.asarray(setup.q_guess, dtype=float)
    if target is None:
        return robot.neutral() if guess is None else guess
    q0, residual = robot.inverse_kinematics(target, guess)
    if residual > 1e-6:
        raise TrajectoryError(
            f"the path's start point {np.round(target, 4).tolist()} m is not reachable by "
            f"{robot.name!r}: closest reachable point is {residual * 1e3:.1f} mm away"
        )
    return q0


def _setup_robot(setup: Setup, robot: Robot | None) -> Robot:
    """The checked robot of ``setup`` (loaded by name unless given), with the setup's axes."""
    robot = robot or load_robot(setup.robot, setup.tip)
    validate_setup(setup, robot)
    if "".join(AXES[i] for i in robot.task_axes) == setup.axes:
        return robot
    return Robot(robot.model, robot.tip, axes=setup.axes, description=robot.description)


def build_run(
    setup: Setup,
    scenario: str,
    *,
    terms: int | None = None,
    basis: str | None = None,
    robot: Robot | None = None,
    check_path: bool = True,
) -> Run:
    """Assemble robot, plant, controller, path and initial state for one scenario.

    ``robot``, when given, is the arm ``setup.robot`` names (loaded once by the caller); the
    setup's ``axes`` are the controlled ones. The setup is checked against the robot first
    (:func:`validate_setup`), then the path against the workspace
    (:func:`~lcp_control.feasibility.check_reachable`, one inverse kinematics per 50 ms of
    path); ``check_path=False`` skips the latter for a setup already checked, as a study does
    for its runs after the first (the path and q0 depend on the setup and robot only).
    """
    check_scenario(scenario)
    terms = setup.terms if terms is None else terms
    basis_name = setup.basis if basis is None else basis
    robot = _setup_robot(setup, robot)
    motors = MotorSet.for_robot(robot, overrides=setup.motors)
    disturbance = (None if setup.disturbance is None
                   else parse_disturbance(setup.disturbance, robot.nv))
    payload = Payload(setup.payload, setup.payload_time) if setup.payload else None
    plant = ElectricPlant(robot, motors, disturbance, payload)
    check_step(plant, setup.dt, setup.duration)
    sensing, sampling = sensing_of(setup)
    if sampling is not None:
        sampling.every(setup.dt)  # refuses a rate above 1/dt or not a whole number of steps
    offset = setup.initial_offset * np.eye(3)[AXES.index(setup.plane[0])]
    if setup.center is not None:
        trajectory = Circle(setup.center, setup.radius, setup.period, setup.plane, setup.ramp)
        start = trajectory.sample(np.array([0.0]))[0][0]
        q0 = _initial_configuration(robot, setup, start + offset)
    else:  # the circle is placed about the start, so the path moves off by −offset
        q0 = _initial_configuration(robot, setup, None)
        trajectory = Circle(robot.tip_position(q0) - offset, setup.radius, setup.period,
                            setup.plane, setup.ramp, grow=True)
    if check_path:
        check_reachable(robot, trajectory, q0, setup.duration)
    phi_norm = true_disturbance_bound(setup, plant)
    nominal = nominal_model(setup, scenario, robot, motors)
    law = scenario_parts(scenario)[1]
    if law == "no-robust":
        controller: Controller = TaskSpaceController(nominal, setup.kp)
        name = scenario
    elif law == "conventional":
        controller = ConventionalRobustController(
            nominal, motors, setup.kp, lam=setup.lam, beta=setup.beta, true_robot=robot,
            disturbance_bound=(phi_norm if setup.disturbance_bound is None
                               else float(setup.disturbance_bound)),
        )
        name = scenario
    else:
        window = (0.0, setup.basis_horizon or setup.duration)
        controller = LegendreRobustController(
            nominal,
            make_basis(basis_name, terms, window),
            setup.kp,
            gamma=setup.gamma,
            lam=setup.lam,
            beta=setup.beta,
            initial_scale=setup.initial_scale,
            seed=setup.seed,
            leakage=setup.leakage,
            leakage_gain=setup.leakage_gain,
            projection_bound=(np.inf if setup.projection_bound is None
                              else setup.projection_bound),
        )
        name = f"{scenario}-{basis_name}-{terms}"
    return Run(name, scenario, setup, robot, plant, controller, trajectory, q0, basis_name, terms,
               sensing, sampling, phi_norm)


def nominal_model(setup: Setup, scenario: str, robot: Robot, motors: MotorSet) -> NominalModel:
    """The controller's model of the robot in ``scenario`` (:data:`MODELS`)."""
    model = scenario_parts(scenario)[0]
    if model == "uncertain":
        return NominalModel(robot, motors, jacobian_scale=setup.uncertain_jacobian_scale,
                            k_r_scale=setup.uncertain_k_r_scale)
    if model == "kinematic":
        return NominalModel(robot.with_link_errors(setup.kinematic_error), motors)
    if model == "motor":
        factors = np.resize(np.asarray(setup.k_r_errors, dtype=float), robot.nv)
        return NominalModel(robot, motors, k_r_scale=factors)
    return NominalModel(robot, motors)


def sensing_of(setup: Setup) -> tuple[Sensing | None, Sampling | None]:
    """The measurement chains and the digital control of ``setup`` (None, None: the paper's
    exact continuous-time feedback)."""
    sensors = {}
    position = SensorModel(noise=setup.position_noise, bias=setup.position_bias,
                           bandwidth=setup.position_bandwidth or np.inf)
    joints = SensorModel(noise=setup.joint_noise, bias=setup.joint_bias,
                         counts=setup.encoder_counts)
    if setup.adc_bits is None:
        current = SensorModel(noise=setup.current_noise, bias=setup.current_bias,
                              bandwidth=setup.current_bandwidth or np.inf)
    else:
        current = SensorModel.adc(setup.adc_bits, setup.adc_range, noise=setup.current_noise,
                                  bias=setup.current_bias,
                                  bandwidth=setup.current_bandwidth or np.inf)
    for name, model in (("x", position), ("q", joints), ("i", current)):
        if not model.exact:
            sensors[name] = model
    sensing = Sensing(sensors, setup.estimator, setup.derivative_tau, setup.noise_seed)
    sampling = None if setup.rate is None else Sampling(setup.rate, setup.delay)
    if sampling is None and setup.estimator == "difference":
        raise ParameterError(NEEDS_RATE)
    if sampling is None and setup.delay:
        raise ParameterError(f"Setup.delay={setup.delay}: a computation delay needs digital "
                             f"control (a rate)")
    return (None if sensing.ideal else sensing), sampling


def true_disturbance_bound(setup: Setup, plant: ElectricPlant) -> float:
    """max over the run of ‖φ(t)‖ [V] at the stage times (0 without a disturbance)."""
    if plant.disturbance is None:
        return 0.0
    times = 0.5 * setup.dt * np.arange(2 * int(round(setup.duration / setup.dt)) + 1)
    table = disturbance_table(plant.disturbance, times, plant.nv)
    return float(np.max(np.linalg.norm(table, axis=1)))
