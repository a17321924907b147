"""One experiment: the typed, nested description of a run (:class:`Experiment`, held in a TOML
file, changed by dotted keys), and how it becomes a simulated run.

The modules, lowest first: :mod:`.definition` (the experiment and its parts), :mod:`.run` (a
built run), :mod:`.stages` (experiment → robot, plant, law, run; :func:`simulate`),
:mod:`.arms` (an experiment placed on any arm) and :mod:`.scenarios` (the deprecated flat
``Setup``).
"""

from __future__ import annotations

from lcp_control.experiment.definition import (
    NOMINAL_MODELS,
    RENAMED,
    START_CURRENTS,
    Experiment,
    LawSpec,
    NominalSpec,
    PathSpec,
    PlantSpec,
    RobotSpec,
    SimSpec,
    StartSpec,
    field_type,
    field_unit,
    field_units,
    json_schema,
    numeric_fields,
    result_units,
)

__all__ = [
    "NOMINAL_MODELS", "RENAMED", "START_CURRENTS", "Experiment", "LawSpec", "NominalSpec",
    "PathSpec", "PlantSpec", "RobotSpec", "SimSpec", "StartSpec", "field_type", "field_unit",
    "field_units", "json_schema", "numeric_fields", "result_units",
]
