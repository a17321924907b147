"""Maps of a swept study: heat maps over two swept fields, lines over one.

For a sweep of two fields of the experiment (e.g. γ × λ), one row of heat
maps per scenario: C_f [mm], the largest saturated fraction of samples over the joints, max |P̂|
and the chattering index (total variation of v per second), each cell one run (the median over
any further swept fields). The paper's default (its default: the experiment's,
or the Legendre law's for a law parameter) is
marked ★ where it lies inside the grid, and a white contour marks where the drives start to
saturate (saturated fraction > 0), the boundary a drifting P̂ crosses.
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Sequence

import numpy as np

from lcp_control.study.sweeps import default_value

#: What the maps show: (row key, label, log colour scale).
METRICS = (
    ("C_f_mm", "C_f [mm]", True),
    ("saturation", "saturated fraction", False),
    ("max_abs_coefficient_V", "max |P̂|", True),
    ("voltage_variation_V_per_s", "TV of v [V/s]", True),
)


def _value(row: dict, key: str) -> float:
    if key == "saturation":
        return float(max(row["saturation_fraction"] or [0.0]))
    value = row.get(key)
    return math.nan if value is None else float(value)


def grid(rows: Sequence[dict], scenario: str, fields: tuple[str, str],
         values: tuple[Sequence, Sequence], key: str) -> np.ndarray:
    """len(values[1]) × len(values[0]) array of ``key`` (median over other swept fields)."""
    out = np.full((len(values[1]), len(values[0])), np.nan)
    for i, a in enumerate(values[0]):
        for j, b in enumerate(values[1]):
            cell = [_value(r, key) for r in rows if r["scenario"] == scenario
                    and r[fields[0]] == a and r[fields[1]] == b]
            if cell:
                out[j, i] = statistics.median(cell)
    return out


def position(value: float | None, axis: Sequence[float]) -> float | None:
    """Where ``value`` lies on a grid axis, in cell units (log-interpolated on a geometric
    axis); None outside it, or for a field without a default (None)."""
    axis = np.asarray(axis, dtype=float)
    if value is None or len(axis) < 2 or not axis[0] <= value <= axis[-1]:
        return None
    geometric = np.all(axis > 0) and np.allclose(np.diff(np.log(axis)),
                                                 np.log(axis[1] / axis[0]))
    f = np.log if geometric else (lambda x: x)
    return float(np.interp(f(value), f(axis), np.arange(len(axis))))


def plot_map(rows: Sequence[dict], scenarios: Sequence[str],
             sweep: Sequence[tuple[str, tuple]], title: str = ""):
    """The heat maps of a two-field sweep (module docstring)."""
    from lcp_control.present.plots import subplots

    (fx, vx), (fy, vy) = sweep[0], sweep[1]
    fig, axes = subplots(len(scenarios), len(METRICS), squeeze=False,
                             figsize=(4.2 * len(METRICS), 3.4 * len(scenarios)),
                             layout="constrained")
    for r, scenario in enumerate(scenarios):
        saturation = grid(rows, scenario, (fx, fy), (vx, vy), "saturation")
        for c, (key, label, log) in enumerate(METRICS):
            ax = axes[r][c]
            data = grid(rows, scenario, (fx, fy), (vx, vy), key)
            shown = np.log10(np.where(data > 0, data, np.nan)) if log else data
            image = ax.imshow(shown, origin="lower", aspect="auto", cmap="viridis")
            fig.colorbar(image, ax=ax, label=("log₁₀ " if log else "") + label)
            if (min(saturation.shape) >= 2 and np.nanmax(saturation) > 0
                    and np.nanmin(saturation) == 0):  # a contour needs a 2 × 2 grid
                ax.contour((saturation > 0).astype(float), levels=[0.5], colors="white",
                           linewidths=1.5)
            px, py = position(default_value(fx), vx), position(default_value(fy), vy)
            if px is not None and py is not None:
                ax.plot(px, py, "*", color="red", ms=14, mec="white")
            ax.set_xticks(range(len(vx)), [f"{v:.3g}" for v in vx], rotation=45, fontsize=7)
            ax.set_yticks(range(len(vy)), [f"{v:.3g}" for v in vy], fontsize=7)
            ax.set(xlabel=fx, ylabel=fy, title=f"{scenario}: {label}")
    if title:
        fig.suptitle(title + "   (★ default; white line: saturation starts)")
    return fig


def plot_lines(rows: Sequence[dict], scenarios: Sequence[str],
               sweep: Sequence[tuple[str, tuple]], title: str = ""):
    """C_f and the chattering index against a single swept field, per scenario (median over
    any further swept fields)."""
    from lcp_control.present.plots import legend_outside, subplots

    field, values = sweep[0]
    fig, axes = subplots(1, 2, figsize=(10, 4), layout="constrained")
    for scenario in scenarios:
        for ax, key in zip(axes, ("C_f_mm", "voltage_variation_V_per_s"), strict=True):
            medians = [statistics.median([_value(r, key) for r in rows
                                          if r["scenario"] == scenario and r[field] == v])
                       for v in values]
            ax.plot(range(len(values)), medians, "-o", label=scenario)
    for ax, label in zip(axes, ("C_f [mm]", "TV of v [V/s]"), strict=True):
        ax.set_xticks(range(len(values)), [f"{v:.3g}" for v in values])
        ax.set(xlabel=field, ylabel=label, yscale="log")
        ax.grid(alpha=0.3)
    legend_outside(fig, fontsize=7)
    if title:
        fig.suptitle(title)
    return fig
