"""Simulating a scorecard's runs: in batches of the engine, here, in a process pool or on Dask.

A run whose law raises (while it is built or while it runs) gives a row with ``status``
``"could not run"`` and the error's message; the other runs of its batch are simulated again
one by one, so one failing law stops nothing else. A run that diverges is a finished run
(``status`` ``"ok"``, ``diverged`` its message): the criterion counts it as failed.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Iterator, Sequence

from lcp_control.control.registry import resolve_law
from lcp_control.core.exceptions import ParameterError
from lcp_control.experiment.run import Run, record
from lcp_control.experiment.stages import (
    build_plant,
    build_run,
    build_sensing,
    true_disturbance_bound,
)
from lcp_control.model.robot import Robot
from lcp_control.scorecard.plan import ScoreRun
from lcp_control.sim.engine import simulate_loops
from lcp_control.study.montecarlo import varied_loop
from lcp_control.study.workers import run_parts

#: Runs per engine call.
BATCH = 32
#: The row keys kept from a run's record (:func:`lcp_control.experiment.run.record`); each names
#: its unit.
KEPT = ("controller", "scenario", "feedback", "C_f_mm", "final_error_mm", "iae_ms",
        "max_abs_voltage_V", "max_abs_voltage_command_V", "rms_voltage_V",
        "voltage_variation_V_per_s", "saturation_fraction", "diverged", "wall_s",
        "controller_parameters")


def _row(run: ScoreRun, key: str, **values: object) -> dict:
    return {"key": key, "law_name": run.experiment.law.name,
            "parameters": dict(run.experiment.law.parameters), "plant": run.plant, **values}


def law_identity(run: ScoreRun) -> str:
    """What the run's controller is built from: the law, its nominal model, the arm, path and
    start, and the context its factory asks for (:data:`lcp_control.control.registry.CONTEXT`).
    Runs of one identity share one controller, so the runs of a Python law advance in
    lock-step, one call for all; each run keeps its own state."""
    experiment = run.experiment
    data = experiment.to_data()
    context = resolve_law(experiment.law.name).context
    parts = {k: data[k] for k in ("law", "robot", "path", "start")}
    if "duration" in context or "disturbance_norm" in context:
        parts["sim"] = data["sim"]
    if "true_plant" in context or "disturbance_norm" in context:
        parts["plant"] = data["plant"]
    return json.dumps(parts, sort_keys=True, default=str)


def _prepare(run: ScoreRun, robot: Robot, built: dict[str, Run]):
    """(the run built, its closed loop): the controller of an identical law reused from
    ``built``, the plant, sensing and sampling the run's own."""
    identity = law_identity(run)
    if identity not in built:
        built[identity] = build_run(run.experiment, robot=robot, check_path=run.plant is None)
        mine = built[identity]
    else:
        first = built[identity]
        experiment = run.experiment
        plant = build_plant(experiment, first.robot)
        sensing, sampling = build_sensing(experiment)
        mine = dataclasses.replace(first, experiment=experiment, plant=plant, sensing=sensing,
                                   sampling=sampling, settled=None,
                                   disturbance_norm=true_disturbance_bound(experiment, plant))
    if run.variation is None:
        return mine, mine.loop()
    return mine, varied_loop(mine, run.variation, run.seed, run.plant)[0]


def simulate_runs(runs: Sequence[tuple[str, ScoreRun]], robot: Robot) -> list[dict]:
    """Simulate ``runs`` (key, run) on ``robot``; one row each, in order (module docstring)."""
    rows: dict[str, dict] = {}
    ready, built = [], {}
    for key, run in runs:
        try:
            ready.append((key, run, *_prepare(run, robot, built)))
        except Exception as error:  # noqa: BLE001  (a law that raises: could not run)
            rows[key] = _row(run, key, status="could not run", error=_message(error))
    groups: dict[tuple, list] = {}
    for item in ready:
        sim = item[1].experiment.sim
        groups.setdefault((sim.duration, sim.dt, sim.record_every), []).append(item)
    for (duration, dt, every), members in groups.items():
        try:
            results = simulate_loops([m[3] for m in members], duration, dt, record_every=every)
        except Exception:  # noqa: BLE001  (one law raised: each run alone)
            results = []
            for member in members:
                try:
                    [result] = simulate_loops([member[3]], duration, dt, record_every=every)
                except Exception as error:  # noqa: BLE001
                    result = error
                results.append(result)
        for (key, run, built, _), result in zip(members, results, strict=True):
            if isinstance(result, Exception):
                rows[key] = _row(run, key, status="could not run", error=_message(result))
                continue
            summary = record(built, result)
            rows[key] = _row(run, key, status="ok",
                             **{name: summary.get(name) for name in KEPT})
    return [rows[key] for key, _ in runs]


def _message(error: BaseException) -> str:
    text = str(error).splitlines()[0] if str(error) else ""
    return f"{type(error).__name__}: {text}"


def execute(groups: Sequence[Sequence[tuple[str, ScoreRun]]], robot: Robot, *,
            jobs: int = 1, scheduler: str | None = None, batch: int = BATCH
            ) -> Iterator[dict]:
    """Simulate the ``groups`` of (key, run) (a law on one axis, say: runs that share a
    controller and a step), each in batches of at most ``batch`` runs
    (:func:`simulate_runs`), yielding rows as batches finish: here (``jobs`` = 1), in a
    ``spawn`` pool of ``jobs`` processes, or on the Dask scheduler at ``scheduler``
    (``tcp://host:8786``). Where they run changes no number of a row but ``wall_s``."""
    if isinstance(batch, bool) or not isinstance(batch, int) or batch < 1:
        raise ParameterError(f"--batch {batch!r}: expected a whole number of runs ≥ 1")
    parts = [list(group[k:k + batch]) for group in groups for k in range(0, len(group), batch)]
    parts = [part for part in parts if part]
    yield from run_parts(simulate_runs, parts, robot, jobs=jobs, scheduler=scheduler)
