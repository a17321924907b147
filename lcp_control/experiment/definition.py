"""One experiment, described once: a typed, nested tree that a TOML file holds.

An :class:`Experiment` says everything a run needs, grouped by what it describes::

    robot     which arm, its tip frame and controlled task axes        (RobotSpec)
    path      the desired path X_d(t)                                  (PathSpec)
    start     where and how the arm starts                             (StartSpec)
    plant     the truth: motors, drive, payload, disturbance           (PlantSpec)
    law       the law by name, its gain, nominal model and parameters  (LawSpec)
    sensing   what the controller receives                             (Sensing)
    sampling  digital control, or none for the continuous-time law     (Sampling | None)
    sim       run length, RK4 step, recording                          (SimSpec)

Each part is the toolkit's own typed class where one exists
(:class:`~lcp_control.model.drive.Friction`,
:class:`~lcp_control.model.drive.Flexibility`, :class:`~lcp_control.sim.sensing.SensorModel`,
:class:`~lcp_control.sim.sensing.Sampling`, :class:`~lcp_control.model.plant.Payload`,
:class:`~lcp_control.model.motors.MotorParameters`), so each default and each check is written
once, in that class. The defaults reproduce the paper's study on the shipped SCARA.

Every field has a dotted name (``plant.drive.friction.coulomb``) that the file, ``lcp-bench
--set``/``--sweep``/``--vary`` and :meth:`Experiment.replace` share; ``law.NAME`` for a name
that is no field of the law is its parameter ``law.parameters.NAME``
(``law.gamma``). :meth:`Experiment.load` reads a TOML file (unknown keys refused, every error
naming the file, line and dotted field), :meth:`Experiment.save` writes one that reads back
equal, and :func:`json_schema` is the file's schema for editors.

TOML rather than YAML: Python reads it with the standard library (``tomllib``), it has no
implicit typing (``no`` stays a text, ``1e3`` a number), and ``pyproject.toml`` has made its
tables familiar. It has no null: a file writes ``"none"`` for an absent optional part.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from lcp_control.control.scenario import NOMINAL_MODELS, Scenario
from lcp_control.core import toml_text, typed
from lcp_control.core.exceptions import ParameterError
from lcp_control.core.units import units_table
from lcp_control.model.drive import Drive
from lcp_control.model.motors import MotorParameters
from lcp_control.model.plant import Payload
from lcp_control.model.validation import check_number, check_vector, check_whole
from lcp_control.sim.sensing import Sampling, Sensing

#: What a start pose's current may be (:class:`StartSpec`).
START_CURRENTS = ("zero", "hold")


@dataclass(frozen=True)
class RobotSpec:
    """The arm.

    Attributes:
        source: A robot's name (``scara``, shipped; an arm of example-robot-data such as
            ``ur5``, ``panda``) or the path of a URDF file.
        tip: The tracked frame (none: the robot's own, the last frame of its chain).
        axes: The controlled task axes, a subset of ``xyz`` in order.
    """

    source: str = "scara"
    tip: str | None = None
    axes: str = "xyz"

    def __post_init__(self) -> None:
        if not self.source.strip():
            raise ParameterError("robot.source='': expected a robot's name or a URDF path")
        if not self.axes or any(a not in "xyz" for a in self.axes) or len(set(self.axes)) \
                != len(self.axes):
            raise ParameterError(f"robot.axes={self.axes!r}: expected distinct axes of 'xyz'")


@dataclass(frozen=True)
class PathSpec:
    """The desired path X_d(t), world frame.

    Attributes:
        shape: The path in text form (:func:`lcp_control.paths.parse_path`): ``circle`` (the
            paper's, from the fields below), ``figure-eight``,
            ``waypoints:X,Y,Z/DWELL;...@v=V,a=A``, ``csv:FILE`` or ``module:function``; every
            path but a centerless circle or figure-eight is in world coordinates [m].
        center: A circle's or figure-eight's center [m] (none: about the tip's start, the
            curve growing from zero radius).
        radius: Its radius [m].
        period: The time of one turn [s].
        ramp: The time [s] over which its speed ramps up from rest, so Ẋ_d has no step.
        plane: Its plane, two task axes (``xy``, ``xz``, ``yz``).
    """

    shape: str = "circle"
    center: tuple[float, float, float] | None = (0.45, 0.15, 0.37)
    radius: float = 0.10
    period: float = 5.0
    ramp: float = 0.5
    plane: str = "xy"

    def __post_init__(self) -> None:
        if not self.shape.strip():
            raise ParameterError("path.shape='': expected a path in text form, e.g. 'circle', "
                                 "'waypoints:0.5,0.1,0.3;0.4,0.3,0.3@v=0.2,a=1' or 'csv:path.csv'")
        from lcp_control.paths import path_kind  # a text form's kind, named now; built by plan_path

        path_kind(self.shape)
        if self.center is not None:
            check_vector("path.center", self.center, 3, "a point [m] in the world frame")
        check_number("path.radius", self.radius)
        check_number("path.period", self.period)
        check_number("path.ramp", self.ramp, strict=False)


@dataclass(frozen=True)
class StartSpec:
    """Where and how the arm starts.

    Attributes:
        q0: The start configuration [rad, m on a prismatic joint] (none: solved by inverse
            kinematics for the path's start from ``guess``, or ``guess`` itself for a curve
            placed about the start).
        guess: The inverse-kinematics guess [rad, m on a prismatic joint]; on the SCARA it
            picks the elbow-left branch.
        offset: How far [m] from X_d(0) the arm starts, along the first axis of the path's
            plane (0: on the path, the paper's start).
        current: The motor currents at t = 0: ``zero`` (I_a(0) = 0, the paper's) or ``hold``
            (a settled start: the loop first runs on the constant X_d(0) from the currents
            that hold q0 against gravity, for ``settle`` seconds, and the run begins from that
            state; the settling is not part of the metrics or the record).
        settle: The settling time [s] of a ``hold`` start.
    """

    q0: tuple[float, ...] | None = None
    guess: tuple[float, ...] | None = (0.3, 1.2, 0.1)
    offset: float = 0.0
    current: Literal["zero", "hold"] = "zero"
    settle: float = 1.0

    def __post_init__(self) -> None:
        check_number("start.offset", self.offset, strict=False)
        check_number("start.settle", self.settle)
        if self.current not in START_CURRENTS:
            raise ParameterError(f"start.current={self.current!r}: expected one of "
                                 f"{list(START_CURRENTS)}")


@dataclass(frozen=True)
class PlantSpec:
    """The truth the law is run on.

    Attributes:
        motors: Motor and gear per joint name (:class:`~lcp_control.model.motors.MotorParameters`);
            a joint not named has the paper's motor.
        drive: Friction, a flexible gear and the URDF's own dynamics, every value on the
            motor side (:class:`~lcp_control.model.drive.Drive`).
        payload: A point mass picked up by the tip (none: none).
        disturbance: The voltage disturbance φ(t) [V] of eq. (4) in text form, e.g.
            ``step:0.5@2+noise:0.2:20`` (none: none).
    """

    motors: dict[str, MotorParameters] = field(default_factory=dict)
    drive: Drive = field(default_factory=Drive)
    payload: Payload | None = None
    disturbance: str | None = None

    def __post_init__(self) -> None:
        typed.check_parts(self)
        if not isinstance(self.motors, Mapping):
            raise ParameterError(f"plant.motors={self.motors!r}: expected a table joint name "
                                 f"→ MotorParameters")
        for name, motor in self.motors.items():
            if not isinstance(motor, MotorParameters):
                raise ParameterError(f"plant.motors.{name} is a {type(motor).__name__}: "
                                     f"expected MotorParameters")
        if self.disturbance is not None:
            from lcp_control.model.disturbances import parse_disturbance

            parse_disturbance(self.disturbance, 1)  # its grammar, checked now


@dataclass(frozen=True)
class NominalSpec:
    """The law's model of the plant.

    Attributes:
        model: ``exact`` (the true arm and motors), ``uncertain`` (Ĵ and K̂_r scaled by the
            two factors below), ``kinematic`` (link lengths off by ±``link_error``) or
            ``motor`` (K̂_r off joint by joint by ``k_r_factors``).
        jacobian_scale: Ĵ = scale · J of the ``uncertain`` model [1].
        k_r_scale: K̂_r = scale · K_r of the ``uncertain`` model [1].
        link_error: The ``kinematic`` model's relative link-length error [1], alternating ±.
        k_r_factors: The ``motor`` model's factors of K̂_r [1], cycled over the joints.
    """

    model: Literal["exact", "uncertain", "kinematic", "motor"] = "exact"
    jacobian_scale: float = 0.5
    k_r_scale: float = 0.25
    link_error: float = 0.1
    k_r_factors: tuple[float, ...] = (0.6, 1.4, 1.0)

    def __post_init__(self) -> None:
        if self.model not in NOMINAL_MODELS:
            raise ParameterError(f"law.nominal.model={self.model!r}: expected one of "
                                 f"{list(NOMINAL_MODELS)}")
        check_number("law.nominal.jacobian_scale", self.jacobian_scale)
        check_number("law.nominal.k_r_scale", self.k_r_scale)
        if not -1.0 < self.link_error < 1.0:
            raise ParameterError(f"law.nominal.link_error={self.link_error!r}: expected a "
                                 f"relative error in (−1, 1)")
        if not self.k_r_factors or not all(f > 0 for f in self.k_r_factors):
            raise ParameterError(f"law.nominal.k_r_factors={self.k_r_factors!r}: expected "
                                 f"factors > 0")


@dataclass(frozen=True)
class LawSpec:
    """The law, by name, and what it is built from.

    Attributes:
        name: A law of the registry (:mod:`lcp_control.control.registry`): ``legendre`` (the
            paper's), ``no-robust`` (u_r = 0), ``conventional`` (eq. 8), a baseline
            (``fixed-bound``, ``function-approximation``, ``computed-torque``), a name
            registered by an installed package, or an import path ``package.module:Law``.
        kp: K_p [1/s] on each task axis.
        nominal: The nominal model the law is built on.
        parameters: The law's own parameters by name, in its own units (its factory's
            signature: the Legendre law's ``gamma`` [V²/m²], ``lam`` [m²/s], ``beta`` [1/s],
            ``terms``, ``basis``, ...); a parameter it does not take is refused.
    """

    name: str = "legendre"
    kp: float = 20.0
    nominal: NominalSpec = field(default_factory=NominalSpec)
    parameters: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        typed.check_parts(self)
        check_number("law.kp", self.kp)
        for key in self.parameters:
            if not (isinstance(key, str) and key.isidentifier()):
                raise ParameterError(f"law.parameters: key {key!r} is not a parameter name "
                                     f"(expected a Python identifier)")


@dataclass(frozen=True)
class SimSpec:
    """The simulation.

    Attributes:
        duration: Length of the run [s]: two turns of the paper's circle.
        dt: RK4 step [s]. C_f agrees to 6 digits with dt/4 (benchmarks/convergence.py); RK4
            stays well inside its stability limit on the 3 ms electrical time constant.
        record_every: Keep every n-th step's sample in the result [steps] (the metrics still
            use every step), so a long run fits in memory.
    """

    duration: float = 10.0
    dt: float = 2e-3
    record_every: int = 1

    def __post_init__(self) -> None:
        check_number("sim.duration", self.duration)
        check_number("sim.dt", self.dt)
        check_whole("sim.record_every", self.record_every, low=1)


@dataclass(frozen=True)
class Experiment:
    """One experiment: everything a run needs (module docstring). The defaults are the
    paper's study on the shipped SCARA: the Legendre law on the exact nominal model.

    Attributes:
        robot: The arm.
        path: The desired path X_d(t).
        start: Where and how the arm starts.
        plant: The truth: motors, drive, payload, disturbance.
        law: The law, its gain, nominal model and parameters.
        sensing: What the controller receives (default: the exact signals).
        sampling: Digital control (none: the continuous-time law at every RK4 stage).
        sim: Run length, RK4 step and recording.
    """

    robot: RobotSpec = field(default_factory=RobotSpec)
    path: PathSpec = field(default_factory=PathSpec)
    start: StartSpec = field(default_factory=StartSpec)
    plant: PlantSpec = field(default_factory=PlantSpec)
    law: LawSpec = field(default_factory=LawSpec)
    sensing: Sensing = field(default_factory=Sensing)
    sampling: Sampling | None = None
    sim: SimSpec = field(default_factory=SimSpec)

    def __post_init__(self) -> None:
        typed.check_parts(self)

    # --- dotted fields --------------------------------------------------------------------
    def replace(self, changes: Mapping[str, Any] | None = None, /, **parts: Any) -> Experiment:
        """A copy with fields replaced: ``changes`` by dotted name
        (``{"sim.duration": 2.0, "plant.drive.friction.coulomb": 0.05}``, values typed or as
        a file writes them) and whole parts by keyword (``sim=SimSpec(duration=2.0)``).

        Raises:
            ParameterError: an unknown field (with the closest name, or where a field of the
                former flat setup moved), a value of the wrong type, or one its class refuses.
        """
        if not changes and not parts:
            return self
        data = self.to_data()
        for name, part in parts.items():
            data[name] = typed.to_data(part) if typed.is_node(type(part)) else part
        for dotted, value in (changes or {}).items():
            typed.set_dotted(data, Experiment, dotted, value, extra=_spill, where=_WHERE)
        return typed.build(Experiment, data, where=_WHERE)

    def get(self, dotted: str) -> Any:
        """The value of the dotted field (None where an optional part is absent)."""
        typed.leaf_type(Experiment, dotted, extra=_spill, where=_WHERE)
        return typed.get(self, dotted, extra=_spill)

    # --- the scenario ---------------------------------------------------------------------
    @property
    def scenario(self) -> Scenario:
        """The nominal model and the law, as the scenario grid names them."""
        return Scenario(self.law.nominal.model, self.law.name)

    def with_scenario(self, scenario: Scenario | str) -> Experiment:
        """This experiment with the law and nominal model of ``scenario`` (a
        :class:`~lcp_control.control.scenario.Scenario` or its text, ``"uncertain"``,
        ``"uncertain-fixed-bound"``)."""
        scenario = Scenario.parse(scenario) if isinstance(scenario, str) else scenario
        nominal = dataclasses.replace(self.law.nominal, model=scenario.model)
        return dataclasses.replace(self, law=dataclasses.replace(self.law, name=scenario.law,
                                                                 nominal=nominal))

    # --- files ----------------------------------------------------------------------------
    def to_data(self, *, defaults: bool = True) -> dict:
        """The experiment as plain tables (what its TOML file holds); ``defaults=False``
        keeps only the fields that differ from the defaults."""
        return typed.to_data(self, defaults=defaults)

    @classmethod
    def from_data(cls, data: Mapping[str, Any], *, source: str | None = None,
                  lines: Mapping[str, int] | None = None) -> Experiment:
        """The experiment of plain tables (missing fields keep their defaults).

        Raises:
            ParameterError: naming the dotted field (and ``source``'s line), what was
                expected and the value given.
        """
        if "study" in data:
            where = typed.Where(source, lines)
            raise ParameterError(f"{where.at('study')}: a study's design, not a field of the "
                                 f"experiment: run the file with lcp-bench run, or read it with "
                                 f"lcp_control.study.design.read_design")
        return typed.build(cls, data, where=typed.Where(source, lines, RENAMED))

    def to_toml(self, *, defaults: bool = True) -> str:
        """The TOML text of :meth:`to_data`; reading it back gives an equal experiment."""
        return toml_text.dumps(self.to_data(defaults=defaults),
                               header="An lcp-control experiment (lcp_control.Experiment).")

    @classmethod
    def from_toml(cls, text: str, *, source: str = "<text>") -> Experiment:
        import tomllib

        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as error:
            raise ParameterError(f"{source}: not a TOML file: {error}") from None
        return cls.from_data(data, source=source, lines=toml_text.key_lines(text))

    def save(self, path: str | Path) -> Path:
        """Write the experiment to the TOML file ``path`` (every field, defaults included)."""
        from lcp_control.core.files import write_atomic

        return write_atomic(path, self.to_toml())

    @classmethod
    def load(cls, path: str | Path) -> Experiment:
        """The experiment of the TOML file ``path``.

        Raises:
            ParameterError: the file is missing or not TOML, or a field is unknown, of the
                wrong type or out of range: one line naming the file, the line and the field.
        """
        data, lines, _ = toml_text.read(path)
        return cls.from_data(data, source=str(path), lines=lines)

    def __repr__(self) -> str:
        return typed.short_repr(self, _default())


@functools.cache
def _default() -> Experiment:
    return Experiment()


def _spill(cls: type) -> str | None:
    """The table where a class's unknown dotted keys go: a law's parameters."""
    return "parameters" if cls is LawSpec else None


def json_schema() -> dict:
    """The JSON Schema of an experiment file (draft 2020-12), each field with its type,
    default, unit (``x-unit``) and documentation."""
    return typed.schema(Experiment, title="lcp-control experiment")


def field_type(dotted: str) -> Any:
    """The type of the dotted field (``float`` for ``sim.duration``), checked."""
    return typed.leaf_type(Experiment, dotted, extra=_spill, where=_WHERE)


def field_unit(dotted: str) -> str | None:
    """The unit of the dotted field, from its class's docstring (None: unitless or a law's
    own parameter)."""
    head, _, name = dotted.rpartition(".")
    cls: Any = Experiment
    for key in head.split(".") if head else ():
        info = next((f for f in typed.fields_of(cls) if f.name == key), None)
        if info is None:
            return None
        cls = typed.split_optional(info.type)[1]
        if not typed.is_node(cls):
            return None
    info = next((f for f in typed.fields_of(cls) if f.name == name), None) \
        if typed.is_node(cls) else None
    if info is not None and info.unit == "signal unit":  # a sensor chain's: its signal's
        from lcp_control.sim.sensing import MEASURED

        return MEASURED[head.rpartition(".")[2]]
    return info.unit if info else None


def field_units() -> dict[str, str]:
    """The unit of every numeric field by its dotted name, for result files."""
    return {name: unit for name, info in typed.leaves(Experiment)
            if typed.holds_numbers(info.type) and (unit := field_unit(name)) is not None}


def result_units() -> dict:
    """The ``"units"`` entry of a result file: the suffix rule and the keys' units
    (:func:`lcp_control.core.units.units_table`), and every numeric field of the experiment by
    its dotted name (``"experiment"``, :func:`field_units`)."""
    return {**units_table(), "experiment": field_units()}


def numeric_fields() -> dict[str, Any]:
    """Every dotted field that holds a number (int or float, possibly none) → its type."""
    out = {}
    for name, info in typed.leaves(Experiment):
        optional, inner = typed.split_optional(info.type)
        if inner in (int, float):
            out[name] = inner
    return out


#: Where each field of the former flat ``Setup`` lives now (CHANGELOG.md has the table).
RENAMED: dict[str, str] = {
    "tip": "robot.tip", "axes": "robot.axes",
    "duration": "sim.duration", "dt": "sim.dt", "record_every": "sim.record_every",
    "center": "path.center", "radius": "path.radius", "period": "path.period",
    "ramp": "path.ramp", "plane": "path.plane",
    "q_guess": "start.guess", "q0": "start.q0", "initial_offset": "start.offset",
    "kp": "law.kp", "gamma": "law.gamma", "lam": "law.lam", "beta": "law.beta",
    "initial_scale": "law.initial_scale", "seed": "law.seed", "basis": "law.basis",
    "terms": "law.terms", "basis_horizon": "law.basis_horizon", "leakage": "law.leakage",
    "leakage_gain": "law.leakage_gain", "projection_bound": "law.projection_bound",
    "uncertain_jacobian_scale": "law.nominal.jacobian_scale",
    "uncertain_k_r_scale": "law.nominal.k_r_scale", "kinematic_error": "law.nominal.link_error",
    "k_r_errors": "law.nominal.k_r_factors", "motors": "plant.motors",
    "law_parameters": "law.parameters", "rate": "sampling.rate", "delay": "sampling.delay",
    "position_noise": "sensing.x.noise", "position_bias": "sensing.x.bias",
    "joint_noise": "sensing.q.noise", "joint_bias": "sensing.q.bias",
    "current_noise": "sensing.i.noise", "current_bias": "sensing.i.bias",
    "encoder_counts": "sensing.q.counts", "adc_bits": "sensing.i.bits",
    "adc_range": "sensing.i.range", "current_bandwidth": "sensing.i.bandwidth",
    "position_bandwidth": "sensing.x.bandwidth", "estimator": "sensing.estimator",
    "derivative_tau": "sensing.tau", "noise_seed": "sensing.seed",
    "motor_encoder": "sensing.motor_encoder", "disturbance": "plant.disturbance",
    "disturbance_bound": "law.disturbance_bound", "bound_norm": "law.bound_norm",
    "payload": "plant.payload.mass", "payload_time": "plant.payload.time",
    "friction_coulomb": "plant.drive.friction.coulomb",
    "friction_static": "plant.drive.friction.static",
    "friction_viscous": "plant.drive.friction.viscous",
    "stribeck_velocity": "plant.drive.friction.stribeck_velocity",
    "friction_smoothing": "plant.drive.friction.smoothing",
    "friction_side": "plant.drive.friction.side", "friction_model": "plant.drive.friction.model",
    "friction_presliding": "plant.drive.friction.presliding",
    "bristle_damping": "plant.drive.friction.bristle_damping",
    "joint_stiffness": "plant.drive.flexibility.stiffness",
    "spring_damping": "plant.drive.flexibility.damping",
    "backlash": "plant.drive.flexibility.backlash",
    "backlash_corner": "plant.drive.flexibility.corner",
    "urdf_dynamics": "plant.drive.urdf_dynamics", "energy_balance": "plant.drive.energy",
}
_WHERE = typed.Where(renamed=RENAMED)
typed.refuse_unknown_keywords(Experiment, RENAMED)  # Setup's keywords say where they moved
for _part in (RobotSpec, PathSpec, StartSpec, PlantSpec, NominalSpec, LawSpec, SimSpec):
    typed.refuse_unknown_keywords(_part)
