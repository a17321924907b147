"""The electrically driven robot: rigid-body dynamics plus one DC motor per joint.

State Z = (q, q̇, I_a) (eq. 1), input the motor voltages v. With the motor matrices of
:mod:`lcp_control.model.motors` (all diagonal), eq. (2) divided by r reads

    (D(q) + J_m r⁻²) q̈ + C(q, q̇) q̇ + G(q) = K_b r⁻¹ I_a − (B_m r⁻² + d) q̇      (eq. 2)
    L İ_a = v − R I_a − K_b r⁻¹ q̇ − φ(t)                                      (eq. 4)

The mechanics are solved by Pinocchio's ABA on a copy of the robot model whose ``armature`` is
J_m/r² (Pinocchio adds it to the diagonal of D); d is the joint damping a URDF may declare in
``<dynamics damping>`` (zero for the paper's SCARA). q lives on the configuration manifold
(size nq); q̇, q̈ and I_a have size nv.

A :class:`~lcp_control.model.drive.Drive` adds what lies between motor and joint: friction τ_f on
the right side of eq. (2), or Spong's flexible joint, which splits eq. (2) into the link's and
the rotor's equation and puts θ̇ into eq. (4)'s back-EMF (:mod:`lcp_control.model.drive`). The
URDF's ``<dynamics damping friction>`` are applied by default (``Drive.urdf_dynamics``).

A :class:`Payload` makes the rigid body change during the run: from its ``time`` on, the
dynamics are those of the arm carrying a point mass at the tip frame
(:meth:`~lcp_control.model.robot.Robot.with_payload`), a real change of D, C and G, not a voltage.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from lcp_control import _engine
from lcp_control.core.exceptions import ParameterError
from lcp_control.core.typed import refuse_unknown_keywords
from lcp_control.model.drive import (
    BACKLASH_TRAVEL_FRACTION,
    ENERGY_TERMS,
    Drive,
    check_drive_step,
    link_inertia,
    spring_potential,
)
from lcp_control.model.model_spec import model_spec
from lcp_control.model.motors import MotorSet
from lcp_control.model.robot import Robot, joint_mass_matrix

Disturbance = Callable[[float], np.ndarray]


@refuse_unknown_keywords
@dataclass(frozen=True)
class Payload:
    """A point mass the tip picks up during the run (held from then on).

    Attributes:
        mass: The point mass [kg] at the tip frame's origin (0: none).
        time: When the tip picks it up [s].
    """

    mass: float
    time: float = 0.0

    def __post_init__(self) -> None:
        for name, value in (("payload mass", self.mass), ("payload time", self.time)):
            if isinstance(value, bool) or not np.isfinite(value) or value < 0:
                raise ParameterError(f"{name}={value!r}: expected a finite number ≥ 0")


class ElectricPlant:
    """Robot + motors: computes (q̇, q̈, İ_a) for a state and motor voltages.

    Args:
        robot: The true robot (kinematics and rigid-body dynamics).
        motors: The true motors, one per degree of freedom.
        disturbance: Optional external voltage disturbance φ(t) [V], a function of time [s]
            returning an array of size nv.
        payload: Optional point mass picked up by the tip during the run.
        drive: Friction, a flexible gear, the URDF's own dynamics (default: rigid joints,
            the URDF's damping and friction applied).
    """

    def __init__(
        self, robot: Robot, motors: MotorSet, disturbance: Disturbance | None = None,
        payload: Payload | None = None, drive: Drive | None = None,
    ) -> None:
        if len(motors) != robot.nv:
            raise ParameterError(
                f"{len(motors)} motors given for {robot.name!r}, which has {robot.nv} degrees "
                f"of freedom {robot.dof_names}: expected one motor per degree of freedom"
            )
        self.robot = robot
        self.motors = motors
        self.disturbance = disturbance
        if payload is not None and not isinstance(payload, Payload):
            raise ParameterError(f"payload is a {type(payload).__name__}: expected a Payload")
        self.payload = payload
        drive = Drive() if drive is None else drive
        if not isinstance(drive, Drive):
            raise ParameterError(f"drive is a {type(drive).__name__}: expected a Drive")
        if drive.flexible and robot.nq != robot.nv:
            raise ParameterError(f"a flexible drive needs nq = nv (θ − q per joint); "
                                 f"{robot.name!r} has nq = {robot.nq}, nv = {robot.nv}")
        self.drive = drive
        self.model = self._with_rotors(robot)
        self.data = self.model.createData()
        self.nq, self.nv = self.model.nq, self.model.nv
        self.v_max = motors.v_max
        # τ = (K_b/r) I_a − (B_m/r² + d) q̇ (eq. 2 divided by r); d is the URDF's <dynamics
        # damping> (Pinocchio parses it but ABA ignores it), its <friction> a Coulomb
        # friction at the joint (drive.py); a flexible drive moves B_m/r² to the rotor.
        urdf = robot.model if drive.urdf_dynamics else None
        self.urdf_damping = np.zeros(robot.nv) if urdf is None else np.asarray(urdf.damping,
                                                                               dtype=float)
        urdf_friction = np.zeros(robot.nv) if urdf is None else np.asarray(urdf.friction,
                                                                           dtype=float)
        rotor_damping = 0.0 if drive.flexible else motors.joint_damping
        self.damping = rotor_damping + self.urdf_damping
        #: The engine's drive dict, every value on the joint side (Drive.joint_side).
        self.drive_spec = drive.joint_side(motors.gear, urdf_friction)
        if drive.flexible:
            self.drive_spec.update(rotor_inertia=motors.armature,
                                   rotor_damping=motors.joint_damping)
            self._check_backlash(motors.gear)
        #: The true model as arrays (:func:`~lcp_control.model.model_spec.model_spec`).
        self.spec = model_spec(self.model, robot.tip_id)
        compiled = {
            "body": self.spec,
            "k_r": motors.k_r, "damping": self.damping, "resistance": motors.resistance,
            "inductance": motors.inductance, "v_max": motors.v_max, "drive": self.drive_spec,
        }
        if payload is not None:
            #: The model from ``payload.time`` on (same kinematics, the tip body heavier).
            self.model_after = self._with_rotors(robot.with_payload(payload.mass))
            compiled["after"] = model_spec(self.model_after, robot.tip_id)
            compiled["switch_time"] = float(payload.time)
        self.compiled = _engine.Plant(compiled)
        #: The drive state's length, states beyond (q, q̇, I_a): θ, θ̇ (flexible), z (LuGre),
        #: then the energy terms (drive.py); its parts by name in ``compiled.drive_state_parts``.
        self.drive_state_size = int(self.compiled.drive_state_size)
        if self.drive.energy and not set(ENERGY_TERMS) <= set(self.compiled.drive_state_parts):
            raise RuntimeError(f"the engine integrates the energy terms "
                               f"{sorted(_engine.ENERGY_TERMS)}, drive.py names {ENERGY_TERMS}")

    def _with_rotors(self, robot: Robot) -> pin.Model:
        model = pin.Model(robot.model)
        # The rotor inertia adds to whatever armature the model carries (zero from a URDF);
        # a flexible drive gives it to the rotor's own equation instead.
        rotors = 0.0 if self.drive.flexible else self.motors.armature
        model.armature = np.asarray(robot.model.armature) + rotors
        return model

    def _check_backlash(self, gear: np.ndarray) -> None:
        """Refuse a backlash wider than :data:`~lcp_control.model.drive.BACKLASH_TRAVEL_FRACTION` of
        a joint's travel (joints with finite limits), naming the joint that allows the least."""
        robot, stated = self.robot, self.drive.flexibility.backlash  # rad at the motor
        backlash = np.asarray(self.drive_spec["backlash"], dtype=float)  # at the joint
        travel = robot.upper_limits - robot.lower_limits
        if stated <= 0 or not np.any(np.isfinite(travel)):
            return
        # the b at the motor that reaches the fraction of each joint's travel (b reflects
        # through r and a drawn factor, both in backlash / stated)
        allowed = np.where(np.isfinite(travel), BACKLASH_TRAVEL_FRACTION * travel * stated
                           / np.maximum(backlash, 1e-300), np.inf)
        k = int(np.argmin(allowed))
        if stated <= allowed[k]:
            return
        unit = "m" if robot.prismatic[k] else "rad"
        raise ParameterError(
            f"plant.drive.flexibility.backlash={stated!r} rad at the motor is "
            f"{backlash[k]:.3g} {unit} at joint {robot.dof_names[k]!r}, more than "
            f"{BACKLASH_TRAVEL_FRACTION:g} of its travel {travel[k]:.3g} {unit} (a gear's play "
            f"is a small part of it): expected backlash ≤ {allowed[k]:.3g} rad at the motor")

    def check_step(self, dt: float, q: np.ndarray | None = None,
                   names: tuple[str, ...] | None = None) -> None:
        """Refuse a friction, LuGre bristle or gear stiffness RK4 cannot integrate at ``dt``
        [s], with the link inertia at ``q`` (default: the neutral configuration);
        :func:`~lcp_control.model.drive.check_drive_step`. ``names`` say what its messages call the
        friction, the stiffness and LuGre's z_s (default: the experiment's fields of this
        plant's :class:`~lcp_control.model.drive.Friction` and
        :class:`~lcp_control.model.drive.Flexibility`, with their values)."""
        if "coulomb" in self.drive_spec or self.drive.flexible:
            check_drive_step(self.drive_spec, link_inertia(self.model, q), self.motors.armature,
                             dt, self._drive_fields() if names is None else names,
                             top_speed=self.motors.v_max / self.motors.k_r)

    def _drive_fields(self) -> tuple[str, str, str]:
        """check_drive_step's names: this drive's fields and their values."""
        f, k = self.drive.friction, self.drive.flexibility
        friction = (f"the friction (plant.drive.friction.static / smoothing = {f.static} / "
                    f"{f.smoothing} rad/s at the motor, with the URDF's)" if f is not None else
                    f"the URDF's friction (plant.drive.urdf_smoothing = "
                    f"{self.drive.urdf_smoothing} rad/s at the joint)")
        stiffness = ("the gear stiffness plant.drive.flexibility.stiffness" if k is None
                     else f"the gear stiffness plant.drive.flexibility.stiffness={k.stiffness}")
        return friction, stiffness, "plant.drive.friction.presliding"

    def initial_drive_state(self, q0: np.ndarray, qdot0: np.ndarray) -> np.ndarray:
        """The drive's states at t = 0: θ = q0, θ̇ = q̇0 (the spring relaxed), the LuGre
        bristles z = 0 (relaxed), energies 0."""
        theta = [q0, qdot0] if self.drive.flexible else []
        bristle = [np.zeros(self.nv)] if self.lugre else []
        energy = [np.zeros(len(ENERGY_TERMS))] if self.drive.energy else []
        return np.concatenate([np.asarray(v, dtype=float) for v in theta + bristle + energy] or
                              [np.zeros(0)])

    def __repr__(self) -> str:
        drive = self.drive
        parts = [kind for kind, on in (("friction", drive.friction is not None),
                                       ("flexible", drive.flexible),
                                       ("energy", drive.energy)) if on]
        extras = "".join(f", {name}" for name, value in (("disturbance", self.disturbance),
                                                        ("payload", self.payload))
                         if value is not None)
        v_max = np.array2string(np.asarray(self.v_max), precision=3, separator=", ")
        return (f"ElectricPlant({self.robot.name!r}, nv={self.nv}, v_max={v_max} V, "
                f"drive={'+'.join(parts) or 'rigid'}{extras})")

    def drive_state_columns(self) -> list[tuple[str, str]]:
        """(name, unit) of each drive state, in the order of :meth:`initial_drive_state`
        (the columns of a result's ``drive_state``): θ per joint [rad, the motor angle
        reflected to the link], θ̇ [rad/s], the LuGre bristle z [rad at the motor], then the
        energy terms of :data:`ENERGY_TERMS` [J]."""
        names = self.robot.dof_names
        columns = []
        if self.drive.flexible:
            columns += [(f"theta[{n}]", "rad") for n in names]
            columns += [(f"theta_dot[{n}]", "rad/s") for n in names]
        if self.lugre:
            columns += [(f"z[{n}]", "rad at the motor") for n in names]
        if self.drive.energy:
            columns += [(term, "J") for term in ENERGY_TERMS]
        return columns

    @property
    def lugre(self) -> bool:
        """Whether the friction is LuGre's, with a bristle state z per joint."""
        return "bristle_stiffness" in self.drive_spec

    def derivative(
        self,
        q: np.ndarray,
        qdot: np.ndarray,
        current: np.ndarray,
        voltage: np.ndarray,
        t: float = 0.0,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Time derivative of the state Z = (q, q̇, I_a) under motor voltages ``voltage`` [V].

        Returns (q̇ [size nv, a tangent vector], q̈, İ_a [A/s]). The voltage is saturated at
        ±v_max; φ(t) is subtracted when a disturbance is set; from a payload's time on, the
        loaded arm's dynamics apply. This is the vector field the simulator integrates (the
        same compiled code). A plant with drive states uses :meth:`drive_derivative`.
        """
        if self.drive_state_size:
            raise ParameterError(f"this plant has {self.drive_state_size} drive states (θ, θ̇, "
                                 f"energies): use drive_derivative")
        return self.drive_derivative(q, qdot, current, voltage, t)[:3]

    def drive_derivative(self, q: np.ndarray, qdot: np.ndarray, current: np.ndarray,
                         voltage: np.ndarray, t: float = 0.0,
                         drive_state: np.ndarray | None = None) -> tuple[np.ndarray, ...]:
        """:meth:`derivative` with the drive's states (θ [rad], θ̇ [rad/s] of a flexible drive,
        the LuGre bristles' z [rad at the joint, m on a prismatic joint], energies [J], in this
        order, as :meth:`initial_drive_state`): (q̇, q̈, İ_a, the drive states' rates)."""
        phi = None
        if self.disturbance is not None:
            phi = np.asarray(self.disturbance(t), dtype=float)
            if phi.shape != (self.nv,):
                raise ParameterError(f"disturbance φ(t) returned shape {phi.shape}: expected "
                                     f"({self.nv},), one voltage [V] per motor")
        if not self.drive_state_size:
            qddot, di = self.compiled.rates(q, qdot, current, voltage, phi, float(t))
            return np.array(qdot, dtype=float), np.asarray(qddot), np.asarray(di), np.zeros(0)
        qddot, di, rate = self.compiled.rates(q, qdot, current, voltage, phi, float(t),
                                              drive_state)
        return (np.array(qdot, dtype=float), np.asarray(qddot), np.asarray(di),
                np.asarray(rate))

    def energy_balance(self, result) -> dict:
        """The energy balance of a whole run simulated with ``Drive(energy=True)``
        (``result.drive_state`` holds the integrated terms of :data:`ENERGY_TERMS`, by name):
        ∫ u·I_a = ∫ R I_a² + viscous and damper losses + friction losses + ΔE, with ΔE the
        change of :meth:`energy`; ``residual_fraction`` is what does not close, over ∫ u·I_a."""
        if not self.drive.energy:
            raise ParameterError("energy_balance needs a run with Drive(energy=True) "
                                 "(plant.drive.energy = true)")
        s = result.drive_state
        stored = [self.energy(result.q[k], result.q_dot[k], result.current[k], s[k])
                  for k in (0, -1)]
        parts = self.compiled.drive_state_parts
        terms = {name: float(s[-1, parts[name][0]]) for name in ENERGY_TERMS}
        change = stored[1] - stored[0]
        losses = terms["resistive_J"] + terms["viscous_J"] + terms["friction_J"]
        return {**terms, "stored_change_J": change,
                "residual_fraction": (terms["input_J"] - losses - change) / terms["input_J"]}

    def energy(self, q: np.ndarray, qdot: np.ndarray, current: np.ndarray,
               drive_state: np.ndarray | None = None) -> float:
        """Stored energy [J]: kinetic (links + rotors) + gravity potential + ½ L I², and with
        drive states (``drive_state`` as :meth:`initial_drive_state`) the rotors' ½ J_m r⁻² θ̇²
        and the springs' K S(θ − q) (½ K (θ − q)² without backlash; drive.spring_potential)
        of a flexible drive, the LuGre bristles' ½ σ0 z²."""
        mass = joint_mass_matrix(self.model, self.data, q)
        kinetic = 0.5 * qdot @ mass @ qdot
        potential = pin.computePotentialEnergy(self.model, self.data, q)
        magnetic = 0.5 * np.sum(self.motors.inductance * current**2)
        stored = kinetic + potential + magnetic
        if (self.drive.flexible or self.lugre) and drive_state is None:
            raise ParameterError("energy of a plant with drive states: drive_state (θ, θ̇, z, "
                                 "as initial_drive_state) expected")
        nv, s = self.nv, self.drive_spec
        if self.drive.flexible:
            theta, omega = drive_state[:nv], drive_state[nv:2 * nv]
            stored += 0.5 * np.sum(self.motors.armature * omega**2)
            stored += np.sum(s["stiffness"] * spring_potential(theta - np.asarray(q),
                                                               s["backlash"], s["corner"]))
        if self.lugre:
            first = 2 * nv if self.drive.flexible else 0
            bristle = drive_state[first:first + nv]
            stored += 0.5 * np.sum(s["bristle_stiffness"] * bristle**2)
        return float(stored)
