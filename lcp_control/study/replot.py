"""Redraw a study's figures from its folder, without simulating: ``lcp-bench plot FOLDER``.

The folder's ``experiment.toml`` says the study (:mod:`lcp_control.study.design`), its
``runs/`` hold the rows, and, for a study run with ``keep_series``, ``series/`` holds each
run's time series (:meth:`~lcp_control.sim.result.SimulationResult.save`). :func:`replot` draws
``results.png`` from the rows and each kept run's overview ``figures/<run>.png`` from its
loaded series, the figures the study drew.
"""

from __future__ import annotations

from pathlib import Path

from lcp_control.core.exceptions import StudyFolderError
from lcp_control.core.files import write_figure
from lcp_control.model.loading import load_robot
from lcp_control.sim.result import load_result
from lcp_control.study.design import FILE, plan_of, read_design
from lcp_control.study.execution import SERIES, figure_path
from lcp_control.study.figures import results_figure
from lcp_control.study.folder import StudyFolder
from lcp_control.study.results import StudyResult, table_rows


def replot(folder: str | Path) -> list[Path]:
    """Redraw the figures of the study in ``folder``; return the files written.

    Raises:
        StudyFolderError: the folder holds no study (no ``experiment.toml``), or some of the
            study's runs are not finished there.
        ParameterError: its ``experiment.toml`` does not read (file, line, field named).
    """
    folder = Path(folder)
    if not (folder / FILE).is_file():
        raise StudyFolderError(f"{folder}: no {FILE} here: not a study folder of lcp-bench")
    experiment, design = read_design(folder / FILE)
    spec = experiment.robot
    plan = plan_of(design, experiment, load_robot(spec.source, spec.tip, axes=spec.axes))
    finished = StudyFolder(folder).finished()
    missing = [run.key for run in plan.runs if run.key not in finished]
    if missing:
        raise StudyFolderError(f"{folder}: {len(missing)} of the study's {len(plan.runs)} runs "
                               f"are not finished (first: {missing[0]!r}); run it first")
    result = StudyResult(plan, table_rows(plan, finished), reused=len(plan.runs))
    written = [write_figure(folder / "results.png", results_figure(result), dpi=120)]
    from lcp_control.present.plots import plot_overview

    for path in sorted((folder / SERIES).glob("*.h5")):
        written.append(write_figure(figure_path(folder, path.stem),
                                    plot_overview(load_result(path))))
    return written

