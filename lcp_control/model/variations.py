"""Variations of the true plant: parameter spreads, their random draws, and perturbed plants.

A :class:`VariationSpec` says how the *true* robot and motors differ from the nominal ones the
controller is built from, e.g. ``mass=20% R=10% k_b=5% payload=0:1``:

========== ========================================================= ====================
name       what is drawn                                             spread
========== ========================================================= ====================
mass       each moving body's mass and rotational inertia, by one    relative, per body
           factor (its centre of mass stays)
R, L, k_b  motor resistance, inductance, back-EMF constant            relative, per motor
J_m, B_m   rotor inertia, motor damping                               relative, per motor
r          gear ratio                                                 relative, per motor
v_max      voltage limit                                              relative, per motor
payload    a point mass at the tip frame's origin [kg]                absolute
friction   the drive's F_c, F_s, F_v (lcp_control.model.drive), by one      relative, per joint
           factor per joint (LuGre's σ0 = F_s/z_s with them)
stiffness  the flexible gear's K                                      relative, per joint
backlash   the flexible gear's b                                      relative, per joint
========== ========================================================= ====================

The drive's spreads scale the experiment's stated levels (``plant.drive.friction.coulomb``,
...): with none stated, there is nothing to scale.

Any other number of the experiment varies by its dotted name
(:mod:`lcp_control.experiment.definition`):
``law.nominal.jacobian_scale=20%`` scales its value by a drawn factor (the field must hold
a number), ``start.offset=0:1e-3`` or ``law.gamma=normal:3e4:3e3`` draws the value itself,
in the field's own unit (a law's parameter scales only once it is set). Each such field
draws from its own stream ``default_rng([s, i, crc32(name)])``, so adding one changes no other
draw.

A relative spread ``20%`` is a factor uniform on [0.8, 1.2]; ``normal:20%`` is a factor
1 + δ with δ normal of σ = 0.2, truncated at ±3σ. Every factor must stay positive, so a spread
that could reach 0 (≥ 100 %, or 3σ ≥ 100 %) is refused. The payload takes ``LO:HI`` (uniform,
kg) or ``normal:MEAN:SD`` (truncated at ±3 SD, which must stay ≥ 0).

Draws are reproducible per run: run ``i`` of a study with seed ``s`` draws from its own stream
``numpy.random.default_rng([s, i])``, in a fixed order, so its plant does not depend on how the
runs are split into batches, processes or Dask chunks.
"""

from __future__ import annotations

import re
import tomllib
import zlib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pinocchio as pin

from lcp_control.core.exceptions import ParameterError
from lcp_control.model.drive import Drive
from lcp_control.model.motors import MotorSet
from lcp_control.model.robot import Robot

#: Relative spreads: the name in a spec → the MotorParameters field it scales (None: masses).
RELATIVE = {
    "mass": None, "R": "resistance", "L": "inductance", "k_b": "k_b", "J_m": "rotor_inertia",
    "B_m": "damping", "r": "gear", "v_max": "v_max",
}
#: Relative spreads of the drive (lcp_control.model.drive.FACTORS), per joint.
DRIVE = ("friction", "stiffness", "backlash")
NAMES = (*RELATIVE, "payload", *DRIVE)
_NUMBER = r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?"


@dataclass(frozen=True)
class Spread:
    """One parameter's distribution: ``uniform`` (low, high) or ``normal`` (mean, sd), on the
    factor for relative parameters and on kilograms for the payload."""

    name: str
    kind: str
    a: float
    b: float
    #: Whether it draws the value itself (the payload [kg], a field's ``LO:HI``), not a factor.
    absolute: bool = False

    def draw(self, rng: np.random.Generator, size: int) -> np.ndarray:
        if self.kind == "uniform":
            return rng.uniform(self.a, self.b, size)
        draws = rng.standard_normal(size)
        while np.any(np.abs(draws) > 3.0):  # truncated at ±3σ by redrawing
            bad = np.abs(draws) > 3.0
            draws[bad] = rng.standard_normal(int(bad.sum()))
        return self.a + self.b * draws

    def text(self) -> str:
        if self.absolute:
            if self.kind == "uniform":
                return f"{self.a:g}:{self.b:g}"
            return f"normal:{self.a:g}:{self.b:g}"
        if self.kind == "uniform":
            return f"{100 * (self.b - 1):g}%"
        return f"normal:{100 * self.b:g}%"


def parse_spread(name: str, text: str) -> Spread:
    """A :class:`Spread` from ``name`` and its spec text (see the module docstring).

    Raises:
        ParameterError: naming the parameter, for an unknown name, a negative spread, or a
            spread that could make a mass, a motor constant or the payload ≤ 0 (< 0).
    """
    text = str(text).strip()
    if "." in name:
        return _field_spread(name, text)
    if name not in NAMES:
        raise ParameterError(
            f"--vary {name}={text}: unknown parameter {name!r}; expected one of {list(NAMES)} "
            f"or a numeric field of the experiment by its dotted name (lcp-bench keys)"
        )
    if name == "payload":
        m = re.fullmatch(rf"({_NUMBER}):({_NUMBER})", text)
        n = re.fullmatch(rf"normal:({_NUMBER}):({_NUMBER})", text)
        if m:
            low, high = float(m[1]), float(m[2])
            if low < 0 or high < low:
                raise ParameterError(
                    f"--vary payload={text}: expected 0 ≤ LO ≤ HI kilograms at the tip"
                )
            return Spread(name, "uniform", low, high, absolute=True)
        if n:
            mean, sd = float(n[1]), float(n[2])
            if sd < 0:
                raise ParameterError(f"--vary payload={text}: negative spread SD = {sd:g} kg")
            if mean - 3 * sd < 0:
                raise ParameterError(
                    f"--vary payload={text}: MEAN − 3 SD = {mean - 3 * sd:g} kg would draw a "
                    f"negative payload"
                )
            return Spread(name, "normal", mean, sd, absolute=True)
        raise ParameterError(
            f"--vary payload={text}: expected LO:HI or normal:MEAN:SD in kilograms (e.g. 0:1)"
        )
    m = re.fullmatch(rf"(normal:)?({_NUMBER})%", text)
    if not m:
        raise ParameterError(
            f"--vary {name}={text}: expected a relative spread such as 20% or normal:20%"
        )
    spread = float(m[2]) / 100.0
    if spread < 0:
        raise ParameterError(f"--vary {name}={text}: negative spread {m[2]}%")
    reach = 3 * spread if m[1] else spread
    if reach >= 1.0:
        what = ("a mass or inertia" if name == "mass" else f"the drive's {name}"
                if name in DRIVE else f"the motors' {name}")
        raise ParameterError(
            f"--vary {name}={text}: a factor of 1 − {100 * reach:g}% would make {what} ≤ 0; "
            f"expected a spread below {100 / (3 if m[1] else 1):g}%"
        )
    if m[1]:
        return Spread(name, "normal", 1.0, spread)
    return Spread(name, "uniform", 1.0 - spread, 1.0 + spread)


def _field_spread(name: str, text: str) -> Spread:
    """The spread of a numeric field of the experiment: a relative ``20%`` /
    ``normal:20%`` (a factor on its value) or an absolute ``LO:HI`` / ``normal:MEAN:SD`` (the
    value itself, in the field's unit). Whether the field exists and holds a real number is
    the experiment's to say (:func:`lcp_control.study.sweeps.check_varied_fields`)."""
    m = re.fullmatch(rf"(normal:)?({_NUMBER})%", text)
    if m:
        spread = float(m[2]) / 100.0
        if spread < 0:
            raise ParameterError(f"--vary {name}={text}: negative spread {m[2]}%")
        reach = 3 * spread if m[1] else spread
        if reach >= 1.0:
            raise ParameterError(f"--vary {name}={text}: a factor of 1 − {100 * reach:g}% "
                                 f"would change the sign of {name}; expected a spread below "
                                 f"{100 / (3 if m[1] else 1):g}%, or values LO:HI")
        if m[1]:
            return Spread(name, "normal", 1.0, spread)
        return Spread(name, "uniform", 1.0 - spread, 1.0 + spread)
    m = re.fullmatch(rf"({_NUMBER}):({_NUMBER})", text)
    if m and float(m[1]) <= float(m[2]):
        return Spread(name, "uniform", float(m[1]), float(m[2]), absolute=True)
    n = re.fullmatch(rf"normal:({_NUMBER}):({_NUMBER})", text)
    if n and float(n[2]) >= 0:
        return Spread(name, "normal", float(n[1]), float(n[2]), absolute=True)
    raise ParameterError(f"--vary {name}={text}: expected a relative spread (20% or "
                         f"normal:20%) or values LO:HI or normal:MEAN:SD (LO ≤ HI, SD ≥ 0)")


@dataclass(frozen=True)
class VariationSpec:
    """The spreads of a Monte-Carlo study, in :data:`NAMES` order."""

    spreads: tuple[Spread, ...] = ()

    @classmethod
    def parse(cls, items: Iterable[str] | Mapping[str, str]) -> VariationSpec:
        """From ``["mass=20%", "payload=0:1"]`` (CLI words) or a mapping name → spec text."""
        if isinstance(items, Mapping):
            pairs = [(str(k), str(v)) for k, v in items.items()]
        else:
            pairs = []
            for word in (w for item in items for w in str(item).replace(",", " ").split()):
                name, sep, text = word.partition("=")
                if not sep or not name or not text:
                    raise ParameterError(
                        f"--vary {word}: expected NAME=SPREAD, e.g. mass=20% or payload=0:1"
                    )
                pairs.append((name, text))
        names = [n for n, _ in pairs]
        twice = sorted({n for n in names if names.count(n) > 1})
        if twice:
            raise ParameterError(f"--vary names {twice} more than once")
        spreads = {n: parse_spread(n, t) for n, t in pairs}
        fields = sorted(n for n in spreads if "." in n)
        return cls(tuple(spreads[n] for n in (*NAMES, *fields) if n in spreads))

    @classmethod
    def from_toml(cls, path: str | Path) -> VariationSpec:
        """From the ``[vary]`` table of a TOML file (``mass = "20%"``, ``payload = "0:1"``)."""
        path = Path(path)
        try:
            document = tomllib.loads(path.read_text())
        except OSError as exc:
            raise ParameterError(
                f"{path}: cannot read the variation file ({exc.strerror})"
            ) from None
        except tomllib.TOMLDecodeError as exc:
            raise ParameterError(f"{path}: not valid TOML ({exc})") from None
        table = document.get("vary")
        if not isinstance(table, dict) or not table:
            raise ParameterError(f"{path}: expected a [vary] table, e.g. mass = \"20%\"")
        return cls.parse({k: str(v) for k, v in table.items()})

    def to_dict(self) -> dict[str, str]:
        return {s.name: s.text() for s in self.spreads}

    def draw(self, robot: Robot, seed: int, index: int) -> dict[str, np.ndarray | float]:
        """The factors (and payload [kg]) of run ``index``: one value per moving body for
        ``mass``, per motor for motor parameters, per joint for the drive's. Parameters without
        a spread are left out."""
        rng = np.random.default_rng([int(seed), int(index)])
        draws: dict[str, np.ndarray | float] = {}
        for spread in self.spreads:
            if "." in spread.name:
                continue  # a field of the experiment: draw_fields
            if spread.name == "payload":
                draws["payload"] = float(spread.draw(rng, 1)[0])
            elif spread.name == "mass":
                draws["mass"] = spread.draw(rng, robot.model.njoints - 1)
            else:
                draws[spread.name] = spread.draw(rng, robot.nv)
        return draws


    @property
    def fields(self) -> tuple[Spread, ...]:
        """The spreads of fields of the experiment (dotted names)."""
        return tuple(s for s in self.spreads if "." in s.name)

    def draw_fields(self, seed: int, index: int) -> dict[str, float]:
        """Run ``index``'s draw of each field spread: a factor (relative) or the value
        (absolute), each from its own stream ``(seed, index, crc32(name))``."""
        return {s.name: float(s.draw(np.random.default_rng(
            [int(seed), int(index), zlib.crc32(s.name.encode())]), 1)[0]) for s in self.fields}

    def vary_experiment(self, experiment, seed: int, index: int):
        """(the experiment of run ``index`` with its field spreads drawn, the drawn values)."""
        if not self.fields:
            return experiment, {}
        drawn = self.draw_fields(seed, index)
        values = {}
        for spread in self.fields:
            if spread.absolute:
                values[spread.name] = drawn[spread.name]
                continue
            base = experiment.get(spread.name)
            if base is None:
                raise ParameterError(f"--vary {spread.name}={spread.text()}: the field is none, "
                                     f"so there is nothing to scale; set it (--set) or give "
                                     f"values LO:HI")
            values[spread.name] = float(base) * drawn[spread.name]
        return experiment.replace(values), values


def perturbed_robot(robot: Robot, mass: np.ndarray | None = None, payload: float = 0.0) -> Robot:
    """A copy of ``robot`` whose moving bodies' inertias are scaled by ``mass`` (one factor per
    joint, centres of mass kept) and with a point mass ``payload`` [kg] at the tip frame."""
    model = pin.Model(robot.model)
    if mass is not None:
        factors = np.asarray(mass, dtype=float)
        if factors.shape != (model.njoints - 1,) or np.any(factors <= 0):
            raise ParameterError(
                f"mass factors: expected {model.njoints - 1} positive numbers, got {factors}"
            )
        for j, factor in enumerate(factors, start=1):
            body = model.inertias[j]
            model.inertias[j] = pin.Inertia(body.mass * factor, body.lever, body.inertia * factor)
    axes = "".join("xyz"[a] for a in robot.task_axes)
    changed = Robot(model, robot.tip, axes=axes, description=robot.description,
                    source=robot.source)
    return changed.with_payload(payload) if payload else changed


def perturbed_drive(drive: Drive, draws: Mapping[str, np.ndarray | float]) -> Drive:
    """A copy of ``drive`` with the drawn per-joint factors on friction, stiffness, backlash."""
    factors = tuple((n, tuple(float(v) for v in np.asarray(draws[n]))) for n in DRIVE
                    if n in draws)
    return replace(drive, factors=factors) if factors else drive


def perturbed_motors(motors: MotorSet, draws: Mapping[str, np.ndarray | float]) -> MotorSet:
    """A copy of ``motors`` with each drawn motor parameter scaled by its per-motor factor."""
    changed = []
    for k, motor in enumerate(motors.motors):
        values = {RELATIVE[n]: getattr(motor, RELATIVE[n]) * float(np.asarray(f)[k])
                  for n, f in draws.items() if n in RELATIVE and RELATIVE[n] is not None}
        changed.append(replace(motor, **values))
    return MotorSet(changed)
