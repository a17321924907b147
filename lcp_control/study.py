"""The basis-size study as a resumable batch of runs, written to an output folder.

A study is a base :class:`~lcp_control.scenarios.Setup` and the (scenario, size) cells of its
result table, one row each: every basis size (number of terms) × every scenario
(:func:`plan_study`, what ``lcp-bench`` runs), or any list of cells (:func:`plan_runs`, e.g. the
paper's runs and the full grid that ``examples/scara_tracking.py`` reproduces), optionally at
every point of a sweep over numeric Setup fields (:mod:`lcp_control.sweeps`). The scenarios
that use no basis (``no-robust``, ``conventional``: their controllers have no ``terms``) give the
same run for every size, so each is simulated **once** and its row repeated on every size with
``"shared": true`` (the table marks it ``=``).

Output folder::

    out/
      .lock          locked (filelock: flock / msvcrt) while a study writes here; a second
                     study refuses, and the system frees it when the process dies
      study.json     the parameters of the runs in runs/ (Setup without ``terms``)
      runs/<key>.json  one finished run each, written as soon as it completes
      results.csv, results.json, results.png   the study's table, written at the end

Every file is written by :func:`lcp_control.files.write_atomic`, so a killed study leaves only
whole files; a re-run with the same folder and parameters skips the runs
found in ``runs/``. A folder holding runs of *different* parameters is refused unless ``force``.

Results are deterministic for a given setup (``seed`` included): every field of a row but the
timings (:data:`TIMING_KEYS`) is bit-identical between runs, processes and machines with the same
library versions.
"""

from __future__ import annotations

import contextlib
import csv
import dataclasses
import io
import json
import math
import multiprocessing
import numbers
import platform
import re
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin
from filelock import FileLock, Timeout

from . import __version__, metrics, montecarlo, sweeps
from .engine import ClosedLoop, check_step, simulate_batch
from .exceptions import ParameterError, StudyFolderError
from .files import TEMPORARY_GLOB, write_atomic, write_figure, write_json
from .loading import load_robot
from .motors import MotorSet
from .plant import ElectricPlant
from .result import SimulationResult
from .robot import Robot
from .scenarios import SCENARIOS, Run, Setup, build_run, check_scenario, record
from .variations import VariationSpec

#: Row fields that measure the machine, not the run; everything else is bit-identical.
TIMING_KEYS = ("wall_s", "sim_s_per_wall_s")
#: Column order of ``results.csv`` (lists are joined with spaces; the controller's parameters
#: are only in ``results.json``).
CSV_COLUMNS = (
    "name", "scenario", "controller", "basis", "terms", "uses_basis", "shared", "best",
    "C_f", "ise", "iae", "rms", "max_abs_voltage", "max_abs_voltage_command", "final_error",
    "rms_voltage", "voltage_variation", "voltage_hf_rms",
    "feedback", "wall_s",
    "sim_s_per_wall_s", "saturation_fraction", "near_singular_fraction", "max_abs_coefficient",
    "diverged", "robot",
)
_LOCK, _STUDY, _RUNS = ".lock", "study.json", "runs"
#: Runs per engine call by default.
DEFAULT_BATCH = 64


# --- what to run ----------------------------------------------------------------------------------
def parse_sizes(tokens: Iterable[str]) -> tuple[int, ...]:
    """Basis sizes from CLI tokens: whole numbers ``11 13`` or inclusive ranges ``11:19:2``.

    Tokens may also be separated by commas or spaces inside one string. The result is sorted
    and without repeats.

    Raises:
        ParameterError: For a token that is not a size ≥ 1 or a non-empty range of them.
    """
    sizes: set[int] = set()
    words = [w for token in tokens for w in re.split(r"[,\s]+", str(token)) if w]
    if not words:
        raise ParameterError("no basis sizes given: expected e.g. '11 13' or '11:19:2'")
    for word in words:
        parts = word.split(":")
        if len(parts) > 3 or not all(re.fullmatch(r"[+-]?\d+", p) for p in parts):
            raise ParameterError(
                f"size {word!r}: expected a whole number of terms (e.g. 11) or a range "
                f"start:stop[:step] (e.g. 11:19:2)"
            )
        numbers = [int(p) for p in parts]
        if len(numbers) == 1:
            values = numbers
        else:
            start, stop = numbers[0], numbers[1]
            step = numbers[2] if len(numbers) == 3 else 1
            if step < 1:
                raise ParameterError(f"size range {word!r}: the step must be ≥ 1, got {step}")
            if stop < start:
                raise ParameterError(
                    f"size range {word!r} is empty: start {start} is after stop {stop} "
                    f"(ranges include stop and count up, e.g. 11:19:2)"
                )
            values = list(range(start, stop + 1, step))
        for value in values:
            if value < 1:
                raise ParameterError(f"size {value} (from {word!r}): a basis needs ≥ 1 terms")
        sizes.update(values)
    return tuple(sorted(sizes))


@dataclass(frozen=True)
class RunSpec:
    """One simulation of the study: a setup, a scenario and a basis size.

    ``terms`` is None for a scenario whose controller uses no basis; that run is shared by
    every size of the study.
    """

    setup: Setup
    scenario: str
    terms: int | None
    #: Index of the true plant drawn for a Monte-Carlo run (None: the nominal plant).
    draw: int | None = None
    #: The values of the swept Setup fields in this run (already in ``setup``).
    point: tuple[tuple[str, float | int], ...] = ()

    @property
    def key(self) -> str:
        """File name stem in ``runs/``: ``nominal-legendre-11``, ``conventional``, with
        ``-draw00042`` for the 43rd plant of a Monte-Carlo study, and ``@field=value-...`` for
        a point of a sweep."""
        stem = self.scenario if self.terms is None else (
            f"{self.scenario}-{self.setup.basis}-{self.terms}")
        if self.draw is not None:
            stem = f"{stem}-draw{self.draw:05d}"
        return f"{stem}@{sweeps.label(dict(self.point))}" if self.point else stem


@dataclass(frozen=True)
class StudyPlan:
    """The runs of a study and how they fill its table: one row per (size, scenario) cell."""

    setup: Setup
    #: (scenario, terms) of every table row, sizes ascending, scenarios in the order given.
    cells: tuple[tuple[str, int], ...]
    #: scenario → whether its controller uses the basis.
    uses_basis: dict[str, bool]
    #: The loaded robot, shipped with every run (loading a URDF costs more than a short run).
    robot: Robot = field(repr=False, compare=False)
    #: Monte-Carlo: the spreads of the true plant, how many plants, and the seed of the draws
    #: (:mod:`lcp_control.variations`); None for a study on the nominal plant.
    variation: VariationSpec | None = None
    draws: int = 0
    draw_seed: int = 0
    #: Swept Setup fields and their values (:mod:`lcp_control.sweeps`); every cell runs at
    #: every point of their grid.
    sweep: sweeps.Sweep = ()

    @property
    def sizes(self) -> tuple[int, ...]:
        """The basis sizes of the table, ascending."""
        return tuple(sorted({size for _, size in self.cells}))

    @property
    def scenarios(self) -> tuple[str, ...]:
        """The scenarios of the table, in the order given."""
        return tuple(dict.fromkeys(scenario for scenario, _ in self.cells))

    @property
    def points(self) -> list[dict]:
        """The points of the sweep (one empty point without a sweep)."""
        return sweeps.points(self.sweep)

    def spec(self, scenario: str, size: int, draw: int | None = None,
             point: dict | None = None) -> RunSpec:
        point = point or {}
        if not self.uses_basis[scenario]:  # the same run at every value of these
            point = {k: v for k, v in point.items() if k not in sweeps.LEGENDRE_ONLY}
        setup = self.setup.replace(**point) if point else self.setup
        return RunSpec(setup, scenario, size if self.uses_basis[scenario] else None, draw,
                       tuple(point.items()))

    @property
    def runs(self) -> list[RunSpec]:
        """Distinct runs, point by point of the sweep: shared (basis-free) ones first, as they
        tend to be the longest; in a Monte-Carlo study every cell on every drawn plant, plant
        by plant. A basis-free run is the same at every value of the swept fields only the
        Legendre law reads (:data:`lcp_control.sweeps.LEGENDRE_ONLY`), so it appears once."""
        runs: dict[str, RunSpec] = {}
        for point in self.points:
            if self.variation is not None:
                specs = [self.spec(s, m, i, point) for i in range(self.draws)
                         for s, m in self.cells]
            else:
                specs = sorted({self.spec(s, m, None, point).key: self.spec(s, m, None, point)
                                for s, m in self.cells}.values(),
                               key=lambda r: r.terms is not None)
            for spec in specs:
                runs.setdefault(spec.key, spec)
        return list(runs.values())


def plan_study(
    setup: Setup, sizes: Sequence[int], scenarios: Sequence[str], *, robot: Robot | None = None,
    sweep: sweeps.Sweep = (),
) -> StudyPlan:
    """The full table of a study, every size × every scenario (see :func:`plan_runs`), at
    every point of ``sweep``."""
    if not scenarios:
        raise ParameterError(f"no scenarios given; available scenarios: {list(SCENARIOS)}")
    if not sizes:
        raise ParameterError("no basis sizes given")
    return plan_runs(setup, [(s, m) for m in sizes for s in scenarios], robot=robot,
                     sweep=sweep)


def plan_runs(
    setup: Setup, cells: Iterable[tuple[str, int]], *, robot: Robot | None = None,
    sweep: sweeps.Sweep = (),
) -> StudyPlan:
    """Check every choice of a study of the given (scenario, terms) rows before anything runs;
    return its plan (e.g. ``plan_runs(Setup(), scenarios.paper_study())``, the paper's runs).

    ``robot`` is the robot ``setup`` names, if already loaded (else it is loaded here).
    Repeated cells count once; rows are ordered by size, then by the scenarios' first
    appearance.

    Checks ``dt``/``duration`` against the motors and builds every run once (robot, initial
    IK, basis, controller) without simulating it, so a bad argument fails in a second with
    an :class:`~lcp_control.exceptions.LcpError`, not after minutes of runs.
    """
    pairs = []
    for scenario, size in cells:
        if not isinstance(size, numbers.Integral) or size < 1:
            raise ParameterError(f"run ({scenario!r}, {size!r}): expected a whole number of "
                                 f"basis terms ≥ 1")
        pairs.append((check_scenario(scenario), int(size)))
    pairs = list(dict.fromkeys(pairs))
    if not pairs:
        raise ParameterError(f"no runs given; available scenarios: {list(SCENARIOS)}")
    order = {scenario: i for i, scenario in enumerate(dict.fromkeys(s for s, _ in pairs))}
    robot = robot or load_robot(setup.robot, setup.tip, axes=setup.axes)
    check_step(ElectricPlant(robot, MotorSet.for_robot(robot, overrides=setup.motors)),
               setup.dt, setup.duration)
    uses_basis: dict[str, bool] = {}
    for scenario, size in pairs:  # the first build checks the path, shared by every run
        if scenario not in uses_basis:
            run = build_run(setup, scenario, terms=size, robot=robot, check_path=not uses_basis)
            uses_basis[scenario] = "terms" in run.controller.describe()
    cells = tuple(sorted(pairs, key=lambda cell: (cell[1], order[cell[0]])))
    plan = StudyPlan(setup, cells, uses_basis, robot, sweep=tuple(sweep))
    for scenario, size in {plan.spec(s, m).key: (s, m) for s, m in cells}.values():
        build_run(setup, scenario, terms=size, robot=robot, check_path=False)  # sizes vs basis
    # every swept value, on each scenario once; the path again where a swept field moves it
    moves_path = bool(set(sweeps.fields_of(sweep)) & sweeps.PATH_FIELDS)
    for point in plan.points if sweep else ():
        for k, scenario in enumerate(plan.scenarios):
            spec = plan.spec(scenario, cells[0][1], None, point)
            build_run(spec.setup, scenario, terms=spec.terms, robot=robot,
                      check_path=moves_path and k == 0)
    labels = [sweeps.label(point) for point in plan.points]
    if len(set(labels)) != len(labels):
        twice = sorted({k for k in labels if labels.count(k) > 1})
        raise ParameterError(f"sweep values too close to tell apart in file names: {twice[:3]}")
    return plan


def plan_monte_carlo(
    setup: Setup,
    scenarios: Sequence[str],
    runs: int,
    variation: VariationSpec,
    *,
    seed: int = 0,
    robot: Robot | None = None,
) -> StudyPlan:
    """A Monte-Carlo study: every scenario (basis size ``setup.terms``) on ``runs`` true plants
    drawn by ``variation`` from ``seed`` (:mod:`lcp_control.montecarlo`), one row per run.

    Raises:
        ParameterError: for ``runs`` < 1, naming it, or a bad scenario (see :func:`plan_runs`).
    """
    if isinstance(runs, bool) or not isinstance(runs, numbers.Integral) or runs < 1:
        raise ParameterError(f"--monte-carlo {runs!r}: expected a whole number of runs N ≥ 1")
    if not scenarios:
        raise ParameterError(f"no scenarios given; available scenarios: {list(SCENARIOS)}")
    plan = plan_runs(setup, [(s, setup.terms) for s in scenarios], robot=robot)
    return dataclasses.replace(plan, variation=variation, draws=int(runs), draw_seed=int(seed))


# --- runs, in any process -------------------------------------------------------------------------
def simulate_specs(specs: Sequence[RunSpec], robot: Robot, plan: StudyPlan | None = None,
                   *, threads: int = 1) -> list[dict]:
    """Simulate ``specs`` on ``robot`` (the one their setup names) as one batch of the engine
    and return their result rows (see :func:`lcp_control.scenarios.record`), in order.

    Each distinct (scenario, terms) is built once; a Monte-Carlo spec (``draw`` set) runs that
    controller on the true plant drawn by ``plan.variation`` (:func:`montecarlo.varied_loop`),
    and its row adds ``index`` and ``draws``. A run that diverges is a finished run too: its
    row holds the metrics of the samples before the failure and the message in ``diverged``.
    """
    if not specs:
        return []
    built: dict[tuple, Run] = {}
    loops = [_loop(spec, robot, plan, built) for spec in specs]
    grid = {}  # one engine batch per (duration, dt): a sweep may change them
    for k, spec in enumerate(specs):
        grid.setdefault((spec.setup.duration, spec.setup.dt), []).append(k)
    results: list = [None] * len(specs)
    for (duration, dt), members in grid.items():
        batch = simulate_batch([loops[k][0] for k in members], duration, dt, threads=threads)
        for k, result in zip(members, batch, strict=True):
            results[k] = result
    rows = []
    for spec, (_, run, extra), result in zip(specs, loops, results, strict=True):
        row = record(run, result)
        row["key"] = spec.key
        row.update(extra)
        rows.append(row)
    return rows


def _loop(spec: RunSpec, robot: Robot, plan: StudyPlan | None, built: dict
          ) -> tuple[ClosedLoop, Run, dict]:
    """The closed loop of ``spec``, the run it was built from, and the row fields it adds."""
    cell = (id(spec.setup), spec.scenario, spec.terms)
    if cell not in built:
        # the plan checked the path (plan_runs); the run's own checks stay
        built[cell] = build_run(spec.setup, spec.scenario, terms=spec.terms, robot=robot,
                                check_path=False)
    run = built[cell]
    if spec.draw is None:
        return run.loop(), run, {}
    if plan is None or plan.variation is None:
        raise ParameterError(f"run {spec.key!r} needs the Monte-Carlo plan it belongs to")
    loop, draws = montecarlo.varied_loop(run, plan.variation, plan.draw_seed, spec.draw)
    return loop, run, {"index": spec.draw, "draws": draws}


def chunks(specs: Sequence[RunSpec], batch: int, jobs: int) -> list[list[RunSpec]]:
    """``specs`` in batches of at most ``batch`` runs, small enough that ``jobs`` workers all
    get work. Runs are independent, so the split changes no result."""
    if not specs:
        return []
    size = max(1, min(batch, math.ceil(len(specs) / max(jobs, 1))))
    return [list(specs[k:k + size]) for k in range(0, len(specs), size)]


def execute(
    specs: Sequence[RunSpec],
    robot: Robot,
    *,
    jobs: int = 1,
    scheduler: str | None = None,
    batch: int = DEFAULT_BATCH,
    plan: StudyPlan | None = None,
) -> Iterator[dict]:
    """Simulate ``specs`` on ``robot`` in batches of the engine, yielding each row once its
    batch finishes (batches in finishing order, rows in batch order).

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
    if not groups:
        return
    if scheduler is not None:
        yield from _execute_dask(groups, robot, plan, scheduler)
    elif jobs <= 1:
        for group in groups:
            yield from simulate_specs(group, robot, plan)
    else:
        context = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=min(jobs, len(groups)), mp_context=context) as pool:
            futures = [pool.submit(simulate_specs, group, robot, plan) for group in groups]
            try:
                for future in as_completed(futures):
                    yield from future.result()
            finally:
                for future in futures:
                    future.cancel()


def _execute_dask(groups: Sequence[list[RunSpec]], robot: Robot, plan: StudyPlan | None,
                  scheduler: str) -> Iterator[dict]:
    try:
        from distributed import Client
        from distributed import as_completed as dask_completed
    except ImportError:
        raise ParameterError(
            "--scheduler needs Dask distributed: pip install 'lcp-control[distributed]'"
        ) from None
    try:
        client = Client(scheduler, timeout=10, set_as_default=False)
    except (OSError, TimeoutError, ValueError) as exc:
        raise ParameterError(f"cannot reach the Dask scheduler {scheduler!r}: {exc}") from None
    with client:
        [shared] = client.scatter([robot], broadcast=True)
        futures = [client.submit(simulate_specs, group, shared, plan, pure=False)
                   for group in groups]
        try:
            for future in dask_completed(futures, loop=client.loop):
                yield from future.result()
        finally:
            client.cancel(futures)


# --- the output folder ----------------------------------------------------------------------------
def study_parameters(setup: Setup, plan: StudyPlan | None = None) -> dict:
    """What must match for runs to be reused: the setup without ``terms`` (sizes vary per run),
    and for a Monte-Carlo study the spreads and the seed of the draws (not their number: a
    larger N reuses the plants already run), as it reads back from JSON."""
    params = setup.to_dict()
    params.pop("terms")
    for name in sweeps.fields_of(plan.sweep if plan is not None else ()):
        params.pop(name)  # swept: every run's file name says its value
    if plan is not None and plan.variation is not None:
        params["monte_carlo"] = {"vary": plan.variation.to_dict(), "seed": plan.draw_seed}
    return json.loads(json.dumps(params))


def versions() -> dict[str, str]:
    """Versions that a run's numbers depend on, stored with the results."""
    return {
        "lcp_control": __version__,
        "pinocchio": pin.__version__,
        "numpy": np.__version__,
        "python": platform.python_version(),
    }


@dataclass
class StudyFolder:
    """An output folder of a study: lock, parameters, finished runs, results files."""

    path: Path

    def __post_init__(self) -> None:
        self.path = Path(self.path)

    @property
    def runs_dir(self) -> Path:
        return self.path / _RUNS

    @contextlib.contextmanager
    def locked(self) -> Iterator[StudyFolder]:
        """Hold the folder's lock (``.lock``, taken with :class:`filelock.FileLock`: ``flock``
        on POSIX, ``msvcrt.locking`` on Windows) for the ``with`` block.

        The operating system releases it when the process dies, so a killed study leaves no
        stale lock. On entry, temporary files left by a study killed mid-write are removed.

        Raises:
            StudyFolderError: When another study holds it, or ``path`` is not a folder.
        """
        if self.path.exists() and not self.path.is_dir():
            raise StudyFolderError(f"output folder {str(self.path)!r} exists and is not a folder")
        self.runs_dir.mkdir(parents=True, exist_ok=True)
        lock = FileLock(self.path / _LOCK)
        try:
            lock.acquire(timeout=0)
        except Timeout:
            raise StudyFolderError(
                f"another lcp-bench is writing to {str(self.path)!r} (its lock file .lock is "
                f"held); wait for it to finish or choose another --out"
            ) from None
        try:
            for folder in (self.path, self.runs_dir):
                for stale in folder.glob(TEMPORARY_GLOB):  # left by a killed study
                    stale.unlink()
            yield self
        finally:
            lock.release()

    def claim(self, setup: Setup, *, force: bool = False, plan: StudyPlan | None = None) -> None:
        """Make the folder hold runs of ``setup``'s parameters (and ``plan``'s draws).

        A folder with runs of other parameters is refused (the differences are listed) unless
        ``force``; ``force`` also drops every finished run, so all are simulated again.
        """
        params = study_parameters(setup, plan)
        previous = self._read(self.path / _STUDY)
        if previous is not None and not force and previous.get("parameters") != params:
            old = previous.get("parameters") or {}
            changed = [
                f"{k}: {old.get(k)!r} -> {params.get(k)!r}"
                for k in sorted(set(old) | set(params)) if old.get(k) != params.get(k)
            ]
            raise StudyFolderError(
                f"output folder {str(self.path)!r} holds results of different parameters "
                f"({'; '.join(changed) or 'unreadable study.json'}); use --force to replace "
                f"them or choose another --out"
            )
        if force:
            for old_run in self.runs_dir.glob("*.json"):
                old_run.unlink()
        elif previous is None and any(self.runs_dir.glob("*.json")):
            raise StudyFolderError(
                f"output folder {str(self.path)!r} has runs but no study.json saying which "
                f"parameters made them; use --force to replace them or choose another --out"
            )
        write_json(self.path / _STUDY, {"parameters": params, "versions": versions()})

    def finished(self) -> dict[str, dict]:
        """Rows of the runs already in ``runs/``, by key."""
        rows = {}
        for path in sorted(self.runs_dir.glob("*.json")):
            row = self._read(path)
            if row is not None and row.get("key") == path.stem:
                rows[path.stem] = row
        return rows

    def save_run(self, row: dict) -> Path:
        """Write a finished run's row to ``runs/<key>.json`` (atomically); return the path."""
        return write_json(self.runs_dir / f"{row['key']}.json", row)

    @staticmethod
    def _read(path: Path) -> dict | None:
        try:
            return json.loads(path.read_text())
        except (OSError, ValueError):
            return None


# --- the study ------------------------------------------------------------------------------------
@dataclass
class StudyResult:
    """The filled table of a study: one row per (size, scenario), sizes ascending."""

    plan: StudyPlan
    rows: list[dict]
    #: Runs simulated now / found finished in the folder.
    simulated: int = 0
    reused: int = 0
    wall_s: float = 0.0

    @property
    def best(self) -> dict | None:
        """Row of lowest C_f among the rows marked best (or among all rows)."""
        candidates = [r for r in self.rows if r.get("best")] or self.rows
        finite = [r for r in candidates if math.isfinite(r["C_f"])]
        return min(finite, key=lambda r: r["C_f"]) if finite else None

    def to_json(self, command: Sequence[str] | None = None) -> dict:
        """Everything needed to reproduce the study: parameters, versions and the rows."""
        return {
            "tool": "lcp-bench",
            "command": list(command) if command is not None else None,
            "versions": versions(),
            "setup": self.plan.setup.to_dict(),
            "sizes": list(self.plan.sizes),
            "scenarios": list(self.plan.scenarios),
            "sweep": {name: list(values) for name, values in self.plan.sweep},
            "basis": self.plan.setup.basis,
            "cost_definition": metrics.COST_DEFINITION,
            "notes": (
                "One row per (terms, scenario); 'setup' is the base Setup, each row replaces "
                "its 'terms'. Rows with shared=true come from one run of a scenario that uses "
                "no basis, repeated on every size. best=true marks the size of lowest C_f of "
                "each scenario that uses the basis. In rows, only wall_s and sim_s_per_wall_s "
                "vary between repeated studies."
            ),
            "best": self.best,
            **({"monte_carlo": self.monte_carlo} if self.plan.variation is not None else {}),
            "runs_simulated": self.simulated,
            "runs_reused": self.reused,
            "study_wall_s": self.wall_s,
            "rows": self.rows,
        }

    @property
    def monte_carlo(self) -> dict | None:
        """A Monte-Carlo study's spreads, seed, number of plants and statistics per scenario
        (:func:`lcp_control.montecarlo.statistics`); None for other studies."""
        plan = self.plan
        if plan.variation is None:
            return None
        return {"runs": plan.draws, "seed": plan.draw_seed, "vary": plan.variation.to_dict(),
                "statistics": montecarlo.statistics(self.rows, plan.scenarios)}

    def to_csv(self) -> str:
        """The rows as CSV text, columns :data:`CSV_COLUMNS` (lists joined with spaces); a
        Monte-Carlo study adds ``index`` and one column per drawn parameter."""
        columns = list(CSV_COLUMNS)
        columns[columns.index("controller") + 1:columns.index("controller") + 1] = \
            sweeps.fields_of(self.plan.sweep)
        if self.plan.variation is not None:
            columns += ["index", *(s.name for s in self.plan.variation.spreads)]
        return _csv([{**row, **row.get("draws", {})} for row in self.rows], columns)

    def statistics_csv(self) -> str:
        """A Monte-Carlo study's statistics per scenario as CSV text."""
        stats = (self.monte_carlo or {}).get("statistics", [])
        return _csv(stats, ["scenario", *montecarlo.STATISTICS])


def _csv(rows: Sequence[dict], columns: Sequence[str]) -> str:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(columns), extrasaction="ignore",
                            lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: " ".join(map(str, v)) if isinstance(v, list) else v
                         for k, v in row.items()})
    return buffer.getvalue()


def table_rows(plan: StudyPlan, runs: dict[str, dict]) -> list[dict]:
    """Spread the finished runs over the study's table and mark each scenario's best size; a
    Monte-Carlo study has one row per run, scenario by scenario, plants in order."""
    if plan.variation is not None:
        order = {scenario: k for k, scenario in enumerate(plan.scenarios)}
        specs = sorted(plan.runs, key=lambda r: (r.point, order[r.scenario], r.draw))
        return [{**runs[spec.key], **dict(spec.point), "shared": False, "best": False}
                for spec in specs]
    rows = []
    for point in plan.points:
        mine_rows = []
        for scenario, size in plan.cells:
            spec = plan.spec(scenario, size, None, point)
            row = {**runs[spec.key], **point}
            row["terms"] = size
            row["shared"] = spec.terms is None
            row["best"] = False
            mine_rows.append(row)
        for scenario in plan.scenarios:
            if not plan.uses_basis[scenario]:
                continue
            mine = [r for r in mine_rows if r["scenario"] == scenario and not r.get("diverged")
                    and math.isfinite(r["C_f"])]
            if mine:
                min(mine, key=lambda r: r["C_f"])["best"] = True
        rows += mine_rows
    return rows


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
) -> StudyResult:
    """Run the plan's missing runs into ``out`` and write its results files.

    Args:
        plan: From :func:`plan_study`, :func:`plan_runs` or :func:`plan_monte_carlo`.
        out: Output folder (created).
        jobs, scheduler, batch: Where the runs go and how many per engine call (see
            :func:`execute`); results do not depend on them.
        force: Redo every run, and replace runs of other parameters.
        progress: Called as ``progress(done, total, row)`` once before the first run (``row``
            None, ``done`` the runs found finished) and then after each run, once its file is
            in ``runs/`` (so a callback sees ``done`` whole run files there, the lock held).
        command: The command line, stored in ``results.json``.
    """
    if jobs < 1:
        raise ParameterError(f"jobs={jobs}: expected at least 1 process")
    folder = StudyFolder(Path(out))
    start = time.perf_counter()
    with folder.locked():
        folder.claim(plan.setup, force=force, plan=plan)
        finished = folder.finished()
        wanted = plan.runs
        missing = [spec for spec in wanted if spec.key not in finished]
        runs = {spec.key: finished[spec.key] for spec in wanted if spec.key in finished}
        done = len(runs)
        if progress:
            progress(done, len(wanted), None)
        for row in execute(missing, plan.robot, jobs=jobs, scheduler=scheduler, batch=batch,
                           plan=plan):
            folder.save_run(row)
            runs[row["key"]] = row
            done += 1
            if progress:
                progress(done, len(wanted), row)
        result = StudyResult(plan, table_rows(plan, runs), simulated=len(missing),
                             reused=len(wanted) - len(missing))
        result.wall_s = time.perf_counter() - start
        write_results(result, folder.path, command=command)
    return result


def write_results(result: StudyResult, out: Path, command: Sequence[str] | None = None) -> None:
    """``results.csv``, ``results.json`` and ``results.png`` (C_f and wall time vs terms; for a
    Monte-Carlo study the ECDF and box plot of C_f, and ``statistics.csv``; for a sweep the maps
    of :mod:`lcp_control.maps`)."""
    write_atomic(out / "results.csv", result.to_csv())
    write_json(out / "results.json", result.to_json(command))
    if result.plan.variation is not None:
        write_atomic(out / "statistics.csv", result.statistics_csv())
        figure = montecarlo.plot(result.rows, result.plan.scenarios,
                                 title=f"{result.plan.draws} drawn plants: "
                                 + " ".join(f"{k}={v}" for k, v in
                                            result.plan.variation.to_dict().items()))
    elif result.plan.sweep:
        from . import maps

        plot = maps.plot_map if len(result.plan.sweep) >= 2 else maps.plot_lines
        figure = plot(result.rows, result.plan.scenarios, result.plan.sweep,
                      title=f"{result.plan.setup.duration:g} s runs")
    else:
        figure = plot_study(result)
    write_figure(out / "results.png", figure, dpi=120)


def simulate_row(plan: StudyPlan, row: dict) -> SimulationResult:
    """Simulate again the run behind a table row, for its arrays (files keep only metrics).

    Runs are deterministic, so this is the same run as the row's, sample for sample.
    """
    point = {name: row[name] for name in sweeps.fields_of(plan.sweep)}
    spec = plan.spec(row["scenario"], row["terms"], row.get("index"), point)
    loop, _, _ = _loop(spec, plan.robot, plan, {})
    [result] = simulate_batch([loop], spec.setup.duration, spec.setup.dt)
    return result


def write_best_html(result: StudyResult, path: str | Path) -> Path | None:
    """A meshcat page (:func:`lcp_control.viewer.write_html`) of the study's best run; None
    when no run has a finite C_f."""
    best = result.best
    if best is None:
        return None
    from .viewer import write_html  # meshcat and trimesh load only when a page is asked for

    return write_html(result.plan.robot, simulate_row(result.plan, best), path,
                      title=f"{best['name']}: C_f = {best['C_f']:.4f} mm")


def plot_study(result: StudyResult):
    """C_f [mm] and wall time [s] against the number of terms, one line per scenario."""
    # Imported here, not at the top: workers that only simulate need no matplotlib. The
    # plotting module selects the non-interactive backend.
    from .plotting import plt

    fig, (ax_cost, ax_wall) = plt.subplots(1, 2, figsize=(10, 4), layout="constrained")
    for scenario in result.plan.scenarios:
        rows = [r for r in result.rows if r["scenario"] == scenario]
        terms = [r["terms"] for r in rows]
        style = "-o" if result.plan.uses_basis[scenario] else "--x"
        label = scenario + ("" if result.plan.uses_basis[scenario] else " (no basis)")
        ax_cost.plot(terms, [r["C_f"] for r in rows], style, label=label)
        ax_wall.plot(terms, [r["wall_s"] for r in rows], style, label=label)
        best = [r for r in rows if r["best"]]
        if best:
            ax_cost.plot(best[0]["terms"], best[0]["C_f"], "k*", ms=12)
    basis = result.plan.setup.basis
    ax_cost.set(xlabel=f"terms m ({basis})", ylabel="$C_f$ [mm]", title="Tracking cost (★ best)")
    ax_wall.set(xlabel=f"terms m ({basis})", ylabel="wall time [s]",
                title=f"Wall time of a {result.plan.setup.duration:g} s run")
    for ax in (ax_cost, ax_wall):
        ax.grid(alpha=0.3)
        ax.set_xticks(list(result.plan.sizes))
        ax.legend(loc="best")
    return fig
