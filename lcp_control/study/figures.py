"""What a study draws: ``results.png`` and a meshcat page of its best run.

matplotlib, meshcat and the map plots load only when a figure or page is asked for, so that
``import lcp_control.study`` (and a worker that only simulates) loads none of them.
"""

from __future__ import annotations

from pathlib import Path

from .. import montecarlo
from .execution import simulate_row
from .results import StudyResult


def results_figure(result: StudyResult):
    """The figure of ``results.png``: C_f and wall time vs terms (:func:`plot_study`); for a
    Monte-Carlo study the ECDF and box plot of C_f (:func:`lcp_control.montecarlo.plot`); for a
    sweep the maps of :mod:`lcp_control.maps`."""
    if result.plan.variation is not None:
        return montecarlo.plot(result.rows, result.plan.scenarios,
                               title=f"{result.plan.draws} drawn plants: "
                               + " ".join(f"{k}={v}" for k, v in
                                          result.plan.variation.to_dict().items()))
    if result.plan.sweep:
        from .. import maps

        plot = maps.plot_map if len(result.plan.sweep) >= 2 else maps.plot_lines
        return plot(result.rows, result.plan.scenarios, result.plan.sweep,
                    title=f"{result.plan.experiment.sim.duration:g} s runs")
    return plot_study(result)

def write_best_html(result: StudyResult, path: str | Path) -> Path | None:
    """A meshcat page (:func:`lcp_control.viewer.write_html`) of the study's best run; None
    when no run has a finite C_f."""
    best = result.best
    if best is None:
        return None
    from ..viewer import write_html  # meshcat and trimesh load only when a page is asked for

    return write_html(result.plan.robot, simulate_row(result.plan, best), path,
                      title=f"{best['name']}: C_f = {best['C_f_mm']:.4f} mm")


def plot_study(result: StudyResult):
    """C_f [mm] and wall time [s] against the number of terms, one line per scenario."""
    # Imported here, not at the top: workers that only simulate need no matplotlib. The
    # plotting module selects the non-interactive backend.
    from ..plotting import legend_outside, subplots

    fig, (ax_cost, ax_wall) = subplots(1, 2, figsize=(10, 4), layout="constrained")
    for scenario in result.plan.scenarios:
        rows = [r for r in result.rows if r["scenario"] == scenario]
        terms = [r["terms"] for r in rows]
        style = "-o" if result.plan.uses_basis[scenario] else "--x"
        label = scenario + ("" if result.plan.uses_basis[scenario] else " (no basis)")
        ax_cost.plot(terms, [r["C_f_mm"] for r in rows], style, label=label)
        ax_wall.plot(terms, [r["wall_s"] for r in rows], style, label=label)
        best = [r for r in rows if r["best"]]
        if best:
            ax_cost.plot(best[0]["terms"], best[0]["C_f_mm"], "k*", ms=12)
    basis = result.plan.experiment.law.parameters.get("basis", "legendre")
    ax_cost.set(xlabel=f"terms m ({basis})", ylabel="$C_f$ [mm]", title="Tracking cost (★ best)")
    ax_wall.set(xlabel=f"terms m ({basis})", ylabel="wall time [s]",
                title=f"Wall time of a {result.plan.experiment.sim.duration:g} s run")
    for ax in (ax_cost, ax_wall):
        ax.grid(alpha=0.3)
        ax.set_xticks(list(result.plan.sizes))
    legend_outside(fig)  # one legend for both panels
    return fig
