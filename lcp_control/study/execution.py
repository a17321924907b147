"""Simulating a study's runs: in batches of the engine, here, in a process pool or on Dask.

Runs are independent and deterministic, so where they run and how they are batched changes no
number of their rows (only the timings, :data:`lcp_control.study.TIMING_KEYS`).
"""

from __future__ import annotations

import math
import numbers
import traceback
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

from lcp_control.core.exceptions import LcpError, ParameterError, RunsFailedError
from lcp_control.experiment.scenarios import Run, build_run, record, scenario_law
from lcp_control.model.robot import Robot
from lcp_control.sim.engine import ClosedLoop, check_loop, simulate_loops
from lcp_control.sim.result import SimulationResult
from lcp_control.study import montecarlo, sweeps
from lcp_control.study.plan import PlannedRun, StudyPlan
from lcp_control.study.workers import run_parts

#: The folders of a study that keeps its series: the runs' HDF5 files, their overviews.
SERIES, FIGURES = "series", "figures"
#: Runs per engine call by default.
DEFAULT_BATCH = 64


@dataclass(frozen=True)
class RunFailure:
    """A run of a study that did not finish: its law raised in its step or returned a wrong
    shape, or its drawn plant was refused. Plain text, so it crosses to and from worker
    processes whatever the exception was."""

    key: str
    scenario: str
    #: The name of the run's law (:func:`lcp_control.experiment.scenarios.scenario_law`).
    law: str
    #: ``"Type: message"`` of the exception.
    error: str
    #: The formatted traceback, notes and causes included.
    traceback: str
    #: True when the engine refused the run before it started (a drawn plant it cannot
    #: integrate at dt), False when the law failed while the run went on.
    refused: bool = False

    @classmethod
    def of(cls, spec: PlannedRun, error: BaseException, *, refused: bool = False) -> RunFailure:
        return cls(spec.key, spec.scenario, scenario_law(spec.scenario).name,
                   f"{type(error).__name__}: {error}",
                   "".join(traceback.format_exception(error)), refused)


def simulate_specs(specs: Sequence[PlannedRun], robot: Robot, plan: StudyPlan | None = None,
                   series: str | None = None, *, threads: int = 1) -> list[dict | RunFailure]:
    """Simulate ``specs`` on ``robot`` (the one their experiment names) as one batch of the engine
    and return their result rows (see :func:`lcp_control.experiment.scenarios.record`), in order.

    Each distinct (scenario, terms) is built once; a Monte-Carlo spec (``draw`` set) runs that
    controller on the true plant drawn by ``plan.variation`` (:func:`montecarlo.varied_loop`),
    and its row adds ``index`` and ``draws``. A run that diverges is a finished run too: its
    row holds the metrics of the samples before the failure and the message in ``diverged``.
    A run whose law raised in its step (or returned a wrong shape), or whose drawn plant the
    engine refuses (:func:`~lcp_control.sim.engine.check_loop`), gives a :class:`RunFailure` in
    its place; every other run of the batch finishes and gives its row.
    """
    if not specs:
        return []
    built: dict[tuple, Run] = {}
    loops: list = [None] * len(specs)
    out: list = [None] * len(specs)
    for k, spec in enumerate(specs):
        try:
            loops[k] = _loop(spec, robot, plan, built)
            check_loop(loops[k][0], spec.experiment.sim.duration, spec.experiment.sim.dt)
        except LcpError as exc:  # a drawn plant the engine refuses: this run alone
            out[k] = RunFailure.of(spec, exc, refused=True)
    # one engine batch per (duration, dt, record_every), which a sweep may change, and per law
    # and state size (terms), so that a row's wall time per step (its share of the batch) is
    # its own law's cost
    grid = {}
    for k, spec in enumerate(specs):
        if out[k] is None:
            sim = spec.experiment.sim
            controller = loops[k][0].controller
            law = (type(controller), controller.label, controller.state_size)
            grid.setdefault((sim.duration, sim.dt, sim.record_every, law), []).append(k)
    results: list = [None] * len(specs)
    for (duration, dt, every, _), members in grid.items():
        try:
            batch = simulate_loops([loops[k][0] for k in members], duration, dt,
                                   threads=threads, record_every=every)
        except RunsFailedError as exc:
            batch = exc.results
            for index, error in exc.errors.items():
                out[members[index]] = RunFailure.of(specs[members[index]], error)
        for k, result in zip(members, batch, strict=True):
            results[k] = result
    for k, spec in enumerate(specs):
        if out[k] is None:
            _, run, extra = loops[k]
            row = record(run, results[k])
            row["key"] = spec.key
            row.update(extra)
            out[k] = row
            if series is not None:  # the run's time series and its figure, beside its row
                keep_series(Path(series), spec, results[k])
    return out


def series_path(folder: Path, key: str) -> Path:
    """Where a study keeps a run's time series (:meth:`SimulationResult.save`)."""
    return folder / SERIES / f"{key}.h5"


def figure_path(folder: Path, key: str) -> Path:
    """Where a study draws a kept run's overview
    (:func:`lcp_control.present.plots.plot_overview`)."""
    return folder / FIGURES / f"{key}.png"


def keep_series(folder: Path, spec: PlannedRun, result: SimulationResult) -> None:
    """Save ``result`` (its experiment in its provenance) to :func:`series_path` and draw its
    overview to :func:`figure_path`."""
    from lcp_control.core.files import write_figure
    from lcp_control.present.plots import plot_overview

    result.provenance.setdefault("experiment", spec.experiment.to_toml())
    for sub in (SERIES, FIGURES):
        (folder / sub).mkdir(parents=True, exist_ok=True)
    result.save(series_path(folder, spec.key))
    write_figure(figure_path(folder, spec.key), plot_overview(result))


def _loop(spec: PlannedRun, robot: Robot, plan: StudyPlan | None, built: dict
          ) -> tuple[ClosedLoop, Run, dict]:
    """The closed loop of ``spec``, the run it was built from, and the row fields it adds."""
    cell = id(spec.experiment)
    if cell not in built:
        # the plan checked the path (plan_runs); the run's own checks stay
        built[cell] = build_run(spec.experiment, robot=robot, check_path=False)
    run = built[cell]
    if spec.draw is None:
        return run.loop(), run, {}
    if plan is None or plan.variation is None:
        raise ParameterError(f"run {spec.key!r} needs the Monte-Carlo plan it belongs to")
    loop, draws = montecarlo.varied_loop(run, plan.variation, plan.draw_seed, spec.draw)
    extra = {"index": spec.draw, "draws": draws}
    if plan.variation.fields:  # the values its experiment's varied fields were drawn to
        extra["varied"] = {name: spec.experiment.get(name)
                           for name in (s.name for s in plan.variation.fields)}
    return loop, run, extra


def chunks(specs: Sequence[PlannedRun], batch: int, jobs: int) -> list[list[PlannedRun]]:
    """``specs`` in batches of at most ``batch`` runs, small enough that ``jobs`` workers all
    get work. Runs are independent, so the split changes no result."""
    if not specs:
        return []
    size = max(1, min(batch, math.ceil(len(specs) / max(jobs, 1))))
    return [list(specs[k:k + size]) for k in range(0, len(specs), size)]


def execute(
    specs: Sequence[PlannedRun],
    robot: Robot,
    *,
    jobs: int = 1,
    scheduler: str | None = None,
    batch: int = DEFAULT_BATCH,
    plan: StudyPlan | None = None,
    series: Path | None = None,
) -> Iterator[dict | RunFailure]:
    """Simulate ``specs`` on ``robot`` in batches of the engine, yielding each row once its
    batch finishes (batches in finishing order, rows in batch order), or a
    :class:`RunFailure` for a run whose law failed (:func:`simulate_specs`).

    Args:
        robot: Sent to the workers pickled (0.1 MB for the SCARA, exact: Pinocchio serialises
            the model), so no worker parses the URDF again.
        jobs: Local processes. 1 runs in this process; more use a ``spawn`` process pool (a
            fresh interpreter per worker, safe with Pinocchio's threads and state).
        scheduler: Address of a Dask distributed scheduler (``tcp://host:8786``); the batches
            are sent to its workers instead (needs ``lcp-control[distributed]``).
        batch: Most runs per engine call (memory: about 0.16 MB per simulated second and run).
        plan: The study the specs belong to (needed for Monte-Carlo specs).
    """
    if isinstance(batch, bool) or not isinstance(batch, numbers.Integral) or batch < 1:
        raise ParameterError(f"--batch {batch!r}: expected a whole number of runs ≥ 1")
    groups = chunks(specs, int(batch), 1 if scheduler is None and jobs <= 1 else jobs)
    yield from run_parts(simulate_specs, groups, robot, plan,
                         None if series is None else str(series), jobs=jobs,
                         scheduler=scheduler)


def simulate_row(plan: StudyPlan, row: dict) -> SimulationResult:
    """Simulate again the run behind a table row, for its arrays (files keep only metrics).

    Runs are deterministic, so this is the same run as the row's, sample for sample.
    """
    point = {name: row[name] for name in sweeps.fields_of(plan.sweep)}
    spec = plan.spec(row["scenario"], row["terms"], row.get("index"), point)
    loop, _, _ = _loop(spec, plan.robot, plan, {})
    sim = spec.experiment.sim
    [result] = simulate_loops([loop], sim.duration, sim.dt, record_every=sim.record_every)
    return result

