"""Scores: which runs succeed, and what that makes of each law, axis by axis.

A run succeeds (:func:`verdict`) when every clause of the protocol's :class:`~.protocol.Success`
for the arm's class holds:

* it ran (a law that raised "could not run": not a success, and reported as such) and did not
  diverge;
* C_f ≤ ``cost_mm`` and the final error ≤ ``final_error_mm`` [mm];
* the command exceeds the voltage limit on at most ``saturated_fraction`` of the samples, on
  every joint (the result's ``saturation_fraction``);
* the applied voltage's total variation per second ≤ ``variation_V_per_s`` (no chattering).

Per law and axis (:func:`axis_score`): the fraction of its runs that succeed, the breaking
level (the first level at which fewer than half of its runs succeed: the median run fails;
None when none does) and, per level, the median C_f and its 5–95 % band over the plants.
The law's score is the mean of its per-axis fractions (:func:`law_score`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from lcp_control.scorecard.protocol import Axis, Success

COULD_NOT_RUN = "could not run"


def verdict(row: dict, criterion: Success) -> tuple[bool, list[str]]:
    """(whether the run of ``row`` succeeds, the clauses it fails, in words)."""
    if row.get("status") != "ok":
        return False, [COULD_NOT_RUN]
    failed = []
    if row.get("diverged"):
        failed.append("diverged")
    cost = row.get("C_f_mm")
    if cost is None or not math.isfinite(cost) or cost > criterion.cost_mm:
        failed.append(f"C_f > {criterion.cost_mm:g} mm")
    final = row.get("final_error_mm")
    if final is None or not math.isfinite(final) or final > criterion.final_error_mm:
        failed.append(f"final error > {criterion.final_error_mm:g} mm")
    saturated = max(row.get("saturation_fraction") or [0.0])
    if not saturated <= criterion.saturated_fraction:
        failed.append(f"saturated > {criterion.saturated_fraction:g} of the time")
    variation = row.get("voltage_variation_V_per_s")
    if variation is None or not variation <= criterion.variation_V_per_s:
        failed.append(f"voltage variation > {criterion.variation_V_per_s:g} V/s")
    return not failed, failed


def level_stats(rows: Sequence[dict], criterion: Success) -> dict:
    """One level of one law: runs, successes, could-not-run count, median C_f [mm] and its
    5th and 95th percentiles over the runs that ran (diverged ones with the C_f of their
    samples before the failure), and the clauses failed, counted."""
    ran = [r for r in rows if r.get("status") == "ok"]
    cost = np.array([r["C_f_mm"] for r in ran if r.get("C_f_mm") is not None], dtype=float)
    cost = cost[np.isfinite(cost)]
    verdicts = [verdict(r, criterion) for r in rows]
    reasons: dict[str, int] = {}
    for _, failed in verdicts:
        for reason in failed:
            reasons[reason] = reasons.get(reason, 0) + 1
    errors = sorted({r.get("error", "") for r in rows if r.get("status") != "ok"})
    return {
        "runs": len(rows),
        "successes": sum(ok for ok, _ in verdicts),
        "could_not_run": len(rows) - len(ran),
        "C_f_median_mm": float(np.median(cost)) if cost.size else None,
        "C_f_p5_mm": float(np.percentile(cost, 5)) if cost.size else None,
        "C_f_p95_mm": float(np.percentile(cost, 95)) if cost.size else None,
        "failed": reasons,
        **({"errors": errors} if errors else {}),
    }


def axis_score(axis: Axis, levels: Sequence[dict]) -> dict:
    """A law's score on ``axis`` from its :func:`level_stats` per level, in order: the
    fraction of successful runs, the breaking level (index and label; None: no level
    breaks) and whether any run could not run."""
    runs = sum(level["runs"] for level in levels)
    successes = sum(level["successes"] for level in levels)
    breaking = next((k for k, level in enumerate(levels)
                     if 2 * level["successes"] < level["runs"]), None)
    return {
        "fraction": successes / runs if runs else 0.0,
        "breaking_level": breaking,
        "breaking_label": None if breaking is None else axis.label(breaking) + (
            " (the first level)" if breaking == 0 else ""),
        "could_not_run": sum(level["could_not_run"] for level in levels),
        "levels": list(levels),
    }


def law_score(axes: dict[str, dict]) -> float:
    """The overall score: the mean of the per-axis fractions."""
    return float(np.mean([a["fraction"] for a in axes.values()])) if axes else 0.0
