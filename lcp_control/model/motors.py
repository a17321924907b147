"""Permanent-magnet DC motors, one per degree of freedom.

Each motor drives its joint through a gear of ratio r (joint motion = r × motor motion):

* revolute joint: r is dimensionless [rad/rad];
* prismatic joint: r is a lead in metres per motor radian [m/rad] (a ball screw of lead p metres
  per turn has r = p / 2π).

Per motor (all diagonal, eq. (1)–(4) of the paper, K_m = K_b in SI units):

* armature circuit  R I_a + L İ_a + K_b r⁻¹ q̇ + φ = v                      (eq. 4)
* mechanics         (J_m r⁻¹ + r D(q)) q̈ + (B_m r⁻¹ + r C) q̇ + r G = K_b I_a  (eq. 2)

Dividing the mechanics by r gives what Pinocchio needs: armature J_m/r², viscous damping B_m/r²
and joint effort (K_b/r)·I_a.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields, replace
from typing import TYPE_CHECKING

import numpy as np

from lcp_control.core.exceptions import ParameterError
from lcp_control.core.typed import refuse_unknown_keywords

if TYPE_CHECKING:
    from lcp_control.model.robot import Robot

#: Ball-screw lead of the default prismatic drive: 10 mm per motor turn → r = 0.01/2π m/rad.
PRISMATIC_GEAR = 0.01 / (2.0 * math.pi)


@refuse_unknown_keywords
@dataclass(frozen=True)
class MotorParameters:
    """One permanent-magnet DC motor and its gear.

    Attributes:
        resistance: Armature resistance R [Ω].
        inductance: Armature inductance L [H].
        k_b: Back-EMF constant K_b [V·s/rad] (= torque constant K_m [N·m/A] in SI units).
        rotor_inertia: Rotor inertia J_m [kg·m²].
        damping: Rotor viscous damping B_m [N·m·s/rad].
        gear: Gear ratio r, joint motion per motor radian [rad/rad or m/rad].
        v_max: Voltage limit |v| ≤ v_max [V].
    """

    resistance: float = 1.6
    inductance: float = 4.8e-3
    k_b: float = 0.26
    rotor_inertia: float = 2e-4
    damping: float = 1e-3
    gear: float = 0.02
    v_max: float = 40.0

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, (int, float, np.floating)):
                raise ParameterError(f"motor {f.name}={value!r}: expected a real number")
            if not math.isfinite(value):
                raise ParameterError(f"motor {f.name}={value!r}: expected a finite number")
        for name in ("resistance", "inductance", "k_b", "rotor_inertia", "gear", "v_max"):
            if getattr(self, name) <= 0.0:
                raise ParameterError(
                    f"motor {name}={getattr(self, name)!r}: expected a value > 0"
                )
        if self.damping < 0.0:
            raise ParameterError(f"motor damping={self.damping!r}: expected a value ≥ 0")

    @property
    def electrical_time_constant(self) -> float:
        """L/R [s]."""
        return self.inductance / self.resistance


#: The motor set used throughout this line of work (Fateh et al.): R = 1.6 Ω, L = 4.8 mH,
#: K_b = 0.26 V·s/rad, J_m = 2e-4 kg·m², B_m = 1e-3 N·m·s/rad, r = 0.02, 40 V.
PAPER_MOTOR = MotorParameters()
#: The same motor on a 10 mm/turn ball screw, for prismatic joints.
PAPER_PRISMATIC_MOTOR = replace(PAPER_MOTOR, gear=PRISMATIC_GEAR)


class MotorSet:
    """Diagonal motor matrices of an n-joint robot, as vectors of length n.

    Attributes (arrays of shape (n,)): ``resistance`` R, ``inductance`` L, ``k_b`` K_b,
    ``rotor_inertia`` J_m, ``damping`` B_m, ``gear`` r, ``v_max``; and the derived joint-side
    quantities ``k_r`` = K_b/r (V·s per joint unit, also N·m/A seen at the joint),
    ``armature`` = J_m/r² and ``joint_damping`` = B_m/r².
    """

    def __init__(self, motors: Sequence[MotorParameters]) -> None:
        if len(motors) == 0:
            raise ParameterError("a motor set needs at least one motor")
        for i, m in enumerate(motors):
            if not isinstance(m, MotorParameters):
                raise ParameterError(f"motor {i}: expected MotorParameters, got {type(m).__name__}")
        self.motors = tuple(motors)
        for f in fields(MotorParameters):
            setattr(self, f.name, np.array([getattr(m, f.name) for m in motors], dtype=float))
        self.k_r = self.k_b / self.gear
        self.armature = self.rotor_inertia / self.gear**2
        self.joint_damping = self.damping / self.gear**2

    def __len__(self) -> int:
        return len(self.motors)

    def scaled(self, *, k_r: float = 1.0) -> MotorSet:
        """A copy whose K_b/r is scaled by ``k_r`` (through K_b): a nominal model for K̂_r."""
        return MotorSet([replace(m, k_b=m.k_b * k_r) for m in self.motors])

    @classmethod
    def for_robot(
        cls,
        robot: Robot,
        default: MotorParameters = PAPER_MOTOR,
        prismatic: MotorParameters = PAPER_PRISMATIC_MOTOR,
        overrides: Mapping[str, MotorParameters] | None = None,
    ) -> MotorSet:
        """One motor per degree of freedom of ``robot``.

        Revolute and continuous joints get ``default``, prismatic joints ``prismatic``;
        ``overrides`` maps a joint name (see ``robot.dof_names``) to its own motor.
        """
        names = robot.dof_names
        overrides = dict(overrides or {})
        unknown = sorted(set(overrides) - set(names))
        if unknown:
            raise ParameterError(
                f"motor overrides name unknown joints {unknown}; joints of {robot.name!r}: {names}"
            )
        mask = robot.prismatic
        motors = [
            overrides.get(name, prismatic if mask[i] else default) for i, name in enumerate(names)
        ]
        return cls(motors)

    def __repr__(self) -> str:
        return f"MotorSet(n={len(self)})"
