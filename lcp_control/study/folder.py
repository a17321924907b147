"""The output folder of a study: its lock, the parameters of its runs, its finished runs.

Layout and guarantees: see :mod:`lcp_control.study`.
"""

from __future__ import annotations

import contextlib
import json
import platform
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin
from filelock import FileLock, Timeout

from lcp_control import __version__
from lcp_control.core.exceptions import StudyFolderError
from lcp_control.core.files import TEMPORARY_GLOB, write_atomic, write_json
from lcp_control.core.typed import flatten
from lcp_control.experiment.definition import Experiment
from lcp_control.experiment.scenarios import scenario_law
from lcp_control.paths import parse_path, path_kind
from lcp_control.study import sweeps
from lcp_control.study.plan import StudyPlan

_LOCK, _STUDY, _RUNS, _FAILURES = ".lock", "study.json", "runs", "failures.log"


def study_parameters(experiment: Experiment, plan: StudyPlan | None = None) -> dict:
    """What must match for runs to be reused: the experiment's fields by dotted name, without
    its law and nominal model (the scenarios vary per run) and ``law.parameters`` (each run's
    file name says those its law receives: :attr:`PlannedRun.key`), without the swept fields,
    for a CSV or function path its description with the content's SHA-256, and for a
    Monte-Carlo study the spreads and the seed of the draws (not their number: a larger N
    reuses the plants already run), as it reads back from JSON. A registered law's module
    SHA-256 is in each of its run files instead (:func:`reusable`): a law whose code changed
    redoes its own runs and reuses every other."""
    params = flatten(experiment.to_data())
    params = {k: v for k, v in params.items()
              if not k.startswith("law.parameters") and k not in ("law.name", "law.nominal.model")}
    if experiment.start.current == "zero":
        params.pop("start.settle", None)  # a hold start's alone
    for name in sweeps.fields_of(plan.sweep if plan is not None else ()):
        params.pop(name, None)  # swept: every run's file name says its value
    if path_kind(experiment.path.shape) in ("csv", "function"):
        # the text names a file or a module: its content must match too
        params["path_content"] = parse_path(experiment.path.shape).describe()
    if plan is not None and plan.variation is not None:
        params["monte_carlo"] = {"vary": plan.variation.to_dict(), "seed": plan.draw_seed}
    return json.loads(json.dumps(params))


def reusable(row: dict, scenario: str) -> bool:
    """Whether a finished run's row may stand for a run of ``scenario`` now: always for a
    built-in law; for a registered law, when the SHA-256 of its module's source is the one its
    row was simulated with (a law whose code changed is a different law)."""
    law = scenario_law(scenario)
    if law.built_in:
        return True
    stored = (row.get("controller_parameters") or {}).get("law") or {}
    return stored.get("source_sha256") == law.describe({})["source_sha256"]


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
        try:
            self.runs_dir.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise StudyFolderError(f"output folder {str(self.path)!r} cannot be created: "
                                   f"{exc.strerror or exc}") from None
        lock = FileLock(self.path / _LOCK)
        try:
            lock.acquire(timeout=0)
        except Timeout:  # a subclass of OSError: first
            raise StudyFolderError(
                f"another lcp-bench is writing to {str(self.path)!r} (its lock file .lock is "
                f"held); wait for it to finish or choose another --out"
            ) from None
        except OSError as exc:
            raise StudyFolderError(f"output folder {str(self.path)!r} cannot be written: "
                                   f"{exc.strerror or exc}") from None
        try:
            for folder in (self.path, self.runs_dir):
                for stale in folder.glob(TEMPORARY_GLOB):  # left by a killed study
                    stale.unlink()
            yield self
        finally:
            lock.release()

    def claim(self, experiment: Experiment, *, force: bool = False,
              plan: StudyPlan | None = None) -> None:
        """Make the folder hold runs of ``experiment``'s parameters (and ``plan``'s draws).

        A folder with runs of other parameters is refused (the differences are listed) unless
        ``force``; ``force`` also drops every finished run, so all are simulated again.
        """
        params = study_parameters(experiment, plan)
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

    def write_failures(self, failures) -> Path:
        """Write every failed run's key, law and traceback (each a
        :class:`~lcp_control.study.execution.RunFailure`) to ``failures.log``; return its
        path."""
        text = "".join(f"=== run {f.key!r}, law {f.law!r}: {f.error}\n{f.traceback}\n"
                       for f in failures)
        return write_atomic(self.path / _FAILURES, text)

    def clear_failures(self) -> None:
        """Remove the ``failures.log`` of an earlier study (this one had none)."""
        (self.path / _FAILURES).unlink(missing_ok=True)

    def save_run(self, row: dict) -> Path:
        """Write a finished run's row to ``runs/<key>.json`` (atomically); return the path."""
        return write_json(self.runs_dir / f"{row['key']}.json", row)

    @staticmethod
    def _read(path: Path) -> dict | None:
        try:
            return json.loads(path.read_text())
        except (OSError, ValueError):
            return None

