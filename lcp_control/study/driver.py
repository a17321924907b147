"""A study from plan to results files: the missing runs simulated into its folder, then its
table, ``results.csv``, ``results.json`` and ``results.png`` written."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from pathlib import Path

from lcp_control.core.exceptions import LawFailedError, ParameterError
from lcp_control.core.files import write_atomic, write_figure, write_json
from lcp_control.experiment.scenarios import scenario_law
from lcp_control.study.design import write_design
from lcp_control.study.ensemble import add_ensembles
from lcp_control.study.execution import DEFAULT_BATCH, RunFailure, execute, series_path
from lcp_control.study.figures import results_figure
from lcp_control.study.folder import StudyFolder, reusable
from lcp_control.study.plan import PlannedRun, StudyPlan
from lcp_control.study.results import StudyResult, table_rows


def run_study(
    plan: StudyPlan,
    out: str | Path,
    *,
    jobs: int = 1,
    scheduler: str | None = None,
    force: bool = False,
    progress: Callable[[int, int, dict | None], None] | None = None,
    command: Sequence[str] | None = None,
    batch: int = DEFAULT_BATCH,
    ensemble: bool = False,
    keep_series: bool = False,
) -> StudyResult:
    """Run the plan's missing runs into ``out`` and write its results files.

    A run whose law raised in its step or returned a wrong shape stops that run alone: every
    other run is written to ``runs/`` as it finishes (a rerun reuses them), each failed run's
    traceback goes to ``failures.log`` in ``out``, and :class:`~lcp_control.core.exceptions.
    LawFailedError` is raised, one line per failed law, instead of writing the results files.

    Args:
        plan: From :func:`~lcp_control.study.plan_study`, :func:`~lcp_control.study.plan_runs`
            or :func:`~lcp_control.study.plan_monte_carlo`.
        out: Output folder (created).
        jobs, scheduler, batch: Where the runs go and how many per engine call (see
            :func:`execute`); results do not depend on them.
        force: Redo every run, and replace runs of other parameters. (A registered law
            whose module changed redoes its own runs without it: :func:`.folder.reusable`.)
        progress: Called as ``progress(done, total, row)`` once before the first run (``row``
            None, ``done`` the runs found finished) and then after each run, once its file is
            in ``runs/`` (so a callback sees ``done`` whole run files there, the lock held).
        command: The command line, stored in ``results.json``.
        ensemble: Also run every cell at the perturbed starts of
            :mod:`~lcp_control.study.ensemble` (not kept in ``runs/``) and report a chaotic
            cell as its median and range.
        keep_series: Keep each run's time series beside its row: ``series/<run>.h5``
            (:meth:`~lcp_control.sim.result.SimulationResult.save`, its experiment included) and
            its overview ``figures/<run>.png``; a finished run without its series is simulated
            again. ``lcp-bench plot`` redraws the figures from them
            (:func:`~lcp_control.study.replot.replot`).
    """
    if jobs < 1:
        raise ParameterError(f"jobs={jobs}: expected at least 1 process")
    folder = StudyFolder(Path(out))
    start = time.perf_counter()
    with folder.locked():
        folder.claim(plan.experiment, force=force, plan=plan)
        write_design(plan, folder.path, ensemble=ensemble)  # `lcp-bench run` runs it again
        finished = folder.finished()
        wanted = plan.runs
        runs = {spec.key: finished[spec.key] for spec in wanted
                if spec.key in finished and reusable(finished[spec.key], spec.scenario)
                and (not keep_series or series_path(folder.path, spec.key).is_file())}
        missing = [spec for spec in wanted if spec.key not in runs]
        done = len(runs)
        if progress:
            progress(done, len(wanted), None)
        failures: list[RunFailure] = []
        for row in execute(missing, plan.robot, jobs=jobs, scheduler=scheduler, batch=batch,
                           plan=plan, series=folder.path if keep_series else None):
            if isinstance(row, RunFailure):
                failures.append(row)
                continue
            folder.save_run(row)
            runs[row["key"]] = row
            done += 1
            if progress:
                progress(done, len(wanted), row)
        if failures:
            raise _failed(failures, wanted, len(runs), folder.write_failures(failures),
                          folder.runs_dir)
        folder.clear_failures()
        result = StudyResult(plan, table_rows(plan, runs), simulated=len(missing),
                             reused=len(wanted) - len(missing))
        if ensemble:
            add_ensembles(result, threads=max(1, jobs))
        result.wall_s = time.perf_counter() - start
        write_results(result, folder.path, command=command)
    return result


def write_results(result: StudyResult, out: Path, command: Sequence[str] | None = None) -> None:
    """``results.csv``, ``results.json`` and ``results.png`` (C_f and wall time vs terms; for a
    Monte-Carlo study the ECDF and box plot of C_f, and ``statistics.csv``; for a sweep the maps
    of :mod:`lcp_control.study.maps`)."""
    write_atomic(out / "results.csv", result.to_csv())
    write_json(out / "results.json", result.to_json(command))
    if result.plan.variation is not None:
        write_atomic(out / "statistics.csv", result.statistics_csv())
    write_figure(out / "results.png", results_figure(result), dpi=120)


def _failed(failures: Sequence[RunFailure], wanted: Sequence[PlannedRun], written: int,
            log: Path, runs_dir: Path) -> LawFailedError:
    """One line per failed law: its first failed run (in the plan's order) and its error, how
    many of its runs failed, where the finished runs and the tracebacks are."""
    order = {spec.key: k for k, spec in enumerate(wanted)}
    by_law: dict[tuple[str, bool], list[RunFailure]] = {}
    for failure in sorted(failures, key=lambda f: order[f.key]):
        by_law.setdefault((failure.law, failure.refused), []).append(failure)
    lines = []
    for (law, refused), failed in by_law.items():
        runs = sum(1 for spec in wanted if scenario_law(spec.scenario).name == law)
        what = ("the engine refused run" if refused else "failed in run")
        lines.append(f"law {law!r}: {what} {failed[0].key!r}: {failed[0].error} "
                     f"({len(failed)} of its {runs} runs {'refused' if refused else 'failed'}; "
                     f"the {written} finished runs are in {runs_dir}, the tracebacks in {log})")
    return LawFailedError("\n".join(lines), list(failures))
