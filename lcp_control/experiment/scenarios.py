"""The paper's study as data, in one import: the experiment, the scenarios and how a run is
built.

Each part lives in its own module; this one gathers them under the names the study, the bench,
the examples and the tests use:

* :mod:`lcp_control.experiment.definition`: :class:`Experiment`, every choice of a run (the
  choices table of the documentation), read from and written to TOML;
* :mod:`lcp_control.experiment.arms`: :func:`arm_experiment` / :func:`arm_placement` (an
  experiment for any arm);
* :mod:`lcp_control.control.scenario`: the scenario names, the grid {exact, uncertain,
  kinematic, motor nominal model} × {Legendre law, u_r = 0, conventional law}
  (:class:`Scenario`, :data:`SCENARIOS`, :data:`ALL_SCENARIOS`), the paper's runs
  (:func:`paper_study`), and any other law on those models by name (:func:`scenario_law`,
  :mod:`lcp_control.control.registry`);
* :mod:`lcp_control.experiment.stages`: robot → path and start → plant → law → sensing, each
  a function, and :func:`build_run` composing them;
* :mod:`lcp_control.experiment.run`: the :class:`Run` they give and its table row
  (:func:`record`).
"""

from __future__ import annotations

import warnings

from lcp_control.control.scenario import (
    ALL_SCENARIOS,
    GRID,
    LAWS,
    NOMINAL_MODELS,
    PAPER_TERMS,
    SCENARIOS,
    Scenario,
    check_scenario,
    paper_study,
    run_name,
    scenario_law,
    scenario_name,
    scenario_parts,
)
from lcp_control.experiment.arms import ARM_GEAR, arm_experiment, arm_placement
from lcp_control.experiment.definition import RENAMED, Experiment
from lcp_control.experiment.run import Run, record
from lcp_control.experiment.stages import (
    build_controller,
    build_plant,
    build_run,
    build_sensing,
    check_experiment,
    for_law,
    nominal_model,
    plan_path,
    setup_robot,
    start_configuration,
    true_disturbance_bound,
)


def Setup(**fields: object) -> Experiment:  # noqa: N802  (the former class's name)
    """The former flat setup, deprecated: the :class:`Experiment` of its fields, each moved to
    its dotted name (:data:`lcp_control.experiment.definition.RENAMED`), with a DeprecationWarning
    that names the new spelling. It goes in the next release."""
    moved = {"robot": "robot.source", "path": "path.shape", **RENAMED}
    changes = {moved.get(name, name): value for name, value in fields.items()}
    warnings.warn(f"Setup is now Experiment: write Experiment().replace({changes!r})",
                  DeprecationWarning, stacklevel=2)
    return Experiment().replace(changes)


__all__ = [
    "ALL_SCENARIOS",
    "GRID",
    "ARM_GEAR",
    "LAWS",
    "NOMINAL_MODELS",
    "PAPER_TERMS",
    "Experiment",
    "Run",
    "SCENARIOS",
    "Scenario",
    "Setup",
    "arm_experiment",
    "arm_placement",
    "build_controller",
    "build_plant",
    "build_run",
    "build_sensing",
    "check_experiment",
    "check_scenario",
    "for_law",
    "nominal_model",
    "paper_study",
    "plan_path",
    "record",
    "run_name",
    "scenario_law",
    "scenario_name",
    "scenario_parts",
    "setup_robot",
    "start_configuration",
    "true_disturbance_bound",
]
