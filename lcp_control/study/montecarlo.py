"""Monte-Carlo robustness: the same controllers on many true plants drawn around the nominal one.

Each run ``i`` of a scenario keeps the scenario's controller, built from the *nominal* robot and
motors exactly as in :func:`lcp_control.experiment.scenarios.build_run`, and simulates it on a
true plant whose masses, motor constants and payload are drawn by a
:class:`~lcp_control.model.variations.VariationSpec` from the stream (seed, i). Every scenario sees
the same N plants (common random numbers), so their statistics compare controllers, not draws.
The conventional law's bound of eq. (8) uses the motor constants it is told, the nominal ones:
it does not know the drawn truth either.

Rows are those of the size study (:func:`lcp_control.experiment.scenarios.record`) plus ``index``
and the ``draws``; :func:`statistics` summarises them per scenario, :func:`plot` draws the ECDF and
the
box plot of C_f.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from lcp_control.experiment.scenarios import Run
from lcp_control.model.plant import ElectricPlant
from lcp_control.model.robot import Robot
from lcp_control.model.variations import (
    VariationSpec,
    perturbed_drive,
    perturbed_motors,
    perturbed_robot,
)
from lcp_control.sim.engine import ClosedLoop

#: Statistics of :func:`statistics`, per scenario, in table order.
STATISTICS = ("runs", "C_f_median_mm", "C_f_p5_mm", "C_f_p95_mm", "C_f_worst_mm",
              "max_v_command_median_V", "max_v_command_worst_V", "saturation_mean_fraction",
              "diverged_fraction")


def varied_loop(run: Run, variation: VariationSpec, seed: int, index: int
                ) -> tuple[ClosedLoop, dict]:
    """The closed loop of ``run`` on the true plant of draw ``index``, and the draws (lists)."""
    robot: Robot = run.robot
    draws = variation.draw(robot, seed, index)
    true_robot = perturbed_robot(robot, draws.get("mass"), float(draws.get("payload", 0.0)))
    true_motors = perturbed_motors(run.plant.motors, draws)
    plant = ElectricPlant(true_robot, true_motors, disturbance=run.plant.disturbance,
                          payload=run.plant.payload,
                          drive=perturbed_drive(run.plant.drive, draws))
    return run.loop(plant), {k: np.asarray(v).tolist() for k, v in draws.items()}


def statistics(rows: Sequence[dict], scenarios: Sequence[str]) -> list[dict]:
    """Per scenario: number of runs, median / 5th / 95th percentile / worst C_f [mm], median and
    worst commanded max |v| [V], mean saturation fraction (over joints and runs) and the
    fraction of runs that diverged. Diverged runs count in every statistic with the C_f of
    their samples before the failure (so a divergence cannot hide a bad tail)."""
    out = []
    for scenario in scenarios:
        mine = [r for r in rows if r["scenario"] == scenario]
        if not mine:
            continue
        cost = np.array([r["C_f_mm"] for r in mine], dtype=float)
        volts = np.array([r["max_abs_voltage_command_V"] for r in mine], dtype=float)
        saturation = np.array([np.mean(r["saturation_fraction"]) for r in mine], dtype=float)
        finite = cost[np.isfinite(cost)]
        worst = float(np.max(cost)) if np.all(np.isfinite(cost)) else math.inf
        out.append({
            "scenario": scenario,
            "runs": len(mine),
            "C_f_median_mm": float(np.median(finite)) if finite.size else math.nan,
            "C_f_p5_mm": float(np.percentile(finite, 5)) if finite.size else math.nan,
            "C_f_p95_mm": float(np.percentile(finite, 95)) if finite.size else math.nan,
            "C_f_worst_mm": worst,
            "max_v_command_median_V": float(np.median(volts)),
            "max_v_command_worst_V": float(np.max(volts)),
            "saturation_mean_fraction": float(np.mean(saturation)),
            "diverged_fraction": float(np.mean([bool(r.get("diverged")) for r in mine])),
        })
    return out


def plot(rows: Sequence[dict], scenarios: Sequence[str], title: str = ""):
    """ECDF (left) and box plot (right) of C_f [mm] per scenario; returns the figure."""
    from lcp_control.present.plots import legend_outside, subplots

    fig, (ax_ecdf, ax_box) = subplots(1, 2, figsize=(10, 4), layout="constrained")
    data, labels = [], []
    for scenario in scenarios:
        cost = np.sort([r["C_f_mm"] for r in rows if r["scenario"] == scenario
                        and math.isfinite(r["C_f_mm"])])
        if not cost.size:
            continue
        ax_ecdf.step(cost, np.arange(1, cost.size + 1) / cost.size, where="post", label=scenario)
        data.append(cost)
        labels.append(scenario)
    ax_ecdf.set(xlabel="$C_f$ [mm]", ylabel="fraction of runs ≤ $C_f$",
                title="ECDF of the tracking cost")
    ax_ecdf.grid(alpha=0.3)
    legend_outside(ax_ecdf)
    if data:
        ax_box.boxplot(data, whis=(5, 95), showfliers=True)
        ax_box.set_xticks(range(1, len(labels) + 1), labels)
    ax_box.set(ylabel="$C_f$ [mm]", title="C_f per scenario (whiskers: 5–95 %)")
    ax_box.grid(alpha=0.3, axis="y")
    if title:
        fig.suptitle(title)
    return fig
