"""The paper's study as data: every choice the paper leaves open, and the four scenarios.

The paper fixes the law, γ's role, the motors and the uncertainty cases; it does not give the
SCARA's links, the path, K_p, λ, β, the time normalisation of ξ, the run length or C_f. Each
such choice is a field of :class:`Setup` with its reason, and the README repeats the table.

Scenarios (names shared by the example, ``summary.json`` and ``lcp-bench``):

* ``nominal``      Legendre law, exact nominal model (Ĵ = J, K̂_r = K_r);
* ``uncertain``    Legendre law with Ĵ = 0.5 J and K̂_r = 0.25 K_r;
* ``no-robust``    the same law with u_r = 0, exact nominal model;
* ``conventional`` eq. (9) with the known bound η(t) of eq. (8), exact nominal model.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from .bases import make_basis
from .controllers import (
    Controller,
    ConventionalRobustController,
    LegendreRobustController,
    NominalModel,
    TaskSpaceController,
)
from .exceptions import ParameterError, ScenarioNotFoundError, TrajectoryError
from .feasibility import check_reachable
from .loading import load_robot
from .motors import MotorParameters, MotorSet
from .placement import Placement, fit_circle
from .plant import ElectricPlant
from .result import SimulationResult
from .robot import AXES, Robot
from .simulator import Simulator, check_step
from .trajectories import Circle
from .validation import (
    check_axes,
    check_configuration,
    check_joint_vector,
    check_number,
    check_plane,
    check_vector,
    check_whole,
)

SCENARIOS = ("nominal", "uncertain", "no-robust", "conventional")
#: The paper's basis-size study.
PAPER_TERMS = (11, 13, 15, 17, 19)


@dataclass(frozen=True)
class Setup:
    """Parameters of the study. Defaults reproduce the paper on the shipped SCARA.

    Path (SCARA): a horizontal circle of radius 0.10 m about (0.45, 0.15, 0.37) m, one turn
    in 5 s (0.126 m/s), well inside the 0.1–0.7 m annulus the arm reaches, away from the
    stretched-out singularity; its speed ramps up over 0.5 s so Ẋ_d has no step. The arm
    starts at rest on the path (elbow branch picked by ``q_guess``), so every error is caused
    by the dynamics and the uncertainty, not by an initial offset.
    Other robots (``center=None``): a circle of ``radius`` about the tip's position at ``q0`` in
    ``plane``, whose radius grows from zero (no jump in X_d); :func:`arm_placement` picks a
    start pose, axes, plane and radius that the arm can follow. :func:`validate_setup` checks
    every field against the robot.
    """

    robot: str = "scara"
    tip: str | None = None
    axes: str = "xyz"
    #: Length of the run [s]: two turns of the circle.
    duration: float = 10.0
    #: RK4 step [s]. C_f agrees to 6 digits with dt/4 (benchmarks/convergence.py); RK4 stays
    #: well inside its stability limit on the 3 ms electrical time constant (dt·R/L = 0.67).
    dt: float = 2e-3
    center: tuple[float, float, float] | None = (0.45, 0.15, 0.37)
    radius: float = 0.10
    period: float = 5.0
    ramp: float = 0.5
    plane: str = "xy"
    #: Initial-IK guess on the SCARA (elbow-left branch); other robots start at ``q0``.
    q_guess: tuple[float, ...] | None = (0.3, 1.2, 0.1)
    q0: tuple[float, ...] | None = None
    #: K_p [1/s] on each task axis.
    kp: float = 20.0
    #: γ. The paper's γ = 1000 is in its own units; in SI with this arm ‖μ‖ ≈ 1e-6, and
    #: γ = 1000 leaves η̂ near 0.01 V, which changes nothing (see README, "Choices").
    gamma: float = 3e4
    #: λ of the robust term (units of η‖μ‖) and β [1/s]; β = 0 keeps the boundary layer, so the
    #: voltage stays smooth.
    lam: float = 1e-4
    beta: float = 0.0
    #: P̂(0) ~ U[0, initial_scale) per coefficient, from ``seed`` (the paper's random start).
    initial_scale: float = 0.01
    seed: int = 0
    basis: str = "legendre"
    terms: int = 11
    #: ξ is evaluated on τ = 2t/H − 1 over the window [0, H], H = basis_horizon (default: the
    #: run's duration, as in the paper's finite-time estimate).
    basis_horizon: float | None = None
    uncertain_jacobian_scale: float = 0.5
    uncertain_k_r_scale: float = 0.25
    motors: dict = field(default_factory=dict)

    def replace(self, **changes) -> Setup:
        unknown = sorted(set(changes) - {f.name for f in dataclasses.fields(self)})
        if unknown:
            names = [f.name for f in dataclasses.fields(self)]
            raise ParameterError(f"unknown setup fields {unknown}; fields: {names}")
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


@dataclass
class Run:
    """Everything one simulation needs, built from a :class:`Setup` and a scenario."""

    name: str
    scenario: str
    setup: Setup
    robot: Robot
    plant: ElectricPlant
    controller: Controller
    trajectory: Circle
    q0: np.ndarray
    basis: str = "legendre"
    terms: int = 11

    def simulate(self) -> SimulationResult:
        return Simulator(self.plant, self.controller, self.trajectory).run(
            self.setup.duration, self.setup.dt, self.q0
        )


#: Gear of the arms' motors: the paper's motor behind a 1:100 reduction (harmonic drives of
#: 6- and 7-axis arms are 1:100–1:160). The paper's r = 0.02 leaves too little torque to hold a
#: UR5 against gravity without a large steady current.
ARM_GEAR = 0.01
#: Fields of a Setup that :func:`arm_placement` chooses when they are not given.
_PLACED = ("axes", "plane", "radius")


def arm_placement(
    robot: Robot, q0: np.ndarray | None = None, **changes
) -> tuple[Setup, Placement]:
    """A :class:`Setup` for any arm, and how its circle was placed.

    The circle grows from zero radius about the tip's start position (no jump in X_d). Start
    pose, controlled axes, plane and radius are ``q0`` and ``changes["axes"|"plane"|"radius"]``
    where given (honoured and checked), else the first candidate of
    :func:`lcp_control.placement.fit_circle` whose path the arm reaches and its motors can
    drive (5 cm in the xy plane from the arm's ready or best-conditioned pose comes first).
    Motors: the paper's, with gear :data:`ARM_GEAR` on revolute joints. Every other field of
    ``changes`` replaces the default of the setup.

    Raises:
        ParameterError: a given value is malformed or does not suit the robot.
        TrajectoryError: no candidate fits (the message lists each and why it failed).
    """
    gear = MotorParameters(gear=ARM_GEAR)
    revolute = [n for n, p in zip(robot.dof_names, robot.prismatic, strict=True) if not p]
    base = Setup(robot=robot.name, tip=robot.tip, center=None, radius=0.05, period=5.0,
                 ramp=1.0, q_guess=None, motors=dict.fromkeys(revolute, gear))
    explicit = {name: changes.pop(name) for name in _PLACED if name in changes}
    base = base.replace(**changes)
    motors = MotorSet.for_robot(robot, overrides=base.motors)
    check_step(ElectricPlant(robot, motors), base.dt, base.duration)
    placement = fit_circle(
        robot, motors, period=base.period, ramp=base.ramp, duration=base.duration, dt=base.dt,
        q0=q0, **explicit,
    )
    setup = base.replace(axes=placement.axes, plane=placement.plane, radius=placement.radius,
                         q0=tuple(float(v) for v in placement.q0))
    return setup, placement


def arm_setup(robot: Robot, q0: np.ndarray | None = None, **changes) -> Setup:
    """The :class:`Setup` of :func:`arm_placement` (a circle that fits the arm)."""
    return arm_placement(robot, q0, **changes)[0]


def check_scenario(name: str) -> str:
    if name not in SCENARIOS:
        raise ScenarioNotFoundError(name, SCENARIOS)
    return name


#: Setup fields that are plain numbers: (field, lower bound, strictly above it).
_NUMBERS = (
    ("radius", 0.0, True), ("period", 0.0, True), ("ramp", 0.0, False), ("kp", 0.0, True),
    ("gamma", 0.0, True), ("lam", 0.0, True), ("beta", 0.0, False),
    ("initial_scale", 0.0, False), ("uncertain_jacobian_scale", 0.0, True),
    ("uncertain_k_r_scale", 0.0, True),
)


def validate_setup(setup: Setup, robot: Robot) -> None:
    """Check every field of ``setup`` against ``robot`` before anything is built from it.

    ``robot`` is the arm ``setup.robot`` names, with any task axes (``setup.axes`` are checked
    against its degrees of freedom). Raises :class:`ParameterError` naming the field, the value
    and what was expected; ``dt`` and ``duration`` are checked against the motors by
    :func:`lcp_control.simulator.check_step`, the basis name by
    :func:`lcp_control.bases.make_basis`.
    """
    if setup.tip is not None and setup.tip != robot.tip:
        raise ParameterError(
            f"Setup.tip={setup.tip!r}, but the robot given tracks frame {robot.tip!r}: load the "
            f"robot with tip={setup.tip!r} or set tip=None"
        )
    axes = check_axes("Setup.axes", setup.axes, robot)
    check_plane("Setup.plane", setup.plane, axes)
    for name, low, strict in _NUMBERS:
        check_number(f"Setup.{name}", getattr(setup, name), low=low, strict=strict)
    if setup.basis_horizon is not None:
        check_number("Setup.basis_horizon", setup.basis_horizon)
    check_whole("Setup.terms", setup.terms, low=1)
    check_whole("Setup.seed", setup.seed)
    if setup.center is not None:
        check_vector("Setup.center", setup.center, 3, "a point [m] in the world frame")
    if setup.q_guess is not None:
        check_joint_vector("Setup.q_guess", setup.q_guess, robot, "an inverse-kinematics guess")
    if setup.q0 is not None:
        check_configuration("Setup.q0", setup.q0, robot)
    if not isinstance(setup.motors, Mapping):
        raise ParameterError(
            f"Setup.motors={setup.motors!r}: expected a mapping joint name → MotorParameters"
        )
    for name, motor in setup.motors.items():
        if not isinstance(motor, MotorParameters):
            raise ParameterError(
                f"Setup.motors[{name!r}] is a {type(motor).__name__}: expected MotorParameters"
            )
    MotorSet.for_robot(robot, overrides=setup.motors)  # names every unknown joint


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
    plant = ElectricPlant(robot, motors)
    check_step(plant, setup.dt, setup.duration)
    if setup.center is not None:
        trajectory = Circle(setup.center, setup.radius, setup.period, setup.plane, setup.ramp)
        start = trajectory.sample(np.array([0.0]))[0][0]
        q0 = _initial_configuration(robot, setup, start)
    else:
        q0 = _initial_configuration(robot, setup, None)
        trajectory = Circle(
            robot.tip_position(q0), setup.radius, setup.period, setup.plane, setup.ramp, grow=True
        )
    if check_path:
        check_reachable(robot, trajectory, q0, setup.duration)
    uncertain = scenario == "uncertain"
    nominal = NominalModel(
        robot,
        motors,
        jacobian_scale=setup.uncertain_jacobian_scale if uncertain else 1.0,
        k_r_scale=setup.uncertain_k_r_scale if uncertain else 1.0,
    )
    if scenario == "no-robust":
        controller: Controller = TaskSpaceController(nominal, setup.kp)
        name = "no-robust"
    elif scenario == "conventional":
        controller = ConventionalRobustController(
            nominal, motors, setup.kp, lam=setup.lam, beta=setup.beta
        )
        name = "conventional"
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
        )
        name = f"{scenario}-{basis_name}-{terms}"
    return Run(name, scenario, setup, robot, plant, controller, trajectory, q0, basis_name, terms)


def paper_study() -> list[tuple[str, int]]:
    """(scenario, terms) of the paper's runs: nominal 11–19, then the three comparisons."""
    return [("nominal", m) for m in PAPER_TERMS] + [
        ("uncertain", 11),
        ("no-robust", 11),
        ("conventional", 11),
    ]


def record(run: Run, result: SimulationResult) -> dict:
    """One row of ``summary.json`` / ``results.json`` for a finished run."""
    controller = run.controller
    params = controller.describe()
    return {
        "name": run.name,
        "scenario": run.scenario,
        "controller": params["controller"],
        # no-robust and conventional rows use no basis; they carry the study's basis and size
        # so that tables line up, and say so in "uses_basis".
        "basis": run.basis,
        "terms": run.terms,
        "uses_basis": "terms" in params,
        **result.summary(),  # max_abs_voltage applied, max_abs_voltage_command asked for
        "robot": run.robot.name,
        "controller_parameters": params,
    }
