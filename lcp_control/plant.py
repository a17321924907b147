"""The electrically driven robot: rigid-body dynamics plus one DC motor per joint.

State Z = (q, q̇, I_a) (eq. 1), input the motor voltages v. With the motor matrices of
:mod:`lcp_control.motors` (all diagonal), eq. (2) divided by r reads

    (D(q) + J_m r⁻²) q̈ + C(q, q̇) q̇ + G(q) = K_b r⁻¹ I_a − (B_m r⁻² + d) q̇      (eq. 2)
    L İ_a = v − R I_a − K_b r⁻¹ q̇ − φ(t)                                      (eq. 4)

The mechanics are solved by Pinocchio's ABA on a copy of the robot model whose ``armature`` is
J_m/r² (Pinocchio adds it to the diagonal of D); d is the joint damping a URDF may declare in
``<dynamics damping>`` (zero for the paper's SCARA). q lives on the configuration manifold
(size nq); q̇, q̈ and I_a have size nv.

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
    """

    def __init__(
        self, robot: Robot, motors: MotorSet, disturbance: Disturbance | None = None,
        payload: Payload | None = None,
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
        self.model = self._with_rotors(robot)
        self.data = self.model.createData()
        self.nq, self.nv = self.model.nq, self.model.nv
        self.v_max = motors.v_max
        # τ = (K_b/r) I_a − (B_m/r² + d) q̇ (eq. 2 divided by r); d is the URDF's <dynamics
        # damping> (Pinocchio parses it but ABA ignores it); the URDF's Coulomb <friction> is
        # not modelled.
        self.damping = motors.joint_damping + np.asarray(robot.model.damping)
        #: The true model as arrays (:func:`~lcp_control.model_spec.model_spec`).
        self.spec = model_spec(self.model, robot.tip_id)
        compiled = {
            "body": self.spec,
            "k_r": motors.k_r, "damping": self.damping, "resistance": motors.resistance,
            "inductance": motors.inductance, "v_max": motors.v_max,
        }
        if payload is not None:
            #: The model from ``payload.time`` on (same kinematics, the tip body heavier).
            self.model_after = self._with_rotors(robot.with_payload(payload.mass))
            compiled["after"] = model_spec(self.model_after, robot.tip_id)
            compiled["switch_time"] = float(payload.time)
        self.compiled = _engine.Plant(compiled)

    def _with_rotors(self, robot: Robot) -> pin.Model:
        model = pin.Model(robot.model)
        # The rotor inertia adds to whatever armature the model carries (zero from a URDF).
        model.armature = np.asarray(robot.model.armature) + self.motors.armature
        return model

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
        same compiled code).
        """
        phi = None
        if self.disturbance is not None:
            phi = np.asarray(self.disturbance(t), dtype=float)
            if phi.shape != (self.nv,):
                raise ParameterError(f"disturbance φ(t) returned shape {phi.shape}: expected "
                                     f"({self.nv},), one voltage [V] per motor")
        qddot, di = self.compiled.rates(q, qdot, current, voltage, phi, float(t))
        return np.array(qdot, dtype=float), np.asarray(qddot), np.asarray(di)

    def energy(self, q: np.ndarray, qdot: np.ndarray, current: np.ndarray) -> float:
        """Stored energy [J]: kinetic (links + rotors) + gravity potential + ½ L I²."""
        mass = joint_mass_matrix(self.model, self.data, q)
        kinetic = 0.5 * qdot @ mass @ qdot
        potential = pin.computePotentialEnergy(self.model, self.data, q)
        magnetic = 0.5 * np.sum(self.motors.inductance * current**2)
        return float(kinetic + potential + magnetic)
