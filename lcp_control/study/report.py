"""What a study shows a person: the results table, the paper's figures and ``summary.json``.

One row format serves everything: a row is what :func:`lcp_control.experiment.scenarios.record`
returns for a run, and a study's rows (:class:`lcp_control.study.StudyResult`) add ``key``,
``shared``
and ``best``. :func:`table` prints either; ``lcp-bench``, the examples and the benchmarks print
with it. Every file is written atomically (:mod:`lcp_control.core.files`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path

from lcp_control.control.registry import parameters_text
from lcp_control.core.files import write_figure, write_json  # noqa: F401 (re-exported)
from lcp_control.experiment.definition import Experiment, result_units
from lcp_control.present import plots as plotting
from lcp_control.sim.metrics import COST_DEFINITION
from lcp_control.sim.result import SimulationResult
from lcp_control.study import StudyResult, versions


def write_figures(
    results: Mapping[str, SimulationResult],
    out: Path,
    *,
    dof_names: list[str],
    nominal: str,
    uncertain: str | None = None,
    conventional: str | None = None,
    uncertain_others: Mapping[str, str] | None = None,
    plane: str | None = None,
) -> list[Path]:
    """The paper's Fig. 1–6 (plus the bound comparison) as PNG files in ``out``.

    Fig. 1 draws the path in ``plane``, by default the plane the nominal run's desired path
    lies in (``fig1_xy_tracking.png`` for the paper's circle), or in 3-D for a spatial path
    (``fig1_3d_tracking.png``); see :func:`lcp_control.present.plots.plot_plane`.

    ``results`` maps run names (``nominal-legendre-11``, ...) to simulated runs; ``nominal``,
    ``uncertain`` and ``conventional`` name the runs of each figure. ``uncertain_others``
    (file tag → run name, e.g. ``{"no_robust": "uncertain-no-robust"}``) adds Fig. 5–6 of
    other laws on the uncertain model, beside the paper's.
    """
    nom = results[nominal]
    plane = plane or plotting.path_plane(nom.xd)
    where = f"in the {plane} plane" if plane else "in 3-D"
    figures = [
        (plotting.plot_plane(nom, plane, title=f"Fig. 1 – tracking {where}"),
         f"fig1_{plane or '3d'}_tracking.png"),
        (plotting.plot_error(nom, title="Fig. 2 – task-space tracking error"), "fig2_error.png"),
        (plotting.plot_voltage(nom, names=dof_names, title="Fig. 3 – motor voltages"),
         "fig3_voltage.png"),
        (plotting.plot_coefficients(nom, title="Fig. 4 – Legendre coefficients"),
         "fig4_coefficients.png"),
    ]
    bounds = {f"η̂ {nominal}": nom}
    if uncertain is not None:
        unc = results[uncertain]
        label = "Ĵ = 0.5 J, K̂r = 0.25 Kr"
        figures += [
            (plotting.plot_error(unc, title=f"Fig. 5 – error, {label}"),
             "fig5_error_uncertain.png"),
            (plotting.plot_voltage(unc, names=dof_names, title=f"Fig. 6 – voltages, {label}"),
             "fig6_voltage_uncertain.png"),
        ]
        bounds[f"η̂ {uncertain}"] = unc
        for tag, name in (uncertain_others or {}).items():
            other = results[name]
            figures += [
                (plotting.plot_error(other, title=f"Fig. 5 – error, {name}, {label}"),
                 f"fig5_error_{tag}.png"),
                (plotting.plot_voltage(other, names=dof_names,
                                       title=f"Fig. 6 – voltages, {name}, {label}"),
                 f"fig6_voltage_{tag}.png"),
            ]
    if conventional is not None:
        bounds["η of eq. (8), conventional"] = results[conventional]
    figures.append((plotting.plot_bounds(bounds), "fig7_bounds.png"))
    return [write_figure(out / name, fig) for fig, name in figures]


def summary(experiment: Experiment, rows: Sequence[dict], **extra) -> dict:
    """The ``summary.json`` document: cost definition, every parameter, one row per run."""
    return {"cost_definition": COST_DEFINITION,
            "units": result_units(),
            "experiment": experiment.to_data(),
            "versions": versions(), "runs": list(rows), **extra}


# --- the table ------------------------------------------------------------------------------------
def _num(value: float | None, spec: str, scale: float = 1.0) -> str:
    if value is None or not math.isfinite(value):
        return "-"
    return format(scale * value, spec)


def robust_cell(row: dict, key: str, spec: str, scale: float = 1.0) -> str:
    """A row's ``key`` (times ``scale``), or for a chaotic cell
    (:mod:`lcp_control.study.ensemble`) the median over its ensemble, marked ``~``."""
    if row.get("chaotic"):
        return _num(row["ensemble"][key]["median"], spec, scale) + "~"
    return _num(row[key], spec, scale)


def range_cell(row: dict, key: str, spec: str, scale: float = 1.0) -> str:
    """min–max of ``key`` over a chaotic cell's ensemble."""
    span = row["ensemble"][key]
    return f"{_num(span['min'], spec, scale)}–{_num(span['max'], spec, scale)}"


def scenario_cell(row: dict) -> str:
    """A row's scenario, with the parameters a registered law received:
    ``uncertain-mylaws:pd(k=2.0)``."""
    law = (row.get("controller_parameters") or {}).get("law") or {}
    return row["scenario"] + parameters_text(law.get("parameters") or {})


#: header, width and alignment, cell. Errors in mm, IAE and RMS scaled from m, voltages in V.
#: The column of a run's cost per RK4 step, and what it measures.
STEP_COLUMN = "step [µs]"
STEP_COST = ("the engine's wall time per RK4 step of a run, its batch's over its runs; a study "
             "batches each law and size apart: there it is that law's cost, plant included")


def terms_cell(row: dict) -> str:
    """A row's number of terms, "—" for a law that uses no basis (its row only carries the
    study's size so that tables line up)."""
    return f"{row['terms']}" if row.get("uses_basis", True) else "—"


_COLUMNS: tuple[tuple[str, str, Callable[[dict], str]], ...] = (
    ("terms", ">5", terms_cell),
    ("scenario", "<22", scenario_cell),
    ("basis", "<9", lambda r: r["basis"] if r["uses_basis"] else "-"),
    ("C_f [mm]", ">9", lambda r: robust_cell(r, "C_f_mm", ".4f")),
    ("IAE [mm·s]", ">10", lambda r: robust_cell(r, "iae_ms", ".4f", 1e3)),
    ("RMS [mm]", ">9", lambda r: robust_cell(r, "C_f_mm", ".4f")),  # C_f is the RMS in mm
    ("max|v| [V]", ">10", lambda r: _num(r["max_abs_voltage_V"], ".3f")),
    ("sat", ">5", lambda r: _num(max(r["saturation_fraction"] or [0.0]), ".2f")),
    ("final [mm]", ">10", lambda r: robust_cell(r, "final_error_mm", ".4f")),
    ("feedback", "<15", lambda r: ",".join(r["feedback"])),
    (STEP_COLUMN, ">9", lambda r: _num(r.get("step_cost_us"), ".2f")),
    ("sim s/s", ">7", lambda r: _num(r["sim_s_per_wall_s"], ".2f")),
)


#: The ranges of the chaotic cells over their ensembles.
_RANGE_COLUMNS: tuple[tuple[str, str, Callable[[dict], str]], ...] = (
    ("terms", ">5", terms_cell),
    ("scenario (chaotic)", "<22", scenario_cell),
    ("C_f range [mm]", ">15", lambda r: range_cell(r, "C_f_mm", ".4f")),
    ("IAE range [mm·s]", ">17", lambda r: range_cell(r, "iae_ms", ".4f", 1e3)),
    ("final range [mm]", ">17", lambda r: range_cell(r, "final_error_mm", ".4f")),
    ("max|v| command range [V]", ">25",
     lambda r: range_cell(r, "max_abs_voltage_command_V", ".1f")),
)


#: The statistics table of a Monte-Carlo study (:func:`lcp_control.study.montecarlo.statistics`).
STATISTICS_COLUMNS: tuple[tuple[str, str, Callable[[dict], str]], ...] = (
    ("scenario", "<22", lambda r: r["scenario"]),
    ("runs", ">5", lambda r: f"{r['runs']}"),
    ("C_f median", ">10", lambda r: _num(r["C_f_median_mm"], ".4f")),
    ("p5", ">8", lambda r: _num(r["C_f_p5_mm"], ".4f")),
    ("p95", ">8", lambda r: _num(r["C_f_p95_mm"], ".4f")),
    ("worst", ">8", lambda r: _num(r["C_f_worst_mm"], ".4f")),
    ("max|v| med [V]", ">14", lambda r: _num(r["max_v_command_median_V"], ".2f")),
    ("worst [V]", ">9", lambda r: _num(r["max_v_command_worst_V"], ".2f")),
    ("saturated", ">9", lambda r: _num(r["saturation_mean_fraction"], ".4f")),
    ("diverged", ">8", lambda r: _num(r["diverged_fraction"], ".3f")),
)


def statistics_table(stats: Sequence[dict]) -> str:
    """A Monte-Carlo study's statistics per scenario (C_f in mm, commanded |v| in V, fractions
    of samples saturated and of runs diverged), with :func:`table`'s layout."""
    return table(stats, columns=STATISTICS_COLUMNS) + (
        "\nC_f in mm over the drawn plants; max|v|: commanded, before the drives clip it")


def table(rows: Sequence[dict],
          columns: Sequence[tuple[str, str, Callable[[dict], str]]] | None = None) -> str:
    """The rows as an aligned text table (no final newline), a blank line between sizes;
    ``columns`` (header, format, cell) default to the run-row columns.

    A row marked ``best`` ends in ``*``, a ``shared`` one in ``=`` (their legend follows the
    table), a diverged one in ``diverged``. C_f is in mm (:data:`COST_DEFINITION`). A column
    widens to its longest cell (a law's import path and parameters).
    """
    columns = _widened(_COLUMNS if columns is None else columns, rows)
    header = "  ".join(f"{h:{fmt}}" for h, fmt, _ in columns)
    lines = [header, "-" * len(header)]
    previous = None
    for row in rows:
        if previous is not None and row.get("terms") != previous:
            lines.append("")
        previous = row.get("terms")
        text = "  ".join(f"{cell(row):{fmt}}" for _, fmt, cell in columns)
        mark = " *" if row.get("best") else (" =" if row.get("shared") else "")
        if row.get("diverged"):
            mark += " diverged"
        lines.append(text + mark)
    if any(r.get("best") for r in rows):
        lines += ["", "*  best size of its scenario (lowest C_f = RMS task error in mm)"]
    if any(r.get("shared") for r in rows):
        lines.append("=  scenario uses no basis (terms —): one run serves every size")
    if any(h == STEP_COLUMN for h, _, _ in columns):
        lines.append(f"{STEP_COLUMN}: {STEP_COST}")
    if any(r.get("chaotic") for r in rows):
        offsets = next(r for r in rows if r.get("chaotic"))["ensemble"]["start_offsets_m"]
        lines.append(f"~  chaotic cell: median over {len(offsets)} starts moved by "
                     f"{', '.join(f'{o:g}' for o in offsets)} m; its ranges follow the table")
    return "\n".join(lines)


def _widened(columns: Sequence[tuple[str, str, Callable[[dict], str]]], rows: Sequence[dict]
             ) -> list[tuple[str, str, Callable[[dict], str]]]:
    """``columns`` with each width (``"<22"``: alignment, then width) raised to its longest
    cell in ``rows``; a column that fits keeps its format."""
    out = []
    for header, fmt, cell in columns:
        width = max((len(cell(row)) for row in rows), default=0)
        if width > int(fmt[1:]):
            fmt = f"{fmt[0]}{width}"
        out.append((header, fmt, cell))
    return out


def study_table(result: StudyResult) -> str:
    """:func:`table` of a study's rows (a sweep's fields first, and the voltage's RMS and
    chattering index), then its best row and how many runs were simulated."""
    columns = _COLUMNS
    if result.plan.sweep:
        swept = tuple((name, ">13", lambda r, n=name: f"{r[n]:g}")
                      for name, _ in result.plan.sweep)
        extra = (("v_rms [V]", ">9", lambda r: _num(r["rms_voltage_V"], ".3f")),
                 ("TV [V/s]", ">9", lambda r: _num(r["voltage_variation_V_per_s"], ".1f")))
        columns = swept + _COLUMNS[:5] + extra + _COLUMNS[5:9]
    lines = [table(result.rows, columns)]
    chaotic = [r for r in result.rows if r.get("chaotic")]
    if chaotic:
        header = "  ".join(f"{h:{fmt}}" for h, fmt, _ in _RANGE_COLUMNS)
        lines += ["", header, "-" * len(header)]
        lines += ["  ".join(f"{cell(r):{fmt}}" for _, fmt, cell in _RANGE_COLUMNS)
                  for r in chaotic]
    best = result.best
    if best is not None:
        where = (f"{best['terms']} terms ({best['scenario']}, {best['basis']})"
                 if best.get("uses_basis", True) else f"{best['scenario']} (no basis)")
        lines.append(f"best: {where}, C_f = {best['C_f_mm']:.4f} mm")
    lines.append(f"{result.simulated} runs simulated, {result.reused} reused, "
                 f"{result.wall_s:.1f} s")
    return "\n".join(lines)
