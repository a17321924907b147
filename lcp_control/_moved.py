"""The module paths of the flat layout of lcp-control 0.1, kept working for one release.

``import lcp_control.trajectories`` (or ``from lcp_control.scenarios import Setup``) still works:
it warns (DeprecationWarning) with the new path and gives the new module itself, so the old
and the new path hold the same objects. The table is the one list of what moved
(``CHANGELOG.md`` prints it).
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import sys
import types

from lcp_control.core.deprecation import warn_moved

#: Old module path → new module path.
MOVED: dict[str, str] = {
    "lcp_control.arms": "lcp_control.experiment.arms",
    "lcp_control.baselines": "lcp_control.control.baselines",
    "lcp_control.bases": "lcp_control.control.bases",
    "lcp_control.bases.basis": "lcp_control.control.bases.basis",
    "lcp_control.bases.chebyshev": "lcp_control.control.bases.chebyshev",
    "lcp_control.bases.fourier": "lcp_control.control.bases.fourier",
    "lcp_control.bases.legendre": "lcp_control.control.bases.legendre",
    "lcp_control.bases.recurrence": "lcp_control.control.bases.recurrence",
    "lcp_control.bench": "lcp_control.cli.bench",
    "lcp_control.changes_text": "lcp_control.core.changes_text",
    "lcp_control.controllers": "lcp_control.control",
    "lcp_control.controllers.builtin": "lcp_control.control.builtin",
    "lcp_control.controllers.controller": "lcp_control.control.law",
    "lcp_control.controllers.conventional": "lcp_control.control.conventional",
    "lcp_control.controllers.legendre": "lcp_control.control.legendre",
    "lcp_control.controllers.nominal": "lcp_control.control.nominal",
    "lcp_control.controllers.python_law": "lcp_control.control.python_law",
    "lcp_control.controllers.task_space": "lcp_control.control.task_space",
    "lcp_control.disturbances": "lcp_control.model.disturbances",
    "lcp_control.drive": "lcp_control.model.drive",
    "lcp_control.engine": "lcp_control.sim.engine",
    "lcp_control.exceptions": "lcp_control.core.exceptions",
    "lcp_control.feasibility": "lcp_control.paths.feasibility",
    "lcp_control.files": "lcp_control.core.files",
    "lcp_control.import_paths": "lcp_control.core.imports",
    "lcp_control.law_registry": "lcp_control.control.registry",
    "lcp_control.linalg": "lcp_control.core.linalg",
    "lcp_control.loading": "lcp_control.model.loading",
    "lcp_control.maps": "lcp_control.study.maps",
    "lcp_control.metrics": "lcp_control.sim.metrics",
    "lcp_control.model_spec": "lcp_control.model.model_spec",
    "lcp_control.montecarlo": "lcp_control.study.montecarlo",
    "lcp_control.motors": "lcp_control.model.motors",
    "lcp_control.placement": "lcp_control.paths.placement",
    "lcp_control.plant": "lcp_control.model.plant",
    "lcp_control.plotting": "lcp_control.present.plots",
    "lcp_control.report": "lcp_control.study.report",
    "lcp_control.result": "lcp_control.sim.result",
    "lcp_control.result_file": "lcp_control.sim.result_file",
    "lcp_control.robot": "lcp_control.model.robot",
    "lcp_control.run": "lcp_control.experiment.run",
    "lcp_control.scenario_grid": "lcp_control.control.scenario",
    "lcp_control.scenarios": "lcp_control.experiment.scenarios",
    "lcp_control.scorecard.cli": "lcp_control.cli.score",
    "lcp_control.sensing": "lcp_control.sim.sensing",
    "lcp_control.simulator": "lcp_control.sim.simulator",
    "lcp_control.stages": "lcp_control.experiment.stages",
    "lcp_control.study.run": "lcp_control.study.driver",
    "lcp_control.sweeps": "lcp_control.study.sweeps",
    "lcp_control.text_numbers": "lcp_control.core.numbers",
    "lcp_control.time_grid": "lcp_control.core.time_grid",
    "lcp_control.toml_text": "lcp_control.core.toml_text",
    "lcp_control.trajectories": "lcp_control.paths.curves",
    "lcp_control.typed": "lcp_control.core.typed",
    "lcp_control.units": "lcp_control.core.units",
    "lcp_control.urdf": "lcp_control.model.urdf",
    "lcp_control.urdf.limits": "lcp_control.model.urdf.limits",
    "lcp_control.urdf.messages": "lcp_control.model.urdf.messages",
    "lcp_control.urdf.parse": "lcp_control.model.urdf.parse",
    "lcp_control.urdf.passes": "lcp_control.model.urdf.passes",
    "lcp_control.urdf.paths": "lcp_control.model.urdf.locations",
    "lcp_control.urdf.physics": "lcp_control.model.urdf.physics",
    "lcp_control.urdf.schema": "lcp_control.model.urdf.schema",
    "lcp_control.urdf.tree": "lcp_control.model.urdf.tree",
    "lcp_control.validation": "lcp_control.model.validation",
    "lcp_control.variations": "lcp_control.model.variations",
    "lcp_control.viewer": "lcp_control.present.viewer",
}


class _Alias(importlib.abc.Loader):
    """Loads an old path as the new module (the same module object)."""

    def __init__(self, new: str) -> None:
        self.new = new
        self._spec: importlib.machinery.ModuleSpec | None = None

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> types.ModuleType:
        module = importlib.import_module(self.new)
        self._spec = module.__spec__
        return module

    def exec_module(self, module: types.ModuleType) -> None:
        module.__spec__ = self._spec  # the import system set the old path's spec: undo it


class _Finder(importlib.abc.MetaPathFinder):
    """Finds the old paths of :data:`MOVED`, warning once per import."""

    def find_spec(self, fullname: str, path: object = None,
                  target: object = None) -> importlib.machinery.ModuleSpec | None:
        new = MOVED.get(fullname)
        if new is None:
            return None
        warn_moved(fullname, new, stacklevel=3)  # the importer's line (import frames skipped)
        return importlib.machinery.ModuleSpec(fullname, _Alias(new))


def install() -> None:
    """Put the finder on ``sys.meta_path`` (once)."""
    if not any(isinstance(finder, _Finder) for finder in sys.meta_path):
        sys.meta_path.insert(0, _Finder())  # before a stale folder of an old checkout
