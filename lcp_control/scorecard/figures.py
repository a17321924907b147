"""The leaderboard's figures, drawn from its data (:mod:`.board`) alone.

* :func:`plot_axis`: one axis, median C_f [mm] against the level, one line per law, with its
  5–95 % band over the plants (levels evenly spaced, labelled as the protocol states them);
* :func:`plot_curves`: every axis, one panel each;
* :func:`plot_radar`: the per-axis fractions of successful runs, one polygon per law.
"""

from __future__ import annotations

import math

import numpy as np

from lcp_control.present.plots import legend_outside, subplots


def _series(entry: dict, axis: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    levels = entry["axes"][axis]["levels"]

    def column(key: str) -> np.ndarray:
        return np.array([np.nan if lv[key] is None else lv[key] for lv in levels], dtype=float)

    return column("C_f_median_mm"), column("C_f_p5_mm"), column("C_f_p95_mm")


def _draw_axis(ax, board: dict, axis: str, entries: list[dict], criterion: float) -> None:
    labels = board["axes"][axis]["levels"]
    x = np.arange(len(labels))
    for k, entry in enumerate(entries):
        median, low, high = _series(entry, axis)
        color = f"C{k % 10}"
        ax.plot(x, median, marker="o", ms=3, color=color, label=entry["label"])
        ax.fill_between(x, low, high, color=color, alpha=0.15, linewidth=0)
        broken = entry["axes"][axis]["breaking_level"]
        if broken is not None and math.isfinite(median[broken]):
            ax.plot([broken], [median[broken]], marker="x", ms=8, color=color)
    ax.axhline(criterion, color="0.4", linestyle="--", linewidth=0.8)
    ax.set_yscale("log")
    ax.set_xticks(x, labels, rotation=40, ha="right", fontsize=7)
    ax.set_title(board["axes"][axis]["title"], fontsize=9)
    ax.grid(alpha=0.3)


def plot_axis(board: dict, axis: str, entries: list[dict] | None = None):
    """Median C_f [mm] per level of ``axis`` for each law, with its 5–95 % band; × marks the
    breaking level, the dashed line the criterion's C_f."""
    entries = board["entries"] if entries is None else entries
    figure, ax = subplots(figsize=(7, 4), layout="constrained")
    _draw_axis(ax, board, axis, entries, board["criterion"]["cost_mm"])
    ax.set_ylabel("median $C_f$ [mm] (band: 5–95 %)")
    legend_outside(ax)
    return figure


def plot_curves(board: dict, entries: list[dict] | None = None):
    """:func:`plot_axis` for every axis, one panel each, one legend."""
    entries = board["entries"] if entries is None else entries
    names = list(board["axes"])
    cols = 4
    rows = math.ceil(len(names) / cols)
    figure, axes = subplots(rows, cols, figsize=(4 * cols, 3.1 * rows), layout="constrained",
                            squeeze=False)
    for ax, name in zip(axes.flat, names, strict=False):
        _draw_axis(ax, board, name, entries, board["criterion"]["cost_mm"])
    for ax in list(axes.flat)[len(names):]:
        ax.set_visible(False)
    for ax in axes[:, 0]:
        ax.set_ylabel("median $C_f$ [mm]")
    handles, labels = axes.flat[0].get_legend_handles_labels()
    figure.legend(handles, labels, loc="outside lower center", ncol=min(len(labels), 4))
    figure.suptitle(f"{board['robot']}: median C_f per level, 5–95 % bands over the plants "
                    f"(dashed: the criterion's {board['criterion']['cost_mm']:g} mm; ×: "
                    f"breaking level)", fontsize=10)
    return figure


def plot_radar(board: dict, entries: list[dict] | None = None):
    """The fraction of successful runs per axis, one polygon per law (1 at the rim)."""
    entries = board["entries"] if entries is None else entries
    names = list(board["axes"])
    angles = np.linspace(0.0, 2.0 * np.pi, len(names), endpoint=False)
    closed = np.concatenate([angles, angles[:1]])
    figure, ax = subplots(figsize=(7, 6), layout="constrained",
                          subplot_kw={"projection": "polar"})
    for k, entry in enumerate(entries):
        values = [entry["axes"][name]["fraction"] for name in names]
        ax.plot(closed, [*values, values[0]], color=f"C{k % 10}", linewidth=1.2,
                label=f"{entry['label']} ({entry['score']:.2f})")
        ax.fill(closed, [*values, values[0]], color=f"C{k % 10}", alpha=0.06)
    ax.set_xticks(angles, names, fontsize=8)
    ax.set_ylim(0.0, 1.0)
    ax.set_yticks([0.25, 0.5, 0.75, 1.0], ["0.25", "0.5", "0.75", "1"], fontsize=7)
    ax.set_title(f"{board['robot']}: fraction of successful runs per axis (score)", fontsize=10)
    legend_outside(ax)
    return figure
