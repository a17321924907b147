"""The basis-size study as a resumable batch of runs, written to an output folder.

A study is a base :class:`~lcp_control.experiment.definition.Experiment` and the (scenario, size)
cells of its
result table, one row each: every basis size (number of terms) × every scenario
(:func:`plan_study`, what ``lcp-bench`` runs), or any list of cells (:func:`plan_runs`, e.g. the
paper's runs and the full grid that ``examples/scara_tracking.py`` reproduces), optionally at
every point of a sweep over numeric fields of the experiment (:mod:`lcp_control.study.sweeps`). The
scenarios that use no basis (``no-robust``, ``conventional``: their controllers have no
``terms``) give the same run for every size, so each is simulated **once** and its row repeated
on every size with ``"shared": true`` (the table marks it ``=``).

Output folder::

    out/
      .lock          locked (filelock: flock / msvcrt) while a study writes here; a second
                     study refuses, and the system frees it when the process dies
      experiment.toml  the experiment and the study's design (``lcp-bench run`` runs it again)
      study.json     the parameters of the runs in runs/ (the experiment's dotted fields)
      runs/<key>.json  one finished run each, written as soon as it completes
      results.csv, results.json, results.png   the study's table, written at the end
      failures.log   the traceback of every run whose law raised or returned a wrong shape
                     (then no results files: the study raises LawFailedError, and a rerun
                     reuses every run in runs/)

Every file is written by :func:`lcp_control.core.files.write_atomic`, so a killed study leaves only
whole files; a re-run with the same folder and parameters skips the runs
found in ``runs/``. A folder holding runs of *different* parameters is refused unless ``force``.

Results are deterministic for a given experiment (``law.seed`` included): every field of a row
but the timings (:data:`TIMING_KEYS`) is bit-identical between runs, processes and machines
with the same library versions.

Modules, each importing only those listed before it:

* :mod:`.sizes` — basis sizes from the command line (:func:`parse_sizes`);
* :mod:`.plan` — the runs and the table they fill (:class:`PlannedRun`, :class:`StudyPlan`,
  :func:`plan_study`, :func:`plan_runs`, :func:`plan_monte_carlo`);
* :mod:`.execution` — simulating runs in engine batches, here, in a process pool or on Dask
  (:func:`execute`, :func:`simulate_specs`, :func:`simulate_row`; a run whose law failed is a
  :class:`RunFailure`);
* :mod:`.folder` — the output folder and its lock (:class:`StudyFolder`,
  :func:`study_parameters`, :func:`versions`);
* :mod:`.results` — the filled table and its CSV (:class:`StudyResult`, :func:`table_rows`,
  :data:`CSV_COLUMNS`, :data:`TIMING_KEYS`);
* :mod:`.figures` — ``results.png`` and the page of the best run (:func:`plot_study`,
  :func:`write_best_html`);
* :mod:`.run` — all of it in order (:func:`run_study`, :func:`write_results`).
"""

from __future__ import annotations

from lcp_control.core.deprecation import renamed_attributes
from lcp_control.study.driver import run_study, write_results
from lcp_control.study.ensemble import START_OFFSETS_M, add_ensembles
from lcp_control.study.execution import (
    DEFAULT_BATCH,
    RunFailure,
    chunks,
    execute,
    simulate_row,
    simulate_specs,
)
from lcp_control.study.figures import plot_study, write_best_html
from lcp_control.study.folder import StudyFolder, study_parameters, versions
from lcp_control.study.oneliners import monte_carlo, sweep
from lcp_control.study.plan import PlannedRun, StudyPlan, plan_monte_carlo, plan_runs, plan_study
from lcp_control.study.results import CSV_COLUMNS, TIMING_KEYS, StudyResult, table_rows
from lcp_control.study.sizes import parse_sizes

__all__ = [
    "monte_carlo",
    "sweep",
    "CSV_COLUMNS",
    "DEFAULT_BATCH",
    "RunFailure",
    "PlannedRun",
    "START_OFFSETS_M",
    "StudyFolder",
    "StudyPlan",
    "StudyResult",
    "TIMING_KEYS",
    "add_ensembles",
    "chunks",
    "execute",
    "parse_sizes",
    "plan_monte_carlo",
    "plan_runs",
    "plan_study",
    "plot_study",
    "run_study",
    "simulate_row",
    "simulate_specs",
    "study_parameters",
    "table_rows",
    "versions",
    "write_best_html",
    "write_results",
]


#: Names of lcp-control 0.1 (DeprecationWarning).
__getattr__ = renamed_attributes(__name__, {
    "RunSpec": "lcp_control.study.plan:PlannedRun",
})
