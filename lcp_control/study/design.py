"""A study's design beside its experiment, in one file: ``experiment.toml``.

The file holds the base :class:`~lcp_control.experiment.definition.Experiment` and, in a ``[study]``
table, what the study varies around it: its scenarios, basis sizes, sweep, and for a
Monte-Carlo study the number of drawn plants, their spreads and seed. Every study folder
writes the file of the study it ran (:func:`write_design`), and ``lcp-bench run
FOLDER/experiment.toml`` runs that study again, row for row.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from lcp_control.control.scenario import SCENARIOS
from lcp_control.core import toml_text, typed
from lcp_control.core.exceptions import ParameterError
from lcp_control.core.files import write_atomic
from lcp_control.experiment.definition import Experiment, json_schema
from lcp_control.model.robot import Robot
from lcp_control.model.variations import VariationSpec
from lcp_control.study.plan import StudyPlan, plan_monte_carlo, plan_study

#: The file a study folder writes its experiment and design to.
FILE = "experiment.toml"


@dataclass(frozen=True)
class StudyDesign:
    """What a study varies around its experiment.

    Attributes:
        scenarios: The scenarios (the grid's names, or ``<model>-<law>``).
        sizes: The basis sizes of the laws of a basis.
        sweep: Dotted field → its values: the study runs at every combination.
        plants: Monte-Carlo: the number of drawn true plants (0: none).
        vary: Monte-Carlo: the spreads by name (``mass = "20%"``).
        draw_seed: Monte-Carlo: the seed of the draws.
        ensemble: Also run every cell with its start moved by 1e-15 … 1e-12 m.
    """

    scenarios: tuple[str, ...] = SCENARIOS
    sizes: tuple[int, ...] = (11, 13, 15, 17, 19)
    sweep: dict[str, tuple[Any, ...]] = field(default_factory=dict)
    plants: int = 0
    vary: dict[str, str] = field(default_factory=dict)
    draw_seed: int = 0
    ensemble: bool = False


def file_schema() -> dict:
    """The JSON Schema of an experiment file that may hold a ``[study]`` table (every study
    folder's ``experiment.toml``): :func:`lcp_control.experiment.definition.json_schema` and the
    :class:`StudyDesign`'s table."""
    schema = json_schema()
    study = typed.schema(StudyDesign)
    schema["properties"]["study"] = {k: v for k, v in study.items()
                                     if k not in ("$schema", "title")}
    schema["properties"]["study"]["description"] = (
        "What a study varies around the experiment (lcp-bench run reads it)")
    return schema


def design_of(plan: StudyPlan, *, ensemble: bool = False) -> StudyDesign:
    """The design of ``plan``."""
    return StudyDesign(
        scenarios=tuple(plan.scenarios), sizes=tuple(int(m) for m in plan.sizes),
        sweep={name: tuple(values) for name, values in plan.sweep},
        plants=int(plan.draws), vary={} if plan.variation is None else plan.variation.to_dict(),
        draw_seed=int(plan.draw_seed), ensemble=bool(ensemble))


def design_text(plan: StudyPlan, *, ensemble: bool = False) -> str:
    """The TOML text of the plan's experiment and design."""
    data = {**plan.experiment.to_data(),
            "study": typed.to_data(design_of(plan, ensemble=ensemble))}
    return toml_text.dumps(data, header="An lcp-control study: its experiment and, under "
                           "[study], what it varies.\nRun it again with: lcp-bench run "
                           "experiment.toml")


def write_design(plan: StudyPlan, folder: str | Path, *, ensemble: bool = False) -> Path:
    """Write ``folder/experiment.toml`` (:data:`FILE`)."""
    return write_atomic(Path(folder) / FILE, design_text(plan, ensemble=ensemble))


def read_design(path: str | Path) -> tuple[Experiment, StudyDesign | None]:
    """The experiment of a TOML file and its ``[study]`` design (None without one).

    Raises:
        ParameterError: one line naming the file, the line and the field.
    """
    data, lines, _ = toml_text.read(path)
    study = data.pop("study", None)
    experiment = Experiment.from_data(data, source=str(path), lines=lines)
    if study is None:
        return experiment, None
    where = typed.Where(str(path), lines)
    if not isinstance(study, dict):
        raise ParameterError(f"{where.at('study')}: expected a [study] table")
    design = typed.build(StudyDesign, study, "study", where)
    if design.vary:
        VariationSpec.parse(design.vary)  # the spreads' grammar, named now
    return experiment, design


def plan_of(design: StudyDesign, experiment: Experiment, robot: Robot) -> StudyPlan:
    """The study ``design`` makes of ``experiment`` on ``robot``: the size study (at every
    point of its sweep), or with Monte-Carlo plants the Monte-Carlo study."""
    sweep = tuple((name, tuple(values)) for name, values in design.sweep.items())
    if not design.plants:
        if design.vary:
            raise ParameterError("--vary and --vary-file need --monte-carlo N")
        return plan_study(experiment, design.sizes, design.scenarios, robot=robot, sweep=sweep)
    if sweep:
        raise ParameterError("--monte-carlo runs at one experiment: give single values, not "
                             "a sweep")
    if not design.vary:
        raise ParameterError("--monte-carlo needs the spreads: --vary NAME=SPREAD ... or "
                             "--vary-file FILE (one of them)")
    terms = experiment.replace({"law.terms": design.sizes[0]})
    return plan_monte_carlo(terms, design.scenarios, design.plants,
                            VariationSpec.parse(design.vary), seed=design.draw_seed,
                            robot=robot)
