"""The filled table of a study (:class:`StudyResult`): its rows, best size, JSON and CSV."""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from dataclasses import dataclass

from lcp_control.core.exceptions import OptionalDependencyError
from lcp_control.experiment.definition import result_units
from lcp_control.sim import metrics
from lcp_control.study import montecarlo, sweeps
from lcp_control.study.folder import versions
from lcp_control.study.plan import StudyPlan

#: Row fields that measure the machine, not the run; everything else is bit-identical.
TIMING_KEYS = ("wall_s", "step_cost_us", "sim_s_per_wall_s")
#: Column order of ``results.csv`` (lists are joined with spaces; the controller's parameters
#: are only in ``results.json``).
CSV_COLUMNS = (
    "name", "scenario", "controller", "basis", "terms", "uses_basis", "shared", "best",
    "C_f_mm", "ise_m2s", "iae_ms", "rms_m", "max_abs_voltage_V", "max_abs_voltage_command_V",
    "final_error_mm", "rms_voltage_V", "voltage_variation_V_per_s", "voltage_hf_rms_V",
    "feedback", "wall_s", "step_cost_us", "sim_s_per_wall_s", "saturation_fraction",
    "near_singular_fraction",
    "max_abs_coefficient_V", "record_every", "diverged", "robot",
)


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
        finite = [r for r in candidates if math.isfinite(r["C_f_mm"])]
        return min(finite, key=lambda r: r["C_f_mm"]) if finite else None

    def to_json(self, command: Sequence[str] | None = None) -> dict:
        """Everything needed to reproduce the study: parameters, versions and the rows."""
        return {
            "tool": "lcp-bench",
            "command": list(command) if command is not None else None,
            "versions": versions(),
            "experiment": self.plan.experiment.to_data(),
            "sizes": list(self.plan.sizes),
            "scenarios": list(self.plan.scenarios),
            "sweep": {name: list(values) for name, values in self.plan.sweep},
            "basis": self.plan.experiment.law.parameters.get("basis", "legendre"),
            "cost_definition": metrics.COST_DEFINITION,
            "units": result_units(),
            "notes": (
                "One row per (terms, scenario); 'experiment' is the base experiment, each row "
                "replaces its law, nominal model and 'law.terms'. Rows with shared=true come "
                "from one run of a scenario that uses "
                "no basis, repeated on every size. best=true marks the size of lowest C_f of "
                "each scenario that uses the basis. In rows, only wall_s, step_cost_us and "
                "sim_s_per_wall_s vary between repeated studies. step_cost_us is the engine's "
                "wall time per run and RK4 step of a batch of one law's runs of one size (plant "
                "and law together)."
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
        (:func:`lcp_control.study.montecarlo.statistics`); None for other studies."""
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
        if any("ensemble" in row for row in self.rows):  # median, min, max of a chaotic cell
            columns += ["chaotic", *(f"{key}_{stat}" for key in ENSEMBLE_KEYS
                                     for stat in ("median", "min", "max"))]
        return _csv([{**row, **row.get("draws", {}), **_ensemble_columns(row)}
                     for row in self.rows], columns)

    def to_dataframe(self):
        """The rows as a pandas DataFrame, one row per table row, with the columns of
        :meth:`to_csv` (each key says its unit, :mod:`lcp_control.core.units`) and a list kept as
        one cell. Needs pandas: ``pip install "lcp-control[tables]"``."""
        pd = _pandas()
        return pd.read_csv(io.StringIO(self.to_csv()))

    def statistics_dataframe(self):
        """A Monte-Carlo study's statistics per scenario as a pandas DataFrame (empty for
        other studies). Needs pandas."""
        pd = _pandas()
        return pd.read_csv(io.StringIO(self.statistics_csv()))

    def __repr__(self) -> str:
        best = self.best
        tail = f", best C_f {best['C_f_mm']:.4g} mm ({best['scenario']})" if best else ""
        kind = (f"Monte-Carlo over {self.plan.draws} plants" if self.plan.variation is not None
                else f"{len(self.plan.sizes)} sizes")
        return (f"StudyResult({self.plan.experiment.robot.source}, "
                f"{len(self.plan.scenarios)} scenarios, {kind}, {len(self.rows)} rows, "
                f"{self.simulated} simulated, {self.reused} reused{tail})")

    def _repr_html_(self) -> str:
        import html

        keys = ("scenario", "terms", "C_f_mm", "final_error_mm", "max_abs_voltage_command_V")
        head = "".join(f"<th>{html.escape(k)}</th>" for k in keys)
        body = "".join("<tr>" + "".join(f"<td>{html.escape(str(row.get(k, '')))}</td>"
                                        for k in keys) + "</tr>" for row in self.rows[:50])
        more = f"<p>… {len(self.rows) - 50} more rows</p>" if len(self.rows) > 50 else ""
        return (f"<p>{html.escape(repr(self))}</p><table><tr>{head}</tr>{body}</table>"
                f"{more}")

    def statistics_csv(self) -> str:
        """A Monte-Carlo study's statistics per scenario as CSV text."""
        stats = (self.monte_carlo or {}).get("statistics", [])
        return _csv(stats, ["scenario", *montecarlo.STATISTICS])


def _pandas():
    try:
        import pandas as pd
    except ImportError:
        raise OptionalDependencyError(
            'a study as a DataFrame needs pandas: pip install "lcp-control[tables]"') from None
    return pd


#: The quantities a start-perturbation ensemble reports (:mod:`lcp_control.study.ensemble`).
ENSEMBLE_KEYS = ("C_f_mm", "iae_ms", "final_error_mm", "max_abs_voltage_command_V")


def _ensemble_columns(row: dict) -> dict:
    """``C_f_mm_median``, ``…_min``, ``…_max``, … of a row's ensemble (none without one)."""
    entry = row.get("ensemble") or {}
    return {f"{key}_{stat}": entry[key][stat] for key in ENSEMBLE_KEYS if key in entry
            for stat in ("median", "min", "max")}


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
                    and math.isfinite(r["C_f_mm"])]
            if mine:
                min(mine, key=lambda r: r["C_f_mm"])["best"] = True
        rows += mine_rows
    return rows

