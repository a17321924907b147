"""The drive between a motor and its joint: friction, a flexible gear with backlash, and the
URDF's own ``<dynamics damping friction>``.

Every parameter here is stated on the **motor side** of the gear, as the literature sets are
(the PUMA 560's friction of Corke & Armstrong-Hélouvry 1994, the Manutec r3's gear spring of
the Modelica robot library), and the same value goes to every joint; :meth:`Drive.joint_side`
reflects them through each joint's gear r (joint motion = r × motor motion):
torque / r, viscous coefficient and stiffness / r², velocity and angle · r.

Friction (compiled in ``csrc/core/drive.hpp``), with v the velocity it acts on and the Stribeck
level g(v) = F_c + (F_s − F_c) e^{−(v/v_s)²}, in one of two models (``Friction.model``):

* ``"tanh"`` (the default), no state: τ_f(v) = g(v) tanh(v/v_ε) + F_v v. The sign function is
  regularised by tanh on the velocity scale v_ε (``smoothing``), so a fixed-step RK4
  integrates a smooth vector field; RK4 stays stable while the friction's slope at rest,
  (F_s/v_ε + F_v) over the inertia it acts on, times dt stays below the real-axis limit 2.785
  (:func:`check_drive_step` keeps a margin, 2.5). A joint held by a torque τ < F_s does not
  stop exactly: it creeps at v = v_ε atanh(τ/F_s) (while v ≪ v_s), which is the
  regularisation's whole error; tests/test_drive.py checks it.
* ``"lugre"`` (Canudas de Wit, Olsson, Åström & Lischinsky 1995), one bristle state z per
  joint among the plant's drive states:

      ż = v − σ0 |v| z / g(v),      τ_f = σ0 z + σ1 ż + F_v v

  At v = 0 the bristle is a spring σ0 (with damper σ1), so a joint held by τ < F_s stays
  stuck at z = τ/σ0 instead of creeping; above F_s it breaks away and slides where
  g(v) + F_v v = τ. σ0 [N·m/rad at the motor] is stated by the presliding displacement
  z_s = F_s/σ0 (``presliding``, default :data:`PRESLIDING` = 0.025 rad at the motor, 0.5 mrad
  at a 1:50 joint), so σ0 scales with F_s (with a Monte-Carlo friction factor, and per joint
  with the URDF's friction) and, at the joint, as a torque per angle: σ0 / r². σ1
  (``bristle_damping``) [N·m·s/rad at the motor] defaults to 0: the model is then passive
  (its dissipation σ0² |v| z²/g ≥ 0), and the bristle's presliding mode is damped by the
  motor's back-EMF and B_m; a σ1 > 0 keeps its ratio σ1/σ0 [s] per joint, so it scales as
  σ0. Two RK4 limits at dt: the presliding mode √(σ0/J) (and σ1/J) on the inertia J it
  acts on, and the bristle's relaxation while sliding, σ0 |v| / g(v), largest at the top
  speed, the motor's no-load speed |v| ≤ v_max/(K_b r⁻¹) (g decreases with |v|): a step
  must not slide more than ~2.5 presliding displacements. :func:`check_drive_step` refuses
  either above 2.5, naming the z_s (σ0) and the dt that would do. The energy balance counts
  the bristle's ½ σ0 z² as stored and τ_f v − σ0 z ż as lost.

With rigid joints the friction acts on q̇ whichever side it sits on (θ = q); with flexible
joints ``side`` says whether it acts on the link (q̇) or the rotor (θ̇). Either way it enters
eq. (2) (or the link's or rotor's equation below) as −τ_f on the right side.

Flexible joint (Spong 1987), θ the motor angle reflected to the link (θ_m · r), state
(q, q̇, θ, θ̇, I_a): the rotor inertia J_m r⁻² and damping B_m r⁻² leave the link's equation
and move to the rotor's, coupled by a spring K and damper D with a dead zone of width b:

    (D(q) + armature) q̈ + C q̇ + G = τ_s − d q̇ − τ_f,link
    J_m r⁻² θ̈ = K_b r⁻¹ I_a − B_m r⁻² θ̇ − τ_s − τ_f,rotor
    L İ_a = v − R I_a − K_b r⁻¹ θ̇ − φ
    τ_s = K s(θ − q) + D s'(θ − q) (θ̇ − q̇)

s is the dead zone dz(δ) = δ − sgn(δ) b/2 outside |δ| ≤ b/2, 0 inside, with its two corners
rounded over a width w = ``corner`` × b (default :data:`CORNER` = 0.1): across |δ| ∈
[b/2 − w/2, b/2 + w/2] its slope s' rises as 6u⁵ − 15u⁴ + 10u³ (u from 0 to 1), so s is C³
and the damper's contact fraction s' is C². The sharp corner (``corner=0``) is a kink in
the spring and a jump D θ̇−q̇ in the damper that RK4 steps straddle: the energy balance then
closes only to O(dt²) per crossing, at ~1e-6 and not monotone in dt (measured by
benchmarks/energy_balance.py); rounded, it closes like the smooth runs. No torque passes
for |δ| ≤ (b − w)/2, the damper included. The spring stores K S(δ), S' = s.

The URDF's ``<dynamics damping>`` is the viscous d of the link, its ``friction`` a Coulomb
friction F_c = F_s at the joint (no model is stated with it), both on by default
(``urdf_dynamics``); Pinocchio parses both but none of its algorithms uses them.

The smoothing of a joint's tanh, one rule: the engine holds one friction per joint, so the
URDF's Coulomb friction and a stated :class:`Friction` add into one g(v) with **one** v_ε per
joint, the stated Friction's ``smoothing`` · r when a (non-zero) Friction is given, else
:attr:`Drive.urdf_smoothing` at the joint (0.01 rad/s, which is the default Friction's
0.5 rad/s at the motor behind the paper's r = 0.02). Stating any friction therefore moves the
URDF's own friction to v_ε · r (2× sharper on the arms' r = 0.01 at the default v_ε); state
``Friction(smoothing=Drive.urdf_smoothing / r)`` to keep it (tests/test_drive.py checks both).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import pinocchio as pin

from lcp_control.core.exceptions import ParameterError
from lcp_control.core.typed import refuse_unknown_keywords

#: The sides friction may sit on.
SIDES = ("joint", "motor")
#: |λ| dt RK4 is allowed on the drive's fastest mode (its stability limit is 2.785 on the real
#: axis and 2.83 on the imaginary axis).
RK4_DRIVE_LIMIT = 2.5
#: The drive values a Monte-Carlo study may scale per joint (Drive.factors).
FACTORS = ("friction", "stiffness", "backlash")
#: The friction models (csrc/core/drive.hpp).
FRICTION_MODELS = ("tanh", "lugre")
#: Default presliding displacement z_s = F_s/σ0 of the LuGre bristle [rad at the motor].
PRESLIDING = 0.025
#: Default width of the backlash's rounded corners, as a fraction of b.
CORNER = 0.1
#: The largest backlash b, at the joint, as a fraction of the joint's travel (upper − lower
#: limit). A gear's play is arc-minutes (the 0.05 rad at the motor of the studies is 1 mrad at
#: a 1:50 joint, 2·10⁻⁴ of a 5 rad travel); inside the dead zone the link is not driven at
#: all, so a b of a tenth of the travel is no longer a gear's play but a free joint over a
#: tenth of its range, past anything this model of a gear (or the divergence box of the
#: limits ± one range) stands for. :class:`~lcp_control.model.plant.ElectricPlant` refuses more.
BACKLASH_TRAVEL_FRACTION = 0.1
#: The energy terms the plant integrates with ``energy=True``, in the order of its states [J].
ENERGY_TERMS = ("input_J", "resistive_J", "viscous_J", "friction_J")


def _check(name: str, value: float, *, positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating)) \
            or not math.isfinite(value) or value < 0 or (positive and value == 0):
        expected = "a finite number > 0" if positive else "a finite number ≥ 0"
        raise ParameterError(f"{name}={value!r}: expected {expected}")
    return float(value)


@refuse_unknown_keywords
@dataclass(frozen=True)
class Friction:
    """Joint friction, motor side (the same for every joint).

    Attributes:
        coulomb: F_c [N·m at the motor].
        static: F_s [N·m at the motor], ≥ F_c (None: F_c, no Stribeck peak).
        viscous: F_v [N·m·s/rad at the motor], beyond the motor's own B_m.
        stribeck_velocity: v_s [rad/s at the motor].
        smoothing: v_ε [rad/s at the motor] of tanh(v/v_ε), the sign function's
            regularisation (``model="tanh"``).
        side: "joint" (on q̇) or "motor" (on θ̇); the same with rigid joints.
        model: "tanh" (regularised, no state) or "lugre" (a bristle state per joint, sticks).
        presliding: LuGre's presliding displacement z_s [rad at the motor], which states the
            bristle stiffness σ0 = F_s/z_s [N·m/rad at the motor].
        bristle_damping: LuGre's σ1 [N·m·s/rad at the motor].
    """

    coulomb: float = 0.0
    static: float | None = None
    viscous: float = 0.0
    stribeck_velocity: float = 1.0
    smoothing: float = 0.5
    side: Literal["joint", "motor"] = "joint"
    model: Literal["tanh", "lugre"] = "tanh"
    presliding: float = PRESLIDING
    bristle_damping: float = 0.0

    def __post_init__(self) -> None:
        _check("friction coulomb", self.coulomb)
        _check("friction viscous", self.viscous)
        _check("friction stribeck_velocity", self.stribeck_velocity, positive=True)
        _check("friction smoothing", self.smoothing, positive=True)
        _check("friction presliding", self.presliding, positive=True)
        if self.static is not None:
            _check("friction static", self.static)
            if self.static < self.coulomb:
                raise ParameterError(f"friction static={self.static!r}: expected F_s ≥ F_c = "
                                     f"{self.coulomb!r} (the Stribeck peak is above F_c)")
        if self.side not in SIDES:
            raise ParameterError(f"friction side={self.side!r}: expected one of {list(SIDES)}")
        if self.model not in FRICTION_MODELS:
            raise ParameterError(f"friction model={self.model!r}: expected one of "
                                 f"{list(FRICTION_MODELS)}")
        _check("friction bristle_damping", self.bristle_damping)

    @property
    def stiction(self) -> float:
        """F_s [N·m at the motor]."""
        return self.coulomb if self.static is None else float(self.static)

    @property
    def active(self) -> bool:
        return self.coulomb > 0 or self.stiction > 0 or self.viscous > 0

    @property
    def bristle_stiffness(self) -> float:
        """LuGre's σ0 = F_s/z_s [N·m/rad at the motor]."""
        return self.stiction / self.presliding


@refuse_unknown_keywords
@dataclass(frozen=True)
class Flexibility:
    """A flexible gear, motor side (the same for every joint).

    Attributes:
        stiffness: K [N·m/rad at the motor], > 0.
        damping: D [N·m·s/rad at the motor] of the spring.
        backlash: b [rad at the motor], the dead zone's whole width.
        corner: The width w of its rounded corners as a fraction of b [1], from 0 to 1 (0:
            sharp).
    """

    stiffness: float
    damping: float = 0.0
    backlash: float = 0.0
    corner: float = CORNER

    def __post_init__(self) -> None:
        _check("joint stiffness", self.stiffness, positive=True)
        _check("spring damping", self.damping)
        _check("backlash", self.backlash)
        if not (isinstance(self.corner, (int, float)) and 0.0 <= self.corner <= 1.0):
            raise ParameterError(f"backlash corner={self.corner!r}: expected a fraction of the "
                                 f"backlash in [0, 1] (0: the sharp corner)")


@refuse_unknown_keywords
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
            (:data:`ENERGY_TERMS`, recorded in the result's ``drive_state``).
        urdf_smoothing: v_ε [rad/s at the joint] of a joint's tanh when ``friction`` is None
            (or all zero): the URDF's Coulomb friction alone. With a Friction, its
            ``smoothing`` · r regularises the URDF's friction too (the module's rule).
        factors: Per-joint factors on the stated values, by name: ``friction`` (F_c, F_s,
            F_v), ``stiffness`` (K), ``backlash`` (b); a Monte-Carlo draw
            (:mod:`lcp_control.model.variations`). Absent: 1.
    """

    friction: Friction | None = None
    flexibility: Flexibility | None = None
    urdf_dynamics: bool = True
    energy: bool = False
    urdf_smoothing: float = 0.01
    factors: tuple[tuple[str, tuple[float, ...]], ...] = field(default=(),
                                                               metadata={"file": False})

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
        """The engine's drive dict (``csrc/core/drive.hpp``): every value on the joint side, one per
        joint, for gears ``gear`` [rad/rad or m/rad] and the URDF's Coulomb friction
        ``urdf_friction`` [N·m or N] (zeros when ``urdf_dynamics`` is off). Rotor inertia and
        damping are added by the plant."""
        r = np.asarray(gear, dtype=float)
        extra = np.asarray(urdf_friction, dtype=float) if self.urdf_dynamics else 0.0 * r
        spec: dict = {"energy": bool(self.energy)}
        given = self.friction
        f = given if given is not None and given.active else None
        if f is not None or np.any(extra > 0):
            if (f is not None and f.side == "motor" and self.flexible and np.any(extra > 0)):
                raise ParameterError(
                    "friction side='motor' on a flexible gear, and the URDF states a Coulomb "
                    "friction at the joint: the engine holds one friction per joint, on one "
                    "side; set plant.drive.urdf_dynamics=false or side='joint'")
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
            if given is not None and given.model == "lugre":
                z_s = given.presliding
                ratio = (given.bristle_damping / given.bristle_stiffness  # σ1/σ0 [s]
                         if f and given.bristle_stiffness > 0 else 0.0)
                sigma0 = stiction / (z_s * r)  # σ0 = F_s / z_s, z_s an angle · r
                spec.update(bristle_stiffness=sigma0, bristle_damping=ratio * sigma0,
                            presliding=z_s)
        if self.flexibility is not None:
            k = self.flexibility
            stiff = self.factor("stiffness", r.size)
            backlash = self.factor("backlash", r.size) * k.backlash * r
            spec.update(stiffness=stiff * k.stiffness / r**2,
                        spring_damping=k.damping / r**2,
                        backlash=backlash, corner=k.corner * backlash)
        return spec


#: What the messages of :func:`check_drive_step` call the friction, the gear stiffness and
#: LuGre's presliding displacement (and bristle damping) by default: the experiment's fields
#: that set them (:mod:`lcp_control.experiment.definition`).
DRIVE_FIELDS = ("the friction (plant.drive.friction.static / smoothing, with the URDF's)",
                "the gear stiffness plant.drive.flexibility.stiffness",
                "plant.drive.friction.presliding")


def check_drive_step(spec: dict, link_inertia: np.ndarray, rotor_inertia: np.ndarray,
                     dt: float, names: tuple[str, ...] = DRIVE_FIELDS,
                     top_speed: np.ndarray | None = None) -> None:
    """Refuse a drive whose fastest mode RK4 cannot integrate at ``dt`` [s].

    ``spec`` is :meth:`Drive.joint_side`'s dict; ``link_inertia`` the diagonal of the link's
    mass matrix (with the rotors when the joints are rigid) [kg·m² or kg], ``rotor_inertia``
    J_m r⁻²; ``top_speed`` the joints' no-load speeds v_max/(K_b r⁻¹) [rad/s or m/s], needed
    by LuGre. tanh friction: λ = (F_s/v_ε + F_v)/J on the inertia it acts on (tanh's slope at
    rest); LuGre: λ = max(√(σ0/J), (σ1 + F_v)/J) at rest and σ0 v_top/g(v_top) sliding;
    flexible joint: λ = max(ω, D_s (1/J_link + 1/J_rotor)), ω = √(K (1/J_link + 1/J_rotor)).
    Each must keep λ dt ≤ :data:`RK4_DRIVE_LIMIT`. ``names`` say what the messages call the
    friction, the stiffness and LuGre's z_s (:data:`DRIVE_FIELDS`, each by its dotted field of
    the experiment unless ``names`` say otherwise).
    """
    flexible = "stiffness" in spec
    if "coulomb" in spec:
        on_rotor = np.asarray(spec["motor_side"], dtype=bool) & flexible
        inertia = np.where(on_rotor, rotor_inertia, link_inertia)
        if "bristle_stiffness" in spec:
            presliding = names[2] if len(names) > 2 else DRIVE_FIELDS[2]
            _check_bristle(spec, inertia, dt, top_speed, presliding)
        else:
            slope = spec["stiction"] / spec["smoothing"] + spec["viscous"]
            rate = slope / inertia
            worst = int(np.argmax(rate))
            if rate[worst] * dt > RK4_DRIVE_LIMIT:
                fix = rate[worst] * dt / RK4_DRIVE_LIMIT
                raise ParameterError(
                    f"{names[0]} is unstable at dt={dt} s: joint {worst}'s friction slope "
                    f"F_s/v_ε + F_v = {slope[worst]:.4g} over its inertia {inertia[worst]:.4g} "
                    f"gives λ·dt = {rate[worst] * dt:.3g} > {RK4_DRIVE_LIMIT} (RK4); raise the "
                    f"friction smoothing v_ε by {fix:.3g}× or use dt ≤ {dt / fix:.3g} s")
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


def _check_bristle(spec: dict, inertia: np.ndarray, dt: float,
                   top_speed: np.ndarray | None, field: str) -> None:
    """check_drive_step's LuGre part: the presliding mode and the sliding bristle; ``field``
    names z_s in the message."""
    if top_speed is None:
        raise ParameterError("check_drive_step: LuGre friction needs top_speed, the joints' "
                             "no-load speeds [rad/s]")
    sigma0 = spec["bristle_stiffness"]
    top = np.asarray(top_speed, dtype=float)
    level = stribeck_level(spec, top)
    sliding = np.divide(sigma0 * top, level, out=np.zeros_like(top), where=level > 0)
    presliding = np.sqrt(sigma0 / inertia)
    damped = (spec["bristle_damping"] + spec["viscous"]) / inertia
    rate = np.maximum.reduce([sliding, presliding, damped])
    worst = int(np.argmax(rate))
    if rate[worst] * dt <= RK4_DRIVE_LIMIT:
        return
    # σ0 enters the sliding rate linearly, the presliding mode as √σ0
    excess = rate[worst] * dt / RK4_DRIVE_LIMIT
    fix = excess ** 2 if presliding[worst] >= max(sliding[worst], damped[worst]) else excess
    which = (f"sliding at the no-load speed {top[worst]:.4g}: σ0 v/g(v) = {sliding[worst]:.4g}"
             if sliding[worst] >= max(presliding[worst], damped[worst]) else
             f"presliding on the inertia {inertia[worst]:.4g}: √(σ0/J) = "
             f"{presliding[worst]:.4g}, (σ1 + F_v)/J = {damped[worst]:.4g}")
    z_s = float(spec["presliding"])
    raise ParameterError(
        f"the LuGre friction ({field} / bristle_damping) is unstable at "
        f"dt={dt} s: joint {worst}'s bristle σ0 = {sigma0[worst]:.4g} at the joint, {which} "
        f"[1/s], λ·dt = {rate[worst] * dt:.3g} > {RK4_DRIVE_LIMIT} (RK4); use "
        f"{field} z_s ≥ {z_s * fix:.4g} rad at the motor (now {z_s:.4g}; "
        f"σ0 = F_s/z_s) or dt ≤ {dt / excess:.3g} s")


def link_inertia(model: pin.Model, q: np.ndarray | None = None) -> np.ndarray:
    """The diagonal of the mass matrix D(q) + armature [kg·m² or kg] of ``model`` at ``q``
    (default: the neutral configuration)."""
    data = model.createData()
    q = pin.neutral(model) if q is None else np.asarray(q, dtype=float)
    mass = pin.crba(model, data, q)
    return np.array(np.diag(mass), dtype=float)


def _corner(twist: np.ndarray, backlash: np.ndarray, corner: np.ndarray | None):
    """|δ|, b/2, w and u = (|δ| − (b − w)/2)/w clipped to [0, 1] of the rounded dead zone."""
    size = np.abs(np.asarray(twist, dtype=float))
    half = 0.5 * np.asarray(backlash, dtype=float)
    width = np.zeros_like(half) if corner is None else np.asarray(corner, dtype=float)
    start = half - 0.5 * width
    u = np.divide(size - start, width, out=(size > start).astype(float), where=width > 0)
    return size, half, width, np.clip(u, 0.0, 1.0)


def dead_zone(twist: np.ndarray, backlash: np.ndarray,
              corner: np.ndarray | None = None) -> np.ndarray:
    """s(δ) [rad], the spring's stretch: δ − sgn(δ) b/2 outside |δ| ≤ b/2, 0 inside, its
    corners rounded over the width ``corner`` w [rad] (None or 0: sharp); across the corner
    s = w (u⁶ − 3u⁵ + 5u⁴/2), whose slope 6u⁵ − 15u⁴ + 10u³ rises from 0 to 1."""
    size, half, width, u = _corner(twist, backlash, corner)
    inner = width * u**4 * (2.5 + u * (-3.0 + u))
    stretch = np.where(u >= 1.0, size - half, np.where(u > 0.0, inner, 0.0))
    return np.sign(twist) * np.where(half > 0, stretch, size)


def spring_potential(twist: np.ndarray, backlash: np.ndarray,
                     corner: np.ndarray | None = None) -> np.ndarray:
    """S(δ) [rad²], with S' = :func:`dead_zone`: the spring K stores K S(δ). Across the
    corner S = w² (u⁷/7 − u⁶/2 + u⁵/2), beyond it w²/7 + ((|δ| − b/2)² − w²/4)/2."""
    size, half, width, u = _corner(twist, backlash, corner)
    inner = width**2 * u**5 * (0.5 + u * (-0.5 + u / 7.0))
    outer = width**2 / 7.0 + 0.5 * ((size - half) ** 2 - 0.25 * width**2)
    rounded = np.where(u >= 1.0, outer, np.where(u > 0.0, inner, 0.0))
    return np.where(half > 0, rounded, 0.5 * size**2)


def stribeck_level(spec: dict, velocity: np.ndarray) -> np.ndarray:
    """g(v) = F_c + (F_s − F_c) e^{−(v/v_s)²} [N·m or N] per joint of the engine's drive dict
    at joint-side ``velocity``."""
    v = np.asarray(velocity, dtype=float)
    return spec["coulomb"] + (spec["stiction"] - spec["coulomb"]) * np.exp(
        -(v / spec["stribeck"]) ** 2)


def friction_torque(spec: dict, velocity: np.ndarray) -> np.ndarray:
    """The tanh model's τ_f [N·m or N] per joint of the engine's drive dict at joint-side
    ``velocity``: the closed form the compiled plant evaluates (tests/test_drive.py compares
    the two, and this with the formula written out again)."""
    v = np.asarray(velocity, dtype=float)
    return stribeck_level(spec, v) * np.tanh(v / spec["smoothing"]) + spec["viscous"] * v
