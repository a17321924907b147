"""The electrically driven robot: rigid-body dynamics plus one DC motor per joint.

State Z = (q, q̇, I_a) (eq. 1), input the motor voltages v. With the motor matrices of
:mod:`lcp_control.motors` (all diagonal), eq. (2) divided by r reads

    (D(q) + J_m r⁻²) q̈ + C(q, q̇) q̇ + G(q) = K_b r⁻¹ I_a − (B_m r⁻² + d) q̇      (eq. 2)
    L İ_a = v − R I_a − K_b r⁻¹ q̇ − φ(t)                                      (eq. 4)

The mechanics are solved by Pinocchio's ABA on a copy of the robot model whose ``armature`` is
J_m/r² (Pinocchio adds it to the diagonal of D); d is the joint damping a URDF may declare in
``<dynamics damping>`` (zero for the paper's SCARA). q lives on the configuration manifold
(size nq); q̇, q̈ and I_a have size nv.

A :class:`~lcp_control.drive.Drive` adds what lies between motor and joint: friction τ_f on
the right side of eq. (2), or Spong's flexible joint, which splits eq. (2) into the link's and
the rotor's equation and puts θ̇ into eq. (4)'s back-EMF (:mod:`lcp_control.drive`). The
URDF's ``<dynamics damping friction>`` are applied by default (``Drive.urdf_dynamics``).

A :class:`Payload` makes the rigid body change during the run: from its ``time`` on, the
dynamics are those of the arm carrying a point mass at the tip frame
(:meth:`~lcp_control.robot.Robot.with_payload`), a real change of D, C and G, not a voltage.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from . import _engine
from .drive import ENERGY_TERMS, Drive, check_drive_step, link_inertia, spring_potential
from .exceptions import ParameterError
from .model_spec import model_spec
from .motors import MotorSet
from .robot import Robot, joint_mass_matrix

Disturbance = Callable[[float], np.ndarray]


@dataclass(frozen=True)
class Payload:
    """A point mass ``mass`` [kg] the tip picks up at ``time`` [s] (held from then on)."""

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
        #: The true model as arrays (:func:`~lcp_control.model_spec.model_spec`).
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

    def check_step(self, dt: float, q: np.ndarray | None = None,
                   names: tuple[str, str] = ("friction", "joint stiffness")) -> None:
        """Refuse a friction or stiffness RK4 cannot integrate at ``dt`` [s], with the link
        inertia at ``q`` (default: the neutral configuration); :func:`~lcp_control.drive.
        check_drive_step`; ``names`` for its messages."""
        if "coulomb" in self.drive_spec or self.drive.flexible:
            check_drive_step(self.drive_spec, link_inertia(self.model, q), self.motors.armature,
                             dt, names, top_speed=self.motors.v_max / self.motors.k_r)

    def initial_drive_state(self, q0: np.ndarray, qdot0: np.ndarray) -> np.ndarray:
        """The drive's states at t = 0: θ = q0, θ̇ = q̇0 (the spring relaxed), the LuGre
        bristles z = 0 (relaxed), energies 0."""
        theta = [q0, qdot0] if self.drive.flexible else []
        bristle = [np.zeros(self.nv)] if self.lugre else []
        energy = [np.zeros(len(ENERGY_TERMS))] if self.drive.energy else []
        return np.concatenate([np.asarray(v, dtype=float) for v in theta + bristle + energy] or
                              [np.zeros(0)])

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
        """:meth:`derivative` with the drive's states (θ [rad], θ̇ [rad/s], energies [J], as
        :meth:`initial_drive_state`): (q̇, q̈, İ_a, the drive states' rates)."""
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
                                 "(Setup.energy_balance=True)")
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
