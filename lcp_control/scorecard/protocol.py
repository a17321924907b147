"""A scorecard's protocol: which factors vary, at which levels, on how many plants, for how
long, and what counts as success. The protocol is a TOML file read through
:mod:`lcp_control.core.typed` (unknown keys refused with the file and line).

Every axis is one factor at a time: a dotted field of the
:class:`~lcp_control.experiment.definition.Experiment` (or several set together, each times its
factor), or a relative spread of :mod:`lcp_control.model.variations` (the model error of the true
plant);
each level of it is one experiment, run on ``plants.count`` true plants drawn from the streams
``(plants.seed, i)`` (common random numbers: every law meets the same plants). The content
hash (:attr:`Protocol.sha256`, SHA-256 of the canonical text) goes into every result;
results are compared only under the same hash.

``protocol v1`` ships in the package (``protocol_v1.toml``, beside this module); a user's file
has the same form.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from lcp_control.core import toml_text, typed
from lcp_control.core.exceptions import ParameterError
from lcp_control.experiment.definition import Experiment, field_type
from lcp_control.model.variations import NAMES as SPREAD_NAMES
from lcp_control.model.variations import VariationSpec

#: The shipped protocol's name.
SHIPPED = "protocol v1"
#: The arm classes success is stated for, and the joints that make a robot of each class.
ARM_CLASSES = {"scara": "an arm of at most 4 joints (the shipped SCARA)",
               "arm": "a 6- or 7-axis arm (5 joints or more)"}


@dataclass(frozen=True)
class RunLength:
    """How long each run is and its step.

    Attributes:
        duration: Length of each run [s].
        dt: RK4 step [s] (an axis may set a smaller one in its ``changes``: a stiff gear or a
            LuGre bristle needs it).
        record_every: Keep every n-th sample in memory [steps]; the metrics use every step.
    """

    duration: float = 5.0
    dt: float = 2e-3
    record_every: int = 50


@dataclass(frozen=True)
class Plants:
    """The perturbed true plants of every level.

    Attributes:
        count: Plants per level [plants].
        seed: Plant i of every level draws from the stream (seed, i)
            (:mod:`lcp_control.model.variations`), and its sensors' noise from ``sensing.seed`` =
            seed + i: the same plants and noise for every law.
        vary: The spread every axis but a spread axis draws its plants from (``mass = "5%"``),
            so a level's runs have a median and a band; a spread axis draws its own instead.
    """

    count: int = 2
    seed: int = 0
    vary: dict[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if isinstance(self.count, bool) or self.count < 1:
            raise ParameterError(f"count={self.count!r}: expected a whole number of plants ≥ 1")
        VariationSpec.parse(self.vary)  # names and spreads checked now


@dataclass(frozen=True)
class Success:
    """When a run succeeds (every clause must hold; a diverged run fails).

    Attributes:
        cost_mm: Largest C_f [mm].
        final_error_mm: Largest final error [mm] (max ‖X̃‖ over the last 20 % of the run).
        saturated_fraction: Largest fraction of the samples at which the command exceeds the
            voltage limit, on any joint [1].
        variation_V_per_s: Largest total variation of the applied voltage per second, the
            chattering threshold [V/s].
    """

    cost_mm: float
    final_error_mm: float
    saturated_fraction: float
    variation_V_per_s: float

    def __post_init__(self) -> None:
        for name in ("cost_mm", "final_error_mm", "saturated_fraction", "variation_V_per_s"):
            value = getattr(self, name)
            if not (isinstance(value, float) and value > 0):
                raise ParameterError(f"{name}={value!r}: expected a threshold > 0")
        if self.saturated_fraction > 1:
            raise ParameterError(f"saturated_fraction={self.saturated_fraction!r}: expected a "
                                 f"fraction of the run in (0, 1]")


@dataclass(frozen=True)
class Axis:
    """One factor of the protocol and its levels, from none to past where the laws break.

    Attributes:
        title: What the axis varies, for tables and figures.
        levels: The levels, in order; the first is "none". A number (or a text for a text
            field); ``"none"`` leaves the field's optional part absent (no sampling, a rigid
            gear, no payload, no disturbance); ``inf`` (an ideal sensor's bandwidth) is
            labelled "none" too.
        unit: The levels' unit, for labels.
        fields: The dotted fields set to each level, together (the level times the field's
            factor).
        factors: One factor per field [1] (empty: 1 for each).
        template: A text with ``{}`` for the level, for a text field
            (``"step:{}@1"`` for a voltage step).
        vary: Instead of fields: spreads of :mod:`lcp_control.model.variations` (``mass``, ``R``,
            ``L``, ``k_b``, ...), each set to the level as a relative spread [%].
        changes: Fields set on every level of this axis (a smaller ``sim.dt``, a nominal
            model, a fixed gear stiffness under the backlash axis).
    """

    levels: tuple[Any, ...]
    title: str = ""
    unit: str = ""
    fields: tuple[str, ...] = ()
    factors: tuple[float, ...] = ()
    template: str | None = None
    vary: tuple[str, ...] = ()
    changes: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not self.levels:
            raise ParameterError("levels=[]: expected at least one level")
        if bool(self.fields) == bool(self.vary):
            raise ParameterError(f"fields={list(self.fields)}: an axis names its dotted fields "
                                 f"or its spreads (vary), one of them")
        if self.factors and len(self.factors) != len(self.fields):
            raise ParameterError(f"factors={list(self.factors)}: expected one per field "
                                 f"({len(self.fields)})")
        relative = [n for n in SPREAD_NAMES if n != "payload"]
        for name in self.vary:
            if name not in relative:
                raise ParameterError(f"vary={list(self.vary)}: {name!r} is no relative spread; "
                                     f"expected some of {relative}")
        if self.vary:
            bad = [v for v in self.levels if not _is_number(v) or not 0 <= v < 100]
            if bad:
                raise ParameterError(f"levels={list(self.levels)}: a spread axis's levels are "
                                     f"relative spreads in [0, 100) %")
        for name in self.fields:
            field_type(name)  # an unknown field: its closest name, or where it moved

    def label(self, k: int) -> str:
        """Level ``k`` as tables print it: ``0.01 A``, ``none``, ``20 %``."""
        value = self.levels[k]
        if value == typed.NONE or value == math.inf:
            return "none"
        text = f"{value:g}" if _is_number(value) else str(value)
        unit = "%" if self.vary else self.unit
        return f"{text} {unit}".strip()

    def changes_at(self, k: int) -> dict[str, Any]:
        """The dotted changes of level ``k`` (its fields and the axis's ``changes``)."""
        out = dict(self.changes)
        value = self.levels[k]
        for j, name in enumerate(self.fields):
            if value == typed.NONE:
                out[_absent(name)] = None
                continue
            factor = self.factors[j] if self.factors else 1.0
            level = value * factor if _is_number(value) else value
            out[name] = self.template.format(level) if self.template else level
        return out

    def spread_at(self, k: int) -> dict[str, str]:
        """The spreads of level ``k`` of a spread axis (empty otherwise)."""
        return {name: f"{self.levels[k]:g}%" for name in self.vary}


@dataclass(frozen=True)
class Protocol:
    """A scorecard's protocol (module docstring).

    Attributes:
        name: Its name (``protocol v1``).
        run: Run length, step and recording.
        plants: How many true plants per level, their seed and their background spread.
        base: Fields set on every run of every axis (the sensors' estimator, ...).
        success: When a run succeeds, per arm class (:data:`ARM_CLASSES`).
        axes: The factors, by name, in order.
    """

    name: str
    axes: dict[str, Axis]
    success: dict[str, Success]
    run: RunLength = field(default_factory=RunLength)
    plants: Plants = field(default_factory=Plants)
    base: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not self.axes:
            raise ParameterError("axes={}: expected at least one axis")
        unknown = sorted(set(self.success) - set(ARM_CLASSES))
        if unknown:
            raise ParameterError(f"success={unknown}: unknown arm class; expected some of "
                                 f"{list(ARM_CLASSES)}")

    @property
    def text(self) -> str:
        """The canonical text: the protocol's tables as :mod:`lcp_control.core.toml_text` writes
        them (comments, order of keys within a table and spacing of the file do not count)."""
        return toml_text.dumps(typed.to_data(self), header=f"lcp-control scorecard: {self.name}")

    @property
    def sha256(self) -> str:
        """SHA-256 of :attr:`text`, the protocol's identity in every result."""
        return hashlib.sha256(self.text.encode("utf-8")).hexdigest()

    def base_experiment(self, experiment: Experiment) -> Experiment:
        """``experiment`` with the run length and the protocol's ``base`` fields."""
        return experiment.replace({"sim.duration": self.run.duration, "sim.dt": self.run.dt,
                                   "sim.record_every": self.run.record_every, **self.base})

    def criterion(self, arm_class: str) -> Success:
        """The success thresholds of ``arm_class``."""
        if arm_class not in self.success:
            raise ParameterError(f"{self.name}: no success thresholds for the arm class "
                                 f"{arm_class!r} ({ARM_CLASSES.get(arm_class, '')}); it states "
                                 f"them for {sorted(self.success)}")
        return self.success[arm_class]


def arm_class(nv: int) -> str:
    """The arm class of a robot of ``nv`` joints (:data:`ARM_CLASSES`)."""
    return "scara" if nv <= 4 else "arm"


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _absent(name: str) -> str:
    """The optional part that ``"none"`` on the field ``name`` removes: the nearest enclosing
    typed part that may be none (``sampling.rate`` → ``sampling``,
    ``plant.drive.friction.static`` → ``plant.drive.friction``), else the field itself if it
    may be none (``plant.disturbance``)."""
    parts = name.split(".")
    for end in range(len(parts) - 1, 0, -1):
        head = ".".join(parts[:end])
        optional, inner = typed.split_optional(field_type(head))
        if optional and typed.is_node(inner):
            return head
    if typed.split_optional(field_type(name))[0]:
        return name
    raise ParameterError(f"{name} = none: neither the field nor a part holding it may be none")


def read_protocol(path: str | Path | None = None) -> Protocol:
    """The protocol of the TOML file ``path`` (None: the shipped :data:`SHIPPED`).

    Every level of every axis is applied once to the default experiment here, so a field of
    the wrong type or out of range fails now, naming the file, line, axis and level.

    Raises:
        ParameterError: the file is missing or not TOML, a key is unknown or a value wrong:
            one line naming the file, the line and the key.
    """
    if path is None:
        source = resources.files(__package__).joinpath("protocol_v1.toml")
        with resources.as_file(source) as shipped:
            data, lines, _ = toml_text.read(shipped)
        name = f"{SHIPPED} (lcp_control/scorecard/protocol_v1.toml)"
    else:
        data, lines, _ = toml_text.read(path)
        name = str(path)
    where = typed.Where(name, lines)
    protocol = typed.build(Protocol, data, where=where)
    base = Experiment()
    try:
        base = protocol.base_experiment(base)
    except ParameterError as error:
        raise ParameterError(f"{where.at('base')}: {error}") from None
    for key, axis in protocol.axes.items():
        for k in range(len(axis.levels)):
            try:
                base.replace(axis.changes_at(k))
            except ParameterError as error:
                raise ParameterError(f"{where.at(f'axes.{key}.levels')}: level {k} "
                                     f"({axis.label(k)}): {error}") from None
            if axis.vary:
                VariationSpec.parse(axis.spread_at(k))
    if not all(math.isfinite(v) for v in (protocol.run.duration, protocol.run.dt)):
        raise ParameterError(f"{where.at('run')}: expected a finite duration and step")
    return protocol
