"""What a study draws: ``results.png`` and a meshcat page of its best run.

matplotlib, meshcat and the map plots load only when a figure or page is asked for, so that
``import lcp_control.study`` (and a worker that only simulates) loads none of them.
"""

from __future__ import annotations

from pathlib import Path

from lcp_control.study import montecarlo
from lcp_control.study.execution import simulate_row
from lcp_control.study.results import StudyResult


def results_figure(result: StudyResult):
    """The figure of ``results.png``: C_f and wall time vs terms (:func:`plot_study`); for a
    Monte-Carlo study the ECDF and box plot of C_f (:func:`lcp_control.study.montecarlo.plot`); for
    a sweep the maps of :mod:`lcp_control.study.maps`."""
    if result.plan.variation is not None:
        return montecarlo.plot(result.rows, result.plan.scenarios,
                               title=f"{result.plan.draws} drawn plants: "
                               + " ".join(f"{k}={v}" for k, v in
                                          result.plan.variation.to_dict().items()))
    if result.plan.sweep:
        from lcp_control.study import maps

        plot = maps.plot_map if len(result.plan.sweep) >= 2 else maps.plot_lines
        return plot(result.rows, result.plan.scenarios, result.plan.sweep,
                    title=f"{result.plan.experiment.sim.duration:g} s runs")
    return plot_study(result)

def write_best_html(result: StudyResult, path: str | Path) -> Path | None:
    """A meshcat page (:func:`lcp_control.present.viewer.write_html`) of the study's best run; None
    when no run has a finite C_f."""
    best = result.best
    if best is None:
        return None
    from lcp_control.present.viewer import (
        write_html,  # meshcat and trimesh load only when a page is asked for
    )

    return write_html(result.plan.robot, simulate_row(result.plan, best), path,
                      title=f"{best['name']}: C_f = {best['C_f_mm']:.4f} mm")


def plot_study(result: StudyResult):
    """C_f [mm] of each scenario and the cost per run-step [µs] of each law (``step_cost_us``,
    see :data:`lcp_control.study.report.STEP_COST`): against the number of terms, one line per
    scenario (per law for the cost: a law's scenarios share its batches), the best size of
    each scenario ringed by a hollow ★ that leaves its point in sight; for a study of a
    single size, one bar per scenario with its value written on it
    (points at one size would sit on one vertical line)."""
    # Imported here, not at the top: workers that only simulate need no matplotlib. The
    # plotting module selects the non-interactive backend.
    from lcp_control.present.plots import legend_outside, subplots

    fig, (ax_cost, ax_step) = subplots(1, 2, figsize=(10, 4), layout="constrained")
    duration = result.plan.experiment.sim.duration
    if len(result.plan.sizes) == 1:
        _bars(result, ax_cost, ax_step)
    else:
        for scenario in result.plan.scenarios:
            rows = [r for r in result.rows if r["scenario"] == scenario]
            terms = [r["terms"] for r in rows]
            style = "-o" if result.plan.uses_basis[scenario] else "--x"
            label = scenario + ("" if result.plan.uses_basis[scenario] else " (no basis)")
            ax_cost.plot(terms, [r["C_f_mm"] for r in rows], style, label=label, zorder=2)
            best = [r for r in rows if r["best"]]
            if best:  # hollow, above the line, so the point it marks stays visible
                ax_cost.plot(best[0]["terms"], best[0]["C_f_mm"], "*", ms=16, mfc="none",
                             mec="k", mew=1.0, zorder=3)
        basis = result.plan.experiment.law.parameters.get("basis", "legendre")
        ax_cost.set(xlabel=f"terms m ({basis})", title="Tracking cost (☆ best size)")
        ax_step.set(xlabel=f"terms m ({basis})")
        for ax in (ax_cost, ax_step):
            ax.set_xticks(list(result.plan.sizes))
        # one line per law: the scenarios of one law share its batches, hence its timings
        laws: dict[str, list[dict]] = {}
        for row in result.rows:
            laws.setdefault(row["controller"], [])
            if row["scenario"] == next(r["scenario"] for r in result.rows
                                       if r["controller"] == row["controller"]):
                laws[row["controller"]].append(row)
        for law, rows in laws.items():
            style = "-o" if rows[0]["uses_basis"] else "--x"
            ax_step.plot([r["terms"] for r in rows], [_step(r) for r in rows], style, label=law)
        ax_cost.set(ylabel="$C_f$ [mm]")
        ax_step.set(ylabel="cost per run-step [µs]")
        legend_outside(ax_step, title="law", fontsize="small")
        legend_outside(fig)  # the scenarios, below both panels
    ax_step.set_title(f"Engine wall time per step ({duration:g} s runs)")
    for ax in (ax_cost, ax_step):
        ax.grid(alpha=0.3)
    return fig


def _step(row: dict) -> float:
    cost = row.get("step_cost_us")
    return float("nan") if cost is None else cost


def _bars(result: StudyResult, ax_cost, ax_step) -> None:
    """:func:`plot_study` of a single-size study: horizontal bars, one per scenario."""
    scenarios = list(result.plan.scenarios)
    rows = {r["scenario"]: r for r in result.rows}
    where = range(len(scenarios))
    size = result.plan.sizes[0]
    for ax, values, spec, title in (
            (ax_cost, [rows[s]["C_f_mm"] for s in scenarios], ".4g",
             f"Tracking cost ({size} terms where a law uses a basis)"),
            (ax_step, [_step(rows[s]) for s in scenarios], ".3g", None)):
        bars = ax.barh(list(where), values, color="tab:blue", alpha=0.8)
        ax.bar_label(bars, labels=[format(v, spec) for v in values], padding=3,
                     fontsize="small")
        ax.set_yticks(list(where), scenarios)
        ax.invert_yaxis()  # the first scenario on top
        ax.margins(x=0.2)  # room for the value labels
        if title:
            ax.set_title(title)
    ax_cost.set_xlabel("$C_f$ [mm]")
    ax_step.set_xlabel("cost per run-step [µs]")
