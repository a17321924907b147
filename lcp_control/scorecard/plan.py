"""The runs of a scorecard: every law × every axis × every level × every plant, and one
nominal run per law.

A run (:class:`ScoreRun`) is an experiment (the protocol's base, the law, the level's fields,
the plant's noise seed) and the spread of its true plant; its :attr:`~ScoreRun.key` is the
SHA-256 of that content and of the law's module source, so the same run is simulated once
wherever it appears (the first level of most axes is one run) and found again by a later
score in the same folder.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field

from lcp_control.core.exceptions import ParameterError
from lcp_control.experiment.definition import Experiment
from lcp_control.experiment.stages import build_plant, for_law, setup_robot
from lcp_control.model.robot import Robot
from lcp_control.model.variations import VariationSpec
from lcp_control.scorecard.entries import LawEntry
from lcp_control.scorecard.protocol import Protocol

#: The axis name of a law's nominal run (the protocol's base experiment, unperturbed plant).
NOMINAL = "nominal"


@dataclass(frozen=True)
class ScoreRun:
    """One simulation of the scorecard.

    Attributes:
        experiment: Everything the run is (its law, the level's fields, ``sensing.seed``).
        vary: The spreads of its true plant (:mod:`lcp_control.model.variations`; empty: the
            experiment's own plant).
        seed: The seed of its plant's draws [1].
        plant: The index of its plant (None: the unperturbed one).
    """

    experiment: Experiment
    vary: dict[str, str] = field(default_factory=dict)
    seed: int = 0
    plant: int | None = None

    @property
    def key(self) -> str:
        """SHA-256 of the run's content: the experiment, the law module's source, the plant's
        spreads, seed and index."""
        law = self.experiment.law
        from lcp_control.control.registry import resolve_law

        source = resolve_law(law.name).describe({})["source_sha256"]
        content = {"experiment": self.experiment.to_data(), "law_source": source,
                   "vary": self.vary if self.plant is not None else {},
                   "seed": self.seed if self.plant is not None else None, "plant": self.plant}
        text = json.dumps(content, sort_keys=True, allow_nan=True, default=str)
        return hashlib.sha256(text.encode("utf-8")).hexdigest()[:32]

    @property
    def variation(self) -> VariationSpec | None:
        named = {k: v for k, v in self.vary.items() if "." not in k}
        return VariationSpec.parse(named) if named and self.plant is not None else None


@dataclass(frozen=True)
class Cell:
    """Where a run's row goes: a law (its entry's label), an axis, a level, a plant."""

    law: str
    axis: str
    level: int
    plant: int | None
    key: str


@dataclass
class ScorePlan:
    """Every cell of the scorecard and the distinct runs behind them."""

    protocol: Protocol
    experiment: Experiment
    entries: tuple[LawEntry, ...]
    robot: Robot
    cells: list[Cell]
    runs: dict[str, ScoreRun]


def level_experiment(protocol: Protocol, base: Experiment, axis: str, level: int) -> Experiment:
    """The experiment of level ``level`` of ``axis`` (no law set), on the protocol's base."""
    return protocol.base_experiment(base).replace(protocol.axes[axis].changes_at(level))


def plan_scorecard(protocol: Protocol, base: Experiment, entries: tuple[LawEntry, ...],
                   robot: Robot) -> ScorePlan:
    """Every cell of ``protocol`` for ``entries`` on ``robot`` (``base``: its experiment).

    Every level's plant is built once here without a law (:func:`~lcp_control.experiment.stages.
    build_plant`), so a step too large for a level's friction or gear fails now, naming the
    axis, the level and the step that would do, before any run.

    Raises:
        ParameterError: a level that does not suit the robot or its step.
    """
    if not entries:
        raise ParameterError("no laws given: --law NAME (repeatable)")
    labels = [e.label for e in entries]
    twice = sorted({x for x in labels if labels.count(x) > 1})
    if twice:
        raise ParameterError(f"--law {twice[0]} given twice")
    plants = protocol.plants
    cells: list[Cell] = []
    runs: dict[str, ScoreRun] = {}

    def add(entry: LawEntry, axis: str, level: int, run: ScoreRun) -> None:
        key = run.key
        runs.setdefault(key, run)
        cells.append(Cell(entry.label, axis, level, run.plant, key))

    nominal = protocol.base_experiment(base)
    _check_level(nominal, robot, "the base experiment")
    for name, axis in protocol.axes.items():
        for k in range(len(axis.levels)):
            _check_level(level_experiment(protocol, base, name, k), robot,
                         f"axis {name!r}, level {k} ({axis.label(k)})")
    for entry in entries:
        add(entry, NOMINAL, 0, ScoreRun(for_law(nominal.replace(entry.changes()))))
        for name, axis in protocol.axes.items():
            for k in range(len(axis.levels)):
                level = level_experiment(protocol, base, name, k).replace(entry.changes())
                vary = axis.spread_at(k) if axis.vary else dict(plants.vary)
                spec = VariationSpec.parse(vary) if vary else None
                for i in range(plants.count):
                    experiment = level.replace({"sensing.seed": plants.seed + i})
                    if spec is not None and spec.fields:
                        experiment = spec.vary_experiment(experiment, plants.seed, i)[0]
                    add(entry, name, k, ScoreRun(for_law(experiment), vary, plants.seed, i))
    return ScorePlan(protocol, base, tuple(entries), robot, cells, runs)


def _check_level(experiment: Experiment, robot: Robot, what: str) -> None:
    try:
        build_plant(experiment, setup_robot(experiment, robot))
    except ParameterError as error:
        raise ParameterError(f"{what}: {error}") from None
