"""Monte-Carlo studies and sweeps of an experiment from Python, in one call each.

:func:`monte_carlo` and :func:`sweep` plan a study of an
:class:`~lcp_control.experiment.definition.Experiment` (:mod:`lcp_control.study.plan`) and run it
with :func:`~lcp_control.study.driver.run_study` into a folder (a new temporary one by default, or
``out``, where a later call reuses the finished runs), with a progress bar, and return its
:class:`~lcp_control.study.results.StudyResult`: its ``rows``, its Monte-Carlo statistics,
``to_dataframe()`` and ``statistics_dataframe()``.
"""

from __future__ import annotations

import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path

from lcp_control.experiment.definition import Experiment
from lcp_control.model.variations import VariationSpec
from lcp_control.study.driver import run_study
from lcp_control.study.plan import DEFAULT_TERMS, plan_monte_carlo, plan_study
from lcp_control.study.results import StudyResult


def monte_carlo(experiment: Experiment, *, plants: int, vary: Mapping[str, str],
                scenarios: Sequence[str] | None = None, seed: int = 0, jobs: int = 1,
                out: str | Path | None = None, progress: bool = True) -> StudyResult:
    """Run ``experiment``'s law (or each of ``scenarios``) on ``plants`` true plants drawn by
    the spreads ``vary`` (:mod:`lcp_control.model.variations`: ``{"mass": "20%", "R": "10%",
    "law.nominal.jacobian_scale": "20%"}``) from ``seed``, in ``jobs`` processes.

    Returns:
        The study: one row per run, and ``monte_carlo["statistics"]`` per scenario (median,
        p5, p95, worst C_f [mm], ...).
    """
    variation = VariationSpec.parse(vary)
    terms = int(experiment.law.parameters.get("terms", DEFAULT_TERMS))
    plan = plan_monte_carlo(experiment.replace({"law.terms": terms})
                            if _takes_terms(experiment) else experiment,
                            list(scenarios or [experiment.scenario.name]), plants, variation,
                            seed=seed)
    return run_study(plan, _folder(out), jobs=jobs, progress=_bar(progress))


def sweep(experiment: Experiment, grid: Mapping[str, Sequence[float]], *,
          scenarios: Sequence[str] | None = None, sizes: Sequence[int] | None = None,
          jobs: int = 1, out: str | Path | None = None, progress: bool = True) -> StudyResult:
    """Run ``experiment``'s law (or each of ``scenarios``) at every combination of ``grid``'s
    values, by dotted field (``{"law.gamma": [1e3, 1e4], "plant.payload.mass": [0, 0.5]}``),
    for each basis size of ``sizes`` (default: the law's own), in ``jobs`` processes.

    Returns:
        The study: one row per (point, size, scenario), each row carrying the point's values
        under the fields' dotted names.
    """
    from lcp_control.study import sweeps

    points = tuple((name, sweeps.parse_values(name, ",".join(repr(v) for v in values)))
                   for name, values in grid.items())
    terms = [int(experiment.law.parameters.get("terms", DEFAULT_TERMS))]
    plan = plan_study(experiment, list(sizes or terms), list(scenarios or
                                                            [experiment.scenario.name]),
                      sweep=points)
    return run_study(plan, _folder(out), jobs=jobs, progress=_bar(progress))


def _takes_terms(experiment: Experiment) -> bool:
    from lcp_control.control.registry import resolve_law

    return resolve_law(experiment.law.name).accepts("terms")


def _folder(out: str | Path | None) -> Path:
    return Path(tempfile.mkdtemp(prefix="lcp-study-")) if out is None else Path(out)


def _bar(progress: bool):
    """A :mod:`tqdm.auto` bar for :func:`run_study`'s ``progress``, or None."""
    if not progress:
        return None
    from tqdm.auto import tqdm

    state: dict = {}

    def update(done: int, total: int, row: dict | None) -> None:
        bar = state.get("bar")
        if bar is None:
            bar = state["bar"] = tqdm(total=total, initial=done, unit="run", leave=False)
        bar.update(done - bar.n)
        if done >= total:
            bar.close()

    return update
