"""The drive between a motor and its joint: friction, a flexible gear with backlash, and the
URDF's own ``<dynamics damping friction>``.

Every parameter here is stated on the **motor side** of the gear, as the literature sets are
(the PUMA 560's friction of Corke & Armstrong-Hélouvry 1994, the Manutec r3's gear spring of
the Modelica robot library), and the same value goes to every joint; :meth:`Drive.joint_side`
reflects them through each joint's gear r (joint motion = r × motor motion):
torque / r, viscous coefficient and stiffness / r², velocity and angle · r.

Friction (compiled in ``csrc/drive.hpp``), with v the velocity it acts on:

    τ_f(v) = (F_c + (F_s − F_c) e^{−(v/v_s)²}) tanh(v/v_ε) + F_v v

The sign function is regularised by tanh on the velocity scale v_ε (``smoothing``), so a
fixed-step RK4 integrates a smooth vector field; RK4 stays stable while the friction's slope
at rest, (F_s/v_ε + F_v) over the inertia it acts on, times dt stays below the real-axis
limit 2.785 (:func:`check_drive_step` keeps a margin, 2.5). A joint held by a torque τ < F_s
does not stop exactly: it creeps at v = v_ε atanh(τ/F_s) (while v ≪ v_s), which is the
regularisation's whole error; tests/test_drive.py checks it. With rigid joints the friction
acts on q̇ whichever side it sits on (θ = q); with flexible joints ``side`` says whether it
acts on the link (q̇) or the rotor (θ̇).

Flexible joint (Spong 1987), θ the motor angle reflected to the link (θ_m · r), state
(q, q̇, θ, θ̇, I_a): the rotor inertia J_m r⁻² and damping B_m r⁻² leave the link's equation
and move to the rotor's, coupled by a spring K and damper D with a dead zone of width b:

    (D(q) + armature) q̈ + C q̇ + G = τ_s − d q̇ − τ_f,link
    J_m r⁻² θ̈ = K_b r⁻¹ I_a − B_m r⁻² θ̇ − τ_s − τ_f,rotor
    L İ_a = v − R I_a − K_b r⁻¹ θ̇ − φ
    τ_s = K dz(θ − q) + D (θ̇ − q̇) outside the dead zone, 0 inside it (|θ − q| ≤ b/2)

The URDF's ``<dynamics damping>`` is the viscous d of the link, its ``friction`` a Coulomb
friction F_c = F_s at the joint (no model is stated with it), both on by default
(``urdf_dynamics``); Pinocchio parses both but none of its algorithms uses them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .exceptions import ParameterError

#: The sides friction may sit on.
SIDES = ("joint", "motor")
#: |λ| dt RK4 is allowed on the drive's fastest mode (its stability limit is 2.785 on the real
#: axis and 2.83 on the imaginary axis).
RK4_DRIVE_LIMIT = 2.5
#: The drive values a Monte-Carlo study may scale per joint (Drive.factors).
FACTORS = ("friction", "stiffness", "backlash")
#: The energy terms the plant integrates with ``energy=True``, in the order of its states [J].
ENERGY_TERMS = ("input_J", "resistive_J", "viscous_J", "friction_J")


def _check(name: str, value: float, *, positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating)) \
            or not math.isfinite(value) or value < 0 or (positive and value == 0):
        expected = "a finite number > 0" if positive else "a finite number ≥ 0"
        raise ParameterError(f"{name}={value!r}: expected {expected}")
    return float(value)


@dataclass(frozen=True)
class Friction:
    """Joint friction, motor side (the same for every joint).

    Attributes:
        coulomb: F_c [N·m at the motor].
        static: F_s [N·m at the motor], ≥ F_c (None: F_c, no Stribeck peak).
        viscous: F_v [N·m·s/rad at the motor], beyond the motor's own B_m.
        stribeck_velocity: v_s [rad/s at the motor].
        smoothing: v_ε [rad/s at the motor] of tanh(v/v_ε), the sign function's regularisation.
        side: "joint" (on q̇) or "motor" (on θ̇); the same with rigid joints.
    """

    coulomb: float = 0.0
    static: float | None = None
    viscous: float = 0.0
    stribeck_velocity: float = 1.0
    smoothing: float = 0.5
    side: str = "joint"

    def __post_init__(self) -> None:
        _check("friction coulomb", self.coulomb)
        _check("friction viscous", self.viscous)
        _check("friction stribeck_velocity", self.stribeck_velocity, positive=True)
        _check("friction smoothing", self.smoothing, positive=True)
        if self.static is not None:
            _check("friction static", self.static)
            if self.static < self.coulomb:
                raise ParameterError(f"friction static={self.static!r}: expected F_s ≥ F_c = "
                                     f"{self.coulomb!r} (the Stribeck peak is above F_c)")
        if self.side not in SIDES:
            raise ParameterError(f"friction side={self.side!r}: expected one of {list(SIDES)}")

    @property
    def stiction(self) -> float:
        """F_s [N·m at the motor]."""
        return self.coulomb if self.static is None else float(self.static)

    @property
    def active(self) -> bool:
        return self.coulomb > 0 or self.stiction > 0 or self.viscous > 0


@dataclass(frozen=True)
class Flexibility:
    """A flexible gear, motor side (the same for every joint).

    Attributes:
        stiffness: K [N·m/rad at the motor], > 0.
        damping: D [N·m·s/rad at the motor] of the spring.
        backlash: b [rad at the motor], the dead zone's whole width.
    """

    stiffness: float
    damping: float = 0.0
    backlash: float = 0.0

    def __post_init__(self) -> None:
        _check("joint stiffness", self.stiffness, positive=True)
        _check("spring damping", self.damping)
        _check("backlash", self.backlash)


@dataclass(frozen=True)
class Drive:
    """What lies between the motors and the joints. The default is the rigid, ideal gear of
    the paper plus the URDF's own dynamics.

    Attributes:
        friction: Joint friction (None: none beyond B_m and the URDF's).
        flexibility: A flexible gear (None: rigid joints).
        urdf_dynamics: Apply the URDF's ``<dynamics damping friction>`` (Pinocchio's
            ``model.damping``, ``model.friction``); False: drop them.
        energy: Integrate the energy balance's power terms as extra RK4 states
            (:data:`ENERGY_TERMS`, recorded in the result's ``plant_state``).
        urdf_smoothing: v_ε [rad/s at the joint] of the URDF's Coulomb friction when
            ``friction`` is None.
        factors: Per-joint factors on the stated values, by name: ``friction`` (F_c, F_s,
            F_v), ``stiffness`` (K), ``backlash`` (b); a Monte-Carlo draw
            (:mod:`lcp_control.variations`). Absent: 1.
    """

    friction: Friction | None = None
    flexibility: Flexibility | None = None
    urdf_dynamics: bool = True
    energy: bool = False
    urdf_smoothing: float = 0.01
    factors: tuple[tuple[str, tuple[float, ...]], ...] = ()

    def __post_init__(self) -> None:
        if self.friction is not None and not isinstance(self.friction, Friction):
            raise ParameterError(f"drive friction is a {type(self.friction).__name__}: "
                                 f"expected a Friction or None")
        if self.flexibility is not None and not isinstance(self.flexibility, Flexibility):
            raise ParameterError(f"drive flexibility is a {type(self.flexibility).__name__}: "
                                 f"expected a Flexibility or None")
        _check("urdf_smoothing", self.urdf_smoothing, positive=True)
        for name, values in self.factors:
            if name not in FACTORS:
                raise ParameterError(f"drive factor {name!r}: expected one of {list(FACTORS)}")
            if not all(math.isfinite(v) and v >= 0 for v in values):
                raise ParameterError(f"drive factors {name}={values!r}: expected finite "
                                     f"numbers ≥ 0")

    def factor(self, name: str, size: int) -> np.ndarray:
        """The per-joint factors on ``name`` (ones when none were drawn)."""
        values = dict(self.factors).get(name)
        if values is None:
            return np.ones(size)
        if len(values) != size:
            raise ParameterError(f"drive factors {name}: {len(values)} given, expected one per "
                                 f"joint ({size})")
        return np.asarray(values, dtype=float)

    @property
    def flexible(self) -> bool:
        return self.flexibility is not None

    def joint_side(self, gear: np.ndarray, urdf_friction: np.ndarray) -> dict:
        """The engine's drive dict (``csrc/drive.hpp``): every value on the joint side, one per
        joint, for gears ``gear`` [rad/rad or m/rad] and the URDF's Coulomb friction
        ``urdf_friction`` [N·m or N] (zeros when ``urdf_dynamics`` is off). Rotor inertia and
        damping are added by the plant."""
        r = np.asarray(gear, dtype=float)
        extra = np.asarray(urdf_friction, dtype=float) if self.urdf_dynamics else 0.0 * r
        spec: dict = {"energy": bool(self.energy)}
        f = self.friction
        if f is not None and f.active or np.any(extra > 0):
            f = f if f is not None and f.active else None
            if (f is not None and f.side == "motor" and self.flexible and np.any(extra > 0)):
                raise ParameterError(
                    "friction side='motor' on a flexible gear, and the URDF states a Coulomb "
                    "friction at the joint: the engine holds one friction per joint, on one "
                    "side; set urdf_dynamics=False (Setup.urdf_dynamics) or side='joint'")
            rough = self.factor("friction", r.size)
            coulomb = (rough * f.coulomb / r if f else 0.0 * r) + extra     # torque / r
            stiction = (rough * f.stiction / r if f else 0.0 * r) + extra
            spec.update(
                coulomb=coulomb, stiction=stiction,
                stribeck=(f.stribeck_velocity * r if f else np.ones_like(r)),   # velocity · r
                viscous=(rough * f.viscous / r**2 if f else 0.0 * r),           # / r²
                smoothing=(f.smoothing * r if f else np.full_like(r, self.urdf_smoothing)),
                motor_side=[int(f is not None and f.side == "motor")] * r.size,
            )
        if self.flexibility is not None:
            k = self.flexibility
            stiff = self.factor("stiffness", r.size)
            spec.update(stiffness=stiff * k.stiffness / r**2,
                        spring_damping=k.damping / r**2,
                        backlash=self.factor("backlash", r.size) * k.backlash * r)
        return spec


def check_drive_step(spec: dict, link_inertia: np.ndarray, rotor_inertia: np.ndarray,
                     dt: float, names: tuple[str, str] = ("friction", "joint stiffness")
                     ) -> None:
    """Refuse a drive whose fastest mode RK4 cannot integrate at ``dt`` [s].

    ``spec`` is :meth:`Drive.joint_side`'s dict; ``link_inertia`` the diagonal of the link's
    mass matrix (with the rotors when the joints are rigid) [kg·m² or kg], ``rotor_inertia``
    J_m r⁻². Friction: λ = (F_s/v_ε + F_v)/J on the inertia it acts on (tanh's slope at rest);
    flexible joint: λ = max(ω, D_s (1/J_link + 1/J_rotor)), ω = √(K (1/J_link + 1/J_rotor)).
    Each must keep λ dt ≤ :data:`RK4_DRIVE_LIMIT`. ``names`` say what the messages call the
    friction and the stiffness (a Setup names its fields).
    """
    flexible = "stiffness" in spec
    if "coulomb" in spec:
        on_rotor = np.asarray(spec["motor_side"], dtype=bool) & flexible
        inertia = np.where(on_rotor, rotor_inertia, link_inertia)
        slope = spec["stiction"] / spec["smoothing"] + spec["viscous"]
        rate = slope / inertia
        worst = int(np.argmax(rate))
        if rate[worst] * dt > RK4_DRIVE_LIMIT:
            fix = rate[worst] * dt / RK4_DRIVE_LIMIT
            raise ParameterError(
                f"{names[0]} is unstable at dt={dt} s: joint {worst}'s friction slope F_s/v_ε + "
                f"F_v = {slope[worst]:.4g} over its inertia {inertia[worst]:.4g} gives "
                f"λ·dt = {rate[worst] * dt:.3g} > {RK4_DRIVE_LIMIT} (RK4); raise the friction "
                f"smoothing v_ε by {fix:.3g}× or use dt ≤ {dt / fix:.3g} s")
    if flexible:
        both = 1.0 / link_inertia + 1.0 / rotor_inertia
        omega = np.sqrt(spec["stiffness"] * both)
        rate = np.maximum(omega, spec["spring_damping"] * both)
        worst = int(np.argmax(rate))
        if rate[worst] * dt > RK4_DRIVE_LIMIT:
            raise ParameterError(
                f"{names[1]} is unstable at dt={dt} s: joint {worst}'s spring (K = "
                f"{spec['stiffness'][worst]:.4g}, D = {spec['spring_damping'][worst]:.4g} at "
                f"the joint) has a mode of {rate[worst]:.4g} rad/s, λ·dt = "
                f"{rate[worst] * dt:.3g} > {RK4_DRIVE_LIMIT} (RK4); use dt ≤ "
                f"{RK4_DRIVE_LIMIT / rate[worst]:.3g} s or a softer joint")


def link_inertia(model: pin.Model, q: np.ndarray | None = None) -> np.ndarray:
    """The diagonal of the mass matrix D(q) + armature [kg·m² or kg] of ``model`` at ``q``
    (default: the neutral configuration)."""
    data = model.createData()
    q = pin.neutral(model) if q is None else np.asarray(q, dtype=float)
    mass = pin.crba(model, data, q)
    return np.array(np.diag(mass), dtype=float)


def dead_zone(twist: np.ndarray, backlash: np.ndarray) -> np.ndarray:
    """dz(δ) [rad]: δ − sgn(δ) b/2 outside |δ| ≤ b/2, 0 inside (the spring's stretch)."""
    half = 0.5 * np.asarray(backlash, dtype=float)
    return np.where(twist > half, twist - half, np.where(twist < -half, twist + half, 0.0))


def friction_torque(spec: dict, velocity: np.ndarray) -> np.ndarray:
    """τ_f [N·m or N] per joint of the engine's drive dict at joint-side ``velocity``; the
    closed form the compiled plant evaluates (the tests compare the two)."""
    v = np.asarray(velocity, dtype=float)
    level = spec["coulomb"] + (spec["stiction"] - spec["coulomb"]) * np.exp(
        -(v / spec["stribeck"]) ** 2)
    return level * np.tanh(v / spec["smoothing"]) + spec["viscous"] * v
