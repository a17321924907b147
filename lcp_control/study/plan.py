"""What a study runs: its runs (:class:`PlannedRun`) and the table they fill (:class:`StudyPlan`).

Planning checks every choice (scenario, size, sweep value, ``dt`` against the motors) by building
each run once without simulating it, so a bad argument fails in a second, before any run.
"""

from __future__ import annotations

import dataclasses
import numbers
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

from lcp_control.control.registry import check_law_parameters
from lcp_control.core.deprecation import renamed_attributes
from lcp_control.core.exceptions import ParameterError
from lcp_control.core.files import file_stem
from lcp_control.experiment.definition import Experiment
from lcp_control.experiment.scenarios import (
    SCENARIOS,
    build_run,
    check_scenario,
    for_law,
    scenario_law,
)
from lcp_control.model.loading import load_robot
from lcp_control.model.motors import MotorSet
from lcp_control.model.plant import ElectricPlant
from lcp_control.model.robot import Robot
from lcp_control.model.variations import VariationSpec
from lcp_control.paths import CURVES, path_kind
from lcp_control.sim.engine import check_step
from lcp_control.study import sweeps

#: The fields of the path that only a circle or figure-eight uses.
CURVE_FIELDS = ("path.center", "path.radius", "path.period", "path.ramp")
#: The basis size of a study that names none (the Legendre law's default, m = 11).
DEFAULT_TERMS = 11


@dataclass(frozen=True)
class PlannedRun:
    """One simulation of the study: an experiment (its scenario and basis size set).

    ``terms`` is None for a scenario whose controller uses no basis; that run is shared by
    every size of the study. ``experiment.law.parameters`` holds only the entries the
    scenario's law accepts (:func:`lcp_control.experiment.stages.for_law`).
    """

    experiment: Experiment
    scenario: str
    terms: int | None
    #: Index of the true plant drawn for a Monte-Carlo run (None: the nominal plant).
    draw: int | None = None
    #: The values of the swept fields in this run (already in ``experiment``).
    point: tuple[tuple[str, float | int], ...] = ()

    @property
    def key(self) -> str:
        """File name stem in ``runs/``: ``nominal-legendre-11``, ``conventional``, with
        ``[name=value-...]`` for the parameters its law receives (but the swept ones and the
        basis size),
        ``-draw00042`` for the 43rd plant of a Monte-Carlo study, and ``@field=value-...`` for
        a point of a sweep; percent-encoded where a character is no file name's
        (:func:`lcp_control.core.files.file_stem`: ``mylaws%3Apd`` for ``mylaws:pd``).

        So a run is found again exactly when its law's parameters are the same: changing one
        of them redoes that law's runs and reuses every other."""
        parameters = self.experiment.law.parameters
        stem = self.scenario if self.terms is None else (
            f"{self.scenario}-{parameters.get('basis', 'legendre')}-{self.terms}")
        swept = dict(self.point)
        named = {sweeps.law_parameter(k) for k in swept}
        fixed = {k: v for k, v in parameters.items() if k not in named and k != "terms"}
        if fixed:
            stem = f"{stem}[{sweeps.label(fixed)}]"
        if self.draw is not None:
            stem = f"{stem}-draw{self.draw:05d}"
        return file_stem(f"{stem}@{sweeps.label(swept)}" if self.point else stem)


@dataclass(frozen=True)
class StudyPlan:
    """The runs of a study and how they fill its table: one row per (size, scenario) cell."""

    experiment: Experiment
    #: (scenario, terms) of every table row, sizes ascending, scenarios in the order given.
    cells: tuple[tuple[str, int], ...]
    #: scenario → whether its controller uses the basis.
    uses_basis: dict[str, bool]
    #: The loaded robot, shipped with every run (loading a URDF costs more than a short run).
    robot: Robot = field(repr=False, compare=False)
    #: Monte-Carlo: the spreads of the true plant, how many plants, and the seed of the draws
    #: (:mod:`lcp_control.model.variations`); None for a study on the nominal plant.
    variation: VariationSpec | None = None
    draws: int = 0
    draw_seed: int = 0
    #: Swept fields and their values (:mod:`lcp_control.study.sweeps`); every cell runs at every
    #: point of their grid.
    sweep: sweeps.Sweep = ()
    #: The experiments of :meth:`spec`, one per (scenario, terms, point).
    _experiments: dict = field(default_factory=dict, init=False, repr=False, compare=False)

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
             point: dict | None = None) -> PlannedRun:
        point = point or {}
        law = scenario_law(scenario)  # the same run at every value of a parameter it ignores
        point = {k: v for k, v in point.items() if sweeps.law_parameter(k) is None
                 or law.accepts(sweeps.law_parameter(k))}
        terms = size if self.uses_basis[scenario] else None
        varied = draw is not None and self.variation is not None and self.variation.fields
        memo = (scenario, terms, sweeps.label(point), draw if varied else None)
        if memo not in self._experiments:
            experiment = sweeps.apply(self.experiment, point)
            if varied:  # the drawn fields of the experiment (variations.draw_fields)
                experiment = self.variation.vary_experiment(experiment, self.draw_seed,
                                                            draw)[0]
            self._experiments[memo] = run_experiment(experiment, scenario, terms)
        return PlannedRun(self._experiments[memo], scenario, terms, draw, tuple(point.items()))

    @property
    def runs(self) -> list[PlannedRun]:
        """Distinct runs, point by point of the sweep: shared (basis-free) ones first, as they
        tend to be the longest; in a Monte-Carlo study every cell on every drawn plant, plant
        by plant. A run is the same at every value of a swept parameter its law does not
        take, so it appears once."""
        runs: dict[str, PlannedRun] = {}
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


def run_experiment(experiment: Experiment, scenario: str, terms: int | None) -> Experiment:
    """``experiment`` with the law and nominal model of ``scenario`` and, for a law of a
    basis, ``terms`` functions; its parameters narrowed to those the law takes."""
    experiment = experiment.with_scenario(scenario)
    if terms is not None:
        experiment = experiment.replace({"law.terms": int(terms)})
    return for_law(experiment, scenario_law(scenario))


def plan_study(
    experiment: Experiment, sizes: Sequence[int], scenarios: Sequence[str], *,
    robot: Robot | None = None,
    sweep: sweeps.Sweep = (),
) -> StudyPlan:
    """The full table of a study, every size × every scenario (see :func:`plan_runs`), at
    every point of ``sweep``."""
    if not scenarios:
        raise ParameterError(f"no scenarios given; available scenarios: {list(SCENARIOS)}")
    if not sizes:
        raise ParameterError("no basis sizes given")
    return plan_runs(experiment, [(s, m) for m in sizes for s in scenarios], robot=robot,
                     sweep=sweep)


def plan_runs(
    experiment: Experiment, cells: Iterable[tuple[str, int]], *, robot: Robot | None = None,
    sweep: sweeps.Sweep = (),
) -> StudyPlan:
    """Check every choice of a study of the given (scenario, terms) rows before anything runs;
    return its plan (e.g. ``plan_runs(Experiment(), scenarios.paper_study())``, the paper's
    runs). The experiment's own law and nominal model are replaced by each cell's scenario.

    ``robot`` is the robot ``experiment`` names, if already loaded (else it is loaded here).
    Repeated cells count once; rows are ordered by size, then by the scenarios' first
    appearance.

    Checks ``dt``/``duration`` against the motors and builds every run once (robot, initial
    IK, basis, controller) without simulating it, so a bad argument fails in a second with
    an :class:`~lcp_control.core.exceptions.LcpError`, not after minutes of runs. Every entry of
    ``law.parameters`` and every swept ``law.KEY`` must be accepted by a law of the
    study (:func:`lcp_control.control.registry.check_law_parameters`).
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
    laws = [scenario_law(scenario) for scenario in order]
    given = {k: v for k, v in experiment.law.parameters.items() if k != "terms"}
    check_law_parameters(given, laws)
    check_law_parameters(sweeps.law_parameters(dict.fromkeys(sweeps.fields_of(sweep))), laws,
                         where="--sweep law.NAME")
    spec = experiment.robot
    robot = robot or load_robot(spec.source, spec.tip, axes=spec.axes)
    check_step(ElectricPlant(robot, MotorSet.for_robot(robot, overrides=experiment.plant.motors)),
               experiment.sim.dt, experiment.sim.duration)
    uses_basis: dict[str, bool] = {}
    for scenario, size in pairs:  # the first build checks the path, shared by every run
        if scenario not in uses_basis:
            takes = scenario_law(scenario).accepts("terms")
            run = build_run(run_experiment(experiment, scenario, size if takes else None),
                            robot=robot, check_path=not uses_basis)
            uses_basis[scenario] = "terms" in run.controller.describe()
    cells = tuple(sorted(pairs, key=lambda cell: (cell[1], order[cell[0]])))
    plan = StudyPlan(experiment, cells, uses_basis, robot, sweep=tuple(sweep))
    for spec in {plan.spec(s, m).key: plan.spec(s, m) for s, m in cells}.values():
        build_run(spec.experiment, robot=robot, check_path=False)  # sizes vs basis
    curve = path_kind(experiment.path.shape) in CURVES
    unused = [name for name in sweeps.fields_of(sweep) if name in CURVE_FIELDS and not curve]
    if unused:
        raise ParameterError(f"--sweep {unused[0]}: a {path_kind(experiment.path.shape)} path "
                             f"does not use it (a circle's or figure-eight's field)")
    # every swept value, on each scenario once; the path again where a swept field moves it
    moves_path = sweeps.moves_path(sweep)
    for point in plan.points if sweep else ():
        for k, scenario in enumerate(plan.scenarios):
            spec = plan.spec(scenario, cells[0][1], None, point)
            build_run(spec.experiment, robot=robot, check_path=moves_path and k == 0)
    labels = [sweeps.label(point) for point in plan.points]
    if len(set(labels)) != len(labels):
        twice = sorted({k for k in labels if labels.count(k) > 1})
        raise ParameterError(f"sweep values too close to tell apart in file names: {twice[:3]}")
    return plan


def plan_monte_carlo(
    experiment: Experiment,
    scenarios: Sequence[str],
    runs: int,
    variation: VariationSpec,
    *,
    seed: int = 0,
    robot: Robot | None = None,
) -> StudyPlan:
    """A Monte-Carlo study: every scenario (basis size ``law.terms``, default 11) on ``runs``
    true plants
    drawn by ``variation`` from ``seed`` (:mod:`lcp_control.study.montecarlo`), one row per run.

    Raises:
        ParameterError: for ``runs`` < 1, naming it, or a bad scenario (see :func:`plan_runs`).
    """
    if isinstance(runs, bool) or not isinstance(runs, numbers.Integral) or runs < 1:
        raise ParameterError(f"--monte-carlo {runs!r}: expected a whole number of runs N ≥ 1")
    if not scenarios:
        raise ParameterError(f"no scenarios given; available scenarios: {list(SCENARIOS)}")
    sweeps.check_varied_fields(variation)
    terms = int(experiment.law.parameters.get("terms", DEFAULT_TERMS))
    plan = plan_runs(experiment, [(s, terms) for s in scenarios], robot=robot)
    plan = dataclasses.replace(plan, variation=variation, draws=int(runs), draw_seed=int(seed))
    if variation.fields:  # the first draw of every scenario, built now: its fields are checked
        for scenario in plan.scenarios:
            build_run(plan.spec(scenario, terms, 0).experiment, robot=plan.robot,
                      check_path=False)
    return plan


#: Names of lcp-control 0.1 (DeprecationWarning).
__getattr__ = renamed_attributes(__name__, {
    "RunSpec": "lcp_control.study.plan:PlannedRun",
})
