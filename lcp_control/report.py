"""Study outputs shared by the examples: the paper's figures, ``summary.json`` and the table."""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path

from . import plotting
from .metrics import COST_DEFINITION  # noqa: F401  (re-exported for scripts)
from .result import SimulationResult
from .scenarios import Setup
from .study import versions, write_atomic


def write_figures(
    results: Mapping[str, SimulationResult],
    out: Path,
    *,
    dof_names: list[str],
    nominal: str,
    uncertain: str | None = None,
    conventional: str | None = None,
    plane: str = "xy",
) -> list[Path]:
    """The paper's Fig. 1–6 (plus the bound comparison) as PNG files in ``out``."""
    nom = results[nominal]
    figures = [
        (plotting.plot_plane(nom, plane, title=f"Fig. 1 – tracking in the {plane} plane"),
         "fig1_xy_tracking.png"),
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
    if conventional is not None:
        bounds["η of eq. (8), conventional"] = results[conventional]
    figures.append((plotting.plot_bounds(bounds), "fig7_bounds.png"))
    return [plotting.save(fig, out / name) for fig, name in figures]


def write_json(path: Path, payload: dict) -> Path:
    """Write JSON atomically (temporary file in the same folder, then rename)."""
    write_atomic(Path(path), json.dumps(payload, indent=2) + "\n")
    return Path(path)


def summary(setup: Setup, rows: Sequence[dict], **extra) -> dict:
    """The ``summary.json`` document: cost definition, every parameter, one row per run."""
    return {"cost_definition": COST_DEFINITION, "parameters": setup.to_dict(),
            "versions": versions(), "runs": list(rows), **extra}


def table(rows: Sequence[dict]) -> str:
    """A fixed-width text table of the runs (C_f in mm; errors in mm; volts; seconds)."""
    header = (f"{'run':24s} {'feedback':16s} {'C_f [mm]':>9s} {'IAE [mm·s]':>11s} "
              f"{'RMS [mm]':>9s} {'max|v| [V]':>10s} {'final [mm]':>10s} {'wall [s]':>8s}")
    lines = [header, "-" * len(header)]
    for row in rows:
        lines.append(
            f"{row['name']:24s} {','.join(row['feedback']):16s} {row['C_f']:9.4f} "
            f"{row['iae'] * 1e3:11.4f} {row['rms'] * 1e3:9.4f} {row['max_abs_voltage']:10.2f} "
            f"{row['final_error'] * 1e3:10.4f} {row['wall_s']:8.2f}"
        )
    return "\n".join(lines)
