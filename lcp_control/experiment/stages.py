"""A run built in visible stages, from an :class:`~lcp_control.experiment.definition.Experiment`.

    robot  ─▶  path and start  ─▶  plant  ─▶  controller  ─▶  run (sensing, sampling)

* :func:`setup_robot`       the arm the experiment names, checked against it, on its axes;
* :func:`plan_path`         the desired path X_d(t) (``path``) and the start
  configuration q0 (IK), checked: the start, the span, the workspace;
* :func:`build_plant`       the truth: motors, disturbance φ(t), payload, checked against dt;
  :func:`check_drivable` checks the voltage the path needs against the motors' limits;
* :func:`build_controller`  the nominal model and the law, through the law registry;
* :func:`build_sensing`     what the controller receives: sensor chains and digital control;
* :func:`build_run`         the stages above, in this order, joined into a
  :class:`~lcp_control.experiment.run.Run`;
* :func:`simulate`, :func:`simulate_batch`  the one way to run experiments: their runs
  built as above, on the batched compiled engine (``lcp_control.simulate``).

Each stage takes the experiment and what the stages before it gave, and nothing else; none
knows of studies, tables or figures. A study that builds many runs of one experiment can call
the stages itself (the path, say, once for every scenario).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence

import numpy as np

from lcp_control.control import Law, NominalModel
from lcp_control.control.registry import RegisteredLaw, check_law_parameters, resolve_law
from lcp_control.control.scenario import check_scenario, run_name
from lcp_control.core.exceptions import ParameterError, TrajectoryError
from lcp_control.core.time_grid import stage_times
from lcp_control.experiment.definition import Experiment
from lcp_control.experiment.run import Run
from lcp_control.model.disturbances import parse_disturbance
from lcp_control.model.loading import load_robot
from lcp_control.model.motors import MotorSet
from lcp_control.model.plant import ElectricPlant
from lcp_control.model.robot import AXES, Robot
from lcp_control.model.validation import (
    check_axes,
    check_configuration,
    check_joint_vector,
    check_plane,
)
from lcp_control.paths import CURVES, names_center, parse_path, path_kind
from lcp_control.paths.curves import TaskPath
from lcp_control.paths.feasibility import check_feasible, check_reachable, point_text
from lcp_control.sim.engine import CHUNK_STEPS, check_step, disturbance_table, simulate_loops
from lcp_control.sim.result import SimulationResult
from lcp_control.sim.sensing import NEEDS_RATE, Sampling, Sensing


# --- 1. robot -------------------------------------------------------------------------------------
def setup_robot(experiment: Experiment, robot: Robot | None = None) -> Robot:
    """Stage 1: the arm of ``experiment``, checked, controlling ``robot.axes``.

    Takes the experiment and, optionally, ``robot``: the arm ``robot.source`` names, loaded
    once by the caller (with any task axes); else it is loaded by name and ``robot.tip``.
    Checks the experiment's robot-dependent fields against it (:func:`check_experiment`) and
    gives a :class:`~lcp_control.model.robot.Robot` whose task axes are ``robot.axes`` (the given
    robot itself when they already are, else one sharing its Pinocchio model).
    """
    spec = experiment.robot
    robot = robot or load_robot(spec.source, spec.tip)
    check_experiment(experiment, robot)
    if "".join(AXES[i] for i in robot.task_axes) == spec.axes:
        return robot
    return Robot(robot.model, robot.tip, axes=spec.axes, description=robot.description,
                 source=robot.source)


def check_experiment(experiment: Experiment, robot: Robot) -> None:
    """Check the fields of ``experiment`` that depend on the arm against ``robot``: the tip,
    axes and plane, the start pose and guess, the motors' joint names, a flexible gear's
    coordinates, and the sensing and sampling against the step. Each class checked its own
    fields when it was made; this adds what only the robot can tell.

    Raises:
        ParameterError: naming the dotted field, the value and what was expected.
    """
    spec = experiment.robot
    if spec.tip is not None and spec.tip != robot.tip:
        raise ParameterError(
            f"robot.tip={spec.tip!r}, but the robot given tracks frame {robot.tip!r}: load the "
            f"robot with tip={spec.tip!r} or set robot.tip to none")
    axes = check_axes("robot.axes", spec.axes, robot)
    check_plane("path.plane", experiment.path.plane, axes)
    start = experiment.start
    if start.guess is not None:
        check_joint_vector("start.guess", start.guess, robot, "an inverse-kinematics guess")
    if start.q0 is not None:
        check_configuration("start.q0", start.q0, robot)
    MotorSet.for_robot(robot, overrides=experiment.plant.motors)  # names every unknown joint
    drive = experiment.plant.drive
    if drive.flexibility is not None and robot.nq != robot.nv:
        raise ParameterError(
            f"plant.drive.flexibility: a flexible gear needs one coordinate per joint; "
            f"{robot.name!r} has nq = {robot.nq}, nv = {robot.nv}")
    if experiment.sensing.motor_encoder and drive.flexibility is None:
        raise ParameterError("sensing.motor_encoder=true needs a flexible gear: set "
                             "plant.drive.flexibility.stiffness [N·m/rad at the motor]")


def placed_about_start(experiment: Experiment) -> bool:
    """Whether the path is a circle or figure-eight placed about the tip's start (its text
    gives no center and ``path.center`` is none), not a path in world coordinates."""
    path = experiment.path
    return (path.center is None and path_kind(path.shape) in CURVES
            and not names_center(path.shape))


# --- 2. path and start ----------------------------------------------------------------------------
#: Farthest [m] the tip at q0 may be from where the experiment says the arm starts (the path's
#: start plus ``start.offset``), on the task axes.
START_TOLERANCE = 1e-4
#: The grid [s] of :func:`check_drivable`, its largest number of samples and how far [s] past
#: ``repeats_after`` it looks.
DRIVE_CHECK_DT = 1e-3
DRIVE_CHECK_SAMPLES = 100_000
DRIVE_CHECK_MARGIN = 0.5


def plan_path(experiment: Experiment, robot: Robot, *, check: bool = True
              ) -> tuple[TaskPath, np.ndarray]:
    """Stage 2: the desired path X_d(t) [m] and the start configuration q0 of the arm.

    Takes the experiment and the robot of :func:`setup_robot`. Gives (``trajectory``,
    ``q0``): ``trajectory`` is ``path.shape`` in text form
    (:func:`lcp_control.paths.parse_path`; a circle's or figure-eight's center, radius [m],
    period [s], plane and ramp [s] default to the ``path`` fields), in world coordinates, and

    * for a path in world coordinates (every path on the SCARA, whose ``path.center`` is the
      paper circle's; waypoints, a CSV file and a function everywhere): q0 puts the tip at the
      path's start plus the offset (inverse kinematics from ``start.guess``,
      :meth:`~lcp_control.model.robot.Robot.inverse_kinematics`), or is ``start.q0`` when given;
    * for a circle or figure-eight without a center (:func:`placed_about_start`, as for the
      arms of :func:`~lcp_control.experiment.arms.arm_experiment`): q0 is ``start.q0`` (else
      ``start.guess``, else the neutral pose), and the curve is placed about the tip's
      position at q0 minus the offset (a circle grows there from zero radius).

    The offset is ``start.offset`` [m] along the first axis of ``path.plane``: the arm starts
    that far from X_d(0), at rest. q0 has size nq (rad per revolute joint, m per prismatic one).

    Checked always: the path covers the run (a CSV file's times; ``check_span``) and the tip
    at q0 is where the experiment says the arm starts, within :data:`START_TOLERANCE`. With
    ``check`` (default), also every sample of the path against the workspace
    (:func:`~lcp_control.paths.feasibility.check_reachable`, one inverse kinematics per 50 ms of
    path and at every waypoint); ``check=False`` skips it for an experiment already checked.
    The voltage the path needs is checked by :func:`check_drivable`, once the plant is built.

    Raises:
        ParameterError: a malformed ``path.shape`` (:class:`~lcp_control.paths.PathFileError`
            for a bad file), or a path shorter than the run.
        TrajectoryError: the path's start, or a later point, is out of the arm's reach (the
            time and the point named), or q0 is not at the path's start.
    """
    path, duration = experiment.path, experiment.sim.duration
    offset = path_offset(experiment)
    curve = {"center": path.center, "radius": path.radius, "period": path.period,
             "plane": path.plane, "ramp": path.ramp}
    if placed_about_start(experiment):
        # the curve is placed about the start, so the path moves off by −offset
        q0 = start_configuration(experiment, robot, None)
        trajectory = parse_path(path.shape, **(curve | {"center": robot.tip_position(q0) - offset,
                                                        "grow": True}))
    else:
        trajectory = parse_path(path.shape, **curve)
        start = trajectory.sample(np.array([0.0]))[0][0]
        q0 = start_configuration(experiment, robot, start + offset)
    trajectory.check_span(duration)
    check_start(experiment, robot, trajectory, q0)
    if check:
        check_reachable(robot, trajectory, q0, duration, extra_times=trajectory.knot_times())
    return trajectory, q0


def path_offset(experiment: Experiment) -> np.ndarray:
    """Where the arm starts relative to X_d(0) [m]: ``start.offset`` along the first axis of
    ``path.plane``."""
    return experiment.start.offset * np.eye(3)[AXES.index(experiment.path.plane[0])]


def check_start(experiment: Experiment, robot: Robot, trajectory: TaskPath,
                q0: np.ndarray) -> None:
    """Raise :class:`TrajectoryError` unless the tip at ``q0`` is at X_d(0) plus the
    experiment's offset, within :data:`START_TOLERANCE` [m] on the task axes."""
    start = trajectory.sample(np.array([0.0]))[0][0]
    expected = start + path_offset(experiment)
    tip = robot.tip_position(q0)
    rows = list(robot.task_axes)
    miss = float(np.linalg.norm((tip - expected)[rows]))
    if miss > START_TOLERANCE:
        given = experiment.start.offset
        offset = f" plus the stated offset start.offset={given:g} m" if given else ""
        raise TrajectoryError(
            f"the arm does not start on the path: at t = 0 s its tip at q0 is at "
            f"{point_text(tip)} m, {miss * 1e3:.1f} mm from the path's start "
            f"{point_text(start)} m{offset}; give start.q0 with the tip there (or none to "
            f"solve for it), or state the offset with start.offset")


def check_drivable(experiment: Experiment, plant: ElectricPlant, trajectory: TaskPath,
                   q0: np.ndarray) -> None:
    """Raise :class:`TrajectoryError` when perfect tracking of ``trajectory`` would need more
    than a motor's voltage limit (:func:`~lcp_control.paths.feasibility.check_feasible`), naming the
    joint, the time and the path point.

    Checked from the arm on the path at t = 0 (the inverse kinematics of X_d(0) from ``q0``:
    an initial offset is the controller's to close, not the path's), on a grid of
    :data:`DRIVE_CHECK_DT` [s] (coarser when needed to keep it to :data:`DRIVE_CHECK_SAMPLES`
    samples) over the run or until the path only repeats itself (``repeats_after``, plus
    :data:`DRIVE_CHECK_MARGIN`).
    """
    robot = plant.robot
    start = trajectory.sample(np.array([0.0]))[0][0]
    on_path = q0 if not experiment.start.offset else robot.inverse_kinematics(start, q0)[0]
    horizon = min(experiment.sim.duration, trajectory.repeats_after() + DRIVE_CHECK_MARGIN)
    dt = max(DRIVE_CHECK_DT, horizon / DRIVE_CHECK_SAMPLES)
    check_feasible(plant, trajectory, on_path, horizon, dt)


def start_configuration(experiment: Experiment, robot: Robot,
                        target: np.ndarray | None) -> np.ndarray:
    """q0 (size nq): ``start.q0`` when given; else the inverse kinematics of the tip position
    ``target`` [m] from ``start.guess`` (:meth:`~lcp_control.model.robot.Robot.inverse_kinematics`);
    without a target, ``start.guess`` or the robot's neutral pose.

    Raises:
        TrajectoryError: ``target`` is farther than 1 µm from what the arm reaches.
    """
    start = experiment.start
    if start.q0 is not None:
        return np.asarray(start.q0, dtype=float)
    guess = None if start.guess is None else np.asarray(start.guess, dtype=float)
    if target is None:
        return robot.neutral() if guess is None else guess
    q0, residual = robot.inverse_kinematics(target, guess)
    if residual > 1e-6:
        raise TrajectoryError(
            f"at t = 0 s the path's start point {np.round(target, 4).tolist()} m is not "
            f"reachable by {robot.name!r}: closest reachable point is {residual * 1e3:.1f} mm "
            f"away")
    return q0


# --- 3. plant -------------------------------------------------------------------------------------
def build_plant(experiment: Experiment, robot: Robot) -> ElectricPlant:
    """Stage 3: the true plant of ``experiment`` on ``robot`` (the arm of :func:`setup_robot`).

    Gives the :class:`~lcp_control.model.plant.ElectricPlant` of the robot with its motors (the
    paper's, or ``plant.motors`` per joint), the disturbance φ(t) [V] parsed from
    ``plant.disturbance``, the payload ``plant.payload`` (none for 0 kg) and the drive
    ``plant.drive`` (friction, a flexible gear, the URDF's dynamics). ``sim.dt`` and
    ``sim.duration`` [s] are checked against the motors' electrical time constant
    (:func:`~lcp_control.sim.engine.check_step`) and against the drive's friction and stiffness
    (:func:`~lcp_control.model.drive.check_drive_step`, link inertia at the neutral pose).
    """
    spec, sim = experiment.plant, experiment.sim
    motors = MotorSet.for_robot(robot, overrides=spec.motors)
    disturbance = (None if spec.disturbance is None
                   else parse_disturbance(spec.disturbance, robot.nv))
    payload = spec.payload if spec.payload is not None and spec.payload.mass else None
    plant = ElectricPlant(robot, motors, disturbance, payload, spec.drive)
    check_step(plant, sim.dt, sim.duration)
    plant.check_step(sim.dt)  # friction and stiffness against RK4's stability at dt, now
    return plant


def true_disturbance_bound(experiment: Experiment, plant: ElectricPlant) -> float:
    """max over the run of ‖φ(t)‖ [V] at the stage times (0 without a disturbance)."""
    if plant.disturbance is None:
        return 0.0
    sim = experiment.sim
    steps = int(round(sim.duration / sim.dt))
    largest = 0.0
    for begin in range(0, steps, CHUNK_STEPS):  # chunk by chunk: a long run fits in memory
        times = stage_times(0.0, sim.dt, begin, min(begin + CHUNK_STEPS, steps))
        table = disturbance_table(plant.disturbance, times, plant.nv)
        largest = max(largest, float(np.max(np.linalg.norm(table, axis=1))))
    return largest


# --- 4. controller --------------------------------------------------------------------------------
def build_controller(
    experiment: Experiment,
    robot: Robot,
    plant: ElectricPlant,
    *,
    disturbance_norm: float | None = None,
) -> Law:
    """Stage 4: the law ``law.name`` on its nominal model (:func:`nominal_model`), built
    through the law registry (:mod:`lcp_control.control.registry`) like every law:
    ``factory(nominal, law.kp, **law.parameters)``, the run supplying the context the
    factory asks for (the run's ``duration``, the ``true_plant``, and the true max ‖φ(t)‖
    ``disturbance_norm`` [V]: the caller's when given, else :func:`true_disturbance_bound`).

    Raises:
        ParameterError: an entry of ``law.parameters`` that the law does not accept, naming
            the law and the parameters it accepts.
        LawError: the law does not return a Law.
    """
    law = resolve_law(experiment.law.name)
    check_law_parameters(experiment.law.parameters, [law])
    nominal = nominal_model(experiment, robot, plant.motors)

    def context(name: str) -> object:
        if name == "duration":
            return experiment.sim.duration
        if name == "true_plant":
            return plant
        return (disturbance_norm if disturbance_norm is not None
                else true_disturbance_bound(experiment, plant))

    return law.build(nominal, experiment.law.kp, context=context, **experiment.law.parameters)


def for_law(experiment: Experiment, law: RegisteredLaw | None = None) -> Experiment:
    """``experiment`` as its law takes it: ``law.parameters`` narrowed to the entries the
    law's factory accepts; ``experiment`` itself when they all are. A study shares one
    ``law.parameters`` among its laws and builds each run from this."""
    law = law or resolve_law(experiment.law.name)
    given = law.select(experiment.law.parameters)
    if given == experiment.law.parameters:
        return experiment
    return dataclasses.replace(experiment, law=dataclasses.replace(experiment.law,
                                                                   parameters=given))


def nominal_model(experiment: Experiment, robot: Robot, motors: MotorSet) -> NominalModel:
    """The law's model of ``robot`` and ``motors`` (``law.nominal``): exact; Ĵ and K̂_r
    scaled by ``jacobian_scale`` and ``k_r_scale``; link lengths off by ±``link_error``; or
    K̂_r off joint by joint by ``k_r_factors``."""
    spec = experiment.law.nominal
    if spec.model == "uncertain":
        return NominalModel(robot, motors, jacobian_scale=spec.jacobian_scale,
                            k_r_scale=spec.k_r_scale)
    if spec.model == "kinematic":
        return NominalModel(robot.with_link_errors(spec.link_error), motors)
    if spec.model == "motor":
        factors = np.resize(np.asarray(spec.k_r_factors, dtype=float), robot.nv)
        return NominalModel(robot, motors, k_r_scale=factors)
    return NominalModel(robot, motors)


# --- 5. run: what the controller receives, and the record -----------------------------------------
def build_sensing(experiment: Experiment) -> tuple[Sensing | None, Sampling | None]:
    """Stage 5: the measurement chains and the digital control of ``experiment``.

    Gives (``sensing``, ``sampling``): ``experiment.sensing``, None when every signal is exact
    and the rates are the plant's own; ``experiment.sampling``, None for continuous-time
    control. (None, None) is the paper's exact continuous-time feedback.

    Raises:
        ParameterError: the "difference" estimator or a delay without a rate, or a rate above
            1/dt [Hz] or not a whole number of steps ``sim.dt`` per sample.
    """
    sensing, sampling, sim = experiment.sensing, experiment.sampling, experiment.sim
    if sampling is None and sensing.estimator == "difference":
        raise ParameterError(NEEDS_RATE)
    if sampling is not None:
        sampling.every(sim.dt)  # refuses a rate above 1/dt or not a whole number of steps
        if sampling.delay >= sim.duration * sampling.rate:
            raise ParameterError(
                f"sampling.delay={sampling.delay} samples ({sampling.delay / sampling.rate:.6g} "
                f"s at {sampling.rate:g} Hz) is as long as the run (sim.duration="
                f"{sim.duration:g} s) or longer: no voltage would arrive; expected fewer than "
                f"{sim.duration * sampling.rate:.0f} samples")
    return (None if sensing.ideal else sensing), sampling


def build_run(
    experiment: Experiment,
    *,
    robot: Robot | None = None,
    check_path: bool = True,
    law: Law | Callable[..., Law] | None = None,
) -> Run:
    """One run of ``experiment``: the stages of this module, in order, joined into a
    :class:`Run`.

    ``robot``, when given, is the arm ``robot.source`` names (loaded once by the caller).
    The experiment is checked against the robot first (:func:`setup_robot`), then the path
    against the workspace (:func:`plan_path`) and the motors (:func:`check_drivable`);
    ``check_path=False`` skips the latter two for an experiment already checked, as a study
    does for its runs after the first. ``law`` replaces the law the experiment names: a
    Law used as it is, or a factory ``factory(nominal, kp, **law.parameters)``
    (the contract of :mod:`lcp_control.control.registry`).
    """
    scenario = check_scenario(experiment.scenario.name) if law is None else "custom"
    robot = setup_robot(experiment, robot)
    trajectory, q0 = plan_path(experiment, robot, check=check_path)
    plant = build_plant(experiment, robot)
    if check_path:
        check_drivable(experiment, plant, trajectory, q0)
    disturbance_norm = true_disturbance_bound(experiment, plant)
    if law is None:
        controller = build_controller(experiment, robot, plant,
                                      disturbance_norm=disturbance_norm)
    elif isinstance(law, Law):
        controller = law
    else:
        controller = law(nominal_model(experiment, robot, plant.motors), experiment.law.kp,
                         **experiment.law.parameters)
        if not isinstance(controller, Law):
            raise ParameterError(f"law={law!r} returned a {type(controller).__name__}: "
                                 f"expected a lcp_control Law")
    sensing, sampling = build_sensing(experiment)
    described = controller.describe()  # a law of a basis names it and its size
    basis, terms = described.get("basis"), described.get("terms")
    name = run_name(scenario, basis, terms) if law is None else type(controller).__name__
    return Run(name, scenario, experiment, robot, plant, controller, trajectory, q0, basis,
               terms, sensing, sampling, disturbance_norm)


# --- 6. the one way to run an experiment ------------------------------------------------------
#: A law given in place of the experiment's: a Law, or a factory
#: ``factory(nominal, kp, **law.parameters)``.
LawLike = Law | Callable[..., Law]


def simulate(experiment: Experiment, *, law: LawLike | None = None,
             robot: Robot | None = None) -> SimulationResult:
    """Run ``experiment`` once and return its result.

    Args:
        experiment: What to run (:class:`~lcp_control.experiment.definition.Experiment`).
        law: A law in place of ``experiment.law.name``: a Law used as it is, or a
            factory called with the experiment's nominal model, ``law.kp`` and
            ``law.parameters``.
        robot: The arm ``robot.source`` names, already loaded (else it is loaded).

    Raises:
        ParameterError, TrajectoryError, LawError: the experiment does not suit the arm,
            naming the field.
    """
    return simulate_batch([experiment], laws=None if law is None else [law], robot=robot)[0]


def simulate_batch(experiments: Sequence[Experiment], *,
                   laws: Sequence[LawLike | None] | None = None, robot: Robot | None = None,
                   threads: int = 1) -> list[SimulationResult]:
    """Run every experiment as one batch of the compiled engine; results in order.

    Runs that share their duration, step and recording advance together (a Python law's
    runs in lock-step); ``threads`` workers share the batch (results do not depend on it).
    ``laws``, when given, has one entry per experiment (None: the experiment's own law).
    ``robot`` is the arm they all name, if already loaded; else each arm is loaded once.
    A run that diverges keeps its samples up to the failure and says so in ``diverged``;
    the other runs go on. Each result's ``provenance["experiment"]`` is the TOML text of its
    experiment (:meth:`~lcp_control.experiment.definition.Experiment.to_toml`), saved with it.
    """
    laws = list(laws) if laws is not None else [None] * len(experiments)
    if len(laws) != len(experiments):
        raise ParameterError(f"laws: {len(laws)} given for {len(experiments)} experiments; "
                             f"expected one per experiment (None: its own law)")
    robots: dict[tuple, Robot] = {}
    loops, groups = [], {}
    for k, (experiment, law) in enumerate(zip(experiments, laws, strict=True)):
        spec = experiment.robot
        key = (spec.source, spec.tip)
        if key not in robots:
            robots[key] = robot if robot is not None else load_robot(spec.source, spec.tip)
        run = build_run(experiment, robot=robots[key], law=law)
        loops.append(run.loop())
        sim = experiment.sim
        groups.setdefault((sim.duration, sim.dt, sim.record_every), []).append(k)
    results: list[SimulationResult | None] = [None] * len(experiments)
    for (duration, dt, every), members in groups.items():
        done = simulate_loops([loops[k] for k in members], duration, dt, record_every=every,
                            threads=threads)
        for k, result in zip(members, done, strict=True):
            # the experiment that made it, so a saved result says how to make it again
            result.provenance.setdefault("experiment", experiments[k].to_toml())
            results[k] = result
    return results  # type: ignore[return-value]
