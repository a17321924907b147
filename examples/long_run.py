"""Long runs: P̂ drifts without leakage; σ-modification, e-modification and projection bound it.
=============================================================================================

The paper's adaptation dP̂/dt = γ‖μ‖ξ (eq. 18) has no leakage: P̂ integrates ‖μ‖ for as long
as the error is not zero. This study runs the SCARA for 60 s (12 turns of the circle) with the
exact and the uncertain nominal model, the paper's law and three extensions of it (labelled as
such; they are not in the paper):

* ``sigma``       dP̂/dt = γ‖μ‖ξ − σP̂,         σ = 0.5 /s;
* ``e-mod``       dP̂/dt = γ‖μ‖ξ − σ_e‖μ‖P̂,    σ_e = 3000;
* ``projection``  eq. (18) projected onto ‖P̂‖ ≤ 10.

Writes into ``--out``: ``long_run.json`` (one row per run, the study runner's row format, with
‖P̂(T) − P̂(0)‖ and √(2γλT)),
``coefficients.png`` (‖P̂(t) − P̂(0)‖ with √(2γλt) for reference) and ``voltage.png`` (the
largest commanded ``|v|`` in each 1 s window), and prints the table.

::

    python examples/long_run.py
    python examples/long_run.py --duration 20 --out out/long_run_20   # the same at 20 s

Gallery run: ``python examples/long_run.py --duration 5 --out DIR``
(the documentation build's own run: 5 s runs (one turn of the circle) instead of 60 s, so the drift
is the first turn's; ``DIR`` is a fresh folder of the build).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

import lcp_control as lc
from lcp_control import SimulationResult, load_robot
from lcp_control.core.files import write_figure, write_json
from lcp_control.experiment import scenarios
from lcp_control.present import plots as plotting
from lcp_control.sim.engine import simulate_loops
from lcp_control.study import report
from lcp_control.study.ensemble import START_OFFSETS_M, summarise

DURATION = 60.0
#: label → the dotted changes of each adaptation law (the Legendre law's parameters).
VARIANTS = {
    "none (paper)": {},
    "sigma": {"law.leakage": "sigma", "law.leakage_gain": 0.5},
    "e-mod": {"law.leakage": "e-mod", "law.leakage_gain": 3000.0},
    "projection": {"law.leakage": "projection", "law.projection_bound": 10.0},
}
MODELS = ("nominal", "uncertain")
#: What the table prints, with half a unit of its last digit: a run moving by more across its
#: start-perturbation ensemble is chaotic and printed as its median (ranges below the table).
PRINTED = {"C_f_mm": 5e-5, "final_error_mm": 5e-5, "max_abs_coefficient_V": 5e-3,
           "max_abs_voltage_command_V": 0.05, "voltage_variation_V_per_s": 0.5,
           "max_saturation_fraction": 5e-4}


def record(run: scenarios.Run, result: SimulationResult) -> dict:
    """The run's row (:func:`lcp_control.experiment.scenarios.record`), with the saturated
    fraction of its worst joint, ``max_saturation_fraction`` [1]."""
    row = scenarios.record(run, result)
    return {**row, "max_saturation_fraction": max(row["saturation_fraction"])}


def runs(duration: float = DURATION) -> list[tuple[str, str, scenarios.Run]]:
    robot = load_robot("scara")
    out = []
    for label, changes in VARIANTS.items():
        experiment = lc.Experiment().replace({"sim.duration": duration, **changes})
        for model in MODELS:
            out.append((label, model,
                        scenarios.build_run(experiment.with_scenario(model), robot=robot)))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out/long_run"), help="output folder")
    parser.add_argument("--duration", type=float, default=DURATION,
                        help=f"run length [s] (default {DURATION:g}); the basis window is the run")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    duration = args.duration
    built = runs(duration)
    dt = built[0][2].experiment.sim.dt
    law = built[0][2].controller  # the paper's Legendre law: its γ [V²/m²] and λ [m²/s]
    results = simulate_loops([run.loop() for _, _, run in built], duration, dt, threads=2)
    # every run again from its start moved by 1e-15 … 1e-12 m (lcp_control.study.ensemble)
    perturbed = [(k, scenarios.build_run(run.experiment.replace({"start.offset": offset}),
                                         robot=run.robot))
                 for k, (_, model, run) in enumerate(built) for offset in START_OFFSETS_M[1:]]
    members = simulate_loops([run.loop() for _, run in perturbed], duration, dt, threads=2)
    ensembles: dict[int, list[dict]] = {}
    for (k, run), result in zip(perturbed, members, strict=True):
        ensembles.setdefault(k, []).append(record(run, result))
    rows = []
    for k, ((label, _, run), result) in enumerate(zip(built, results, strict=True)):
        drift = float(np.linalg.norm(result.coefficients[-1] - result.coefficients[0]))
        rows.append({"adaptation": label, **record(run, result),
                     "coefficient_drift_V": drift,
                     "sqrt_2_gamma_lambda_T_V": math.sqrt(2 * run.controller.gamma
                                                        * run.controller.lam * duration)})
        rows[-1]["ensemble"], rows[-1]["chaotic"] = summarise([rows[-1], *ensembles[k]],
                                                              PRINTED)
    write_json(args.out / "long_run.json", {"duration_s": duration, "rows": rows})

    fig, axes = plotting.subplots(1, 2, figsize=(11, 4), layout="constrained")
    for ax, model in zip(axes, MODELS, strict=True):
        for (label, m, _), result in zip(built, results, strict=True):
            if m != model:
                continue
            drift = np.linalg.norm(result.coefficients - result.coefficients[0], axis=1)
            ax.plot(result.t, drift, label=label)
        gamma, lam = law.gamma, law.lam
        t = results[0].t
        ax.plot(t, np.sqrt(2 * gamma * lam * t), "k:", label="√(2γλt)")
        ax.set(xlabel="t [s]", ylabel="‖P̂(t) − P̂(0)‖", yscale="log", ylim=(1e-3, None),
               title=f"{model} model, {duration:g} s")
        ax.grid(alpha=0.3)
        plotting.legend_outside(ax, fontsize=8)
    write_figure(args.out / "coefficients.png", fig)

    fig, axes = plotting.subplots(1, 2, figsize=(11, 4), layout="constrained")
    for ax, model in zip(axes, MODELS, strict=True):
        for (label, m, _), result in zip(built, results, strict=True):
            if m != model:
                continue
            per_second = int(round(1.0 / dt))
            windows = np.abs(result.voltage_command[:-1]).max(axis=1).reshape(-1, per_second)
            ax.plot(np.arange(windows.shape[0]) + 0.5, windows.max(axis=1), "-o", ms=3,
                    label=label)
        ax.axhline(40.0, color="red", ls=":", label="±40 V limit")
        ax.set(xlabel="t [s]", ylabel="max |v| commanded in each second [V]", yscale="log",
               title=f"{model} model")
        ax.grid(alpha=0.3)
        plotting.legend_outside(ax, fontsize=8)
    write_figure(args.out / "voltage.png", fig)

    columns = (
        ("adaptation", "<13", lambda r: r["adaptation"]),
        ("model", "<10", lambda r: r["scenario"]),
        ("C_f [mm]", ">10", lambda r: report.robust_cell(r, "C_f_mm", ".4f")),
        ("final [mm]", ">10", lambda r: report.robust_cell(r, "final_error_mm", ".4f")),
        ("max|P̂|", ">8", lambda r: report.robust_cell(r, "max_abs_coefficient_V", ".2f")),
        ("max|v| cmd [V]", ">14",
         lambda r: report.robust_cell(r, "max_abs_voltage_command_V", ".1f")),
        ("saturated", ">9", lambda r: report.robust_cell(r, "max_saturation_fraction", ".3f")),
        ("TV [V/s]", ">9", lambda r: report.robust_cell(r, "voltage_variation_V_per_s", ".0f")),
        ("‖P̂(T) − P̂(0)‖", ">14", lambda r: f"{r['coefficient_drift_V']:.2f}"),
    )
    print(report.table(rows, columns))
    chaotic = [r for r in rows if r["chaotic"]]
    if chaotic:
        ranges = (("adaptation (range)", "<18", lambda r: r["adaptation"]),
                  ("model", "<10", lambda r: r["scenario"]),
                  *((label, ">16", lambda r, key=key, spec=spec: report.range_cell(r, key, spec))
                    for label, key, spec in (
                        ("C_f [mm]", "C_f_mm", ".4f"), ("final [mm]", "final_error_mm", ".3f"),
                        ("max|P̂|", "max_abs_coefficient_V", ".2f"),
                        ("max|v| cmd [V]", "max_abs_voltage_command_V", ".1f"),
                        ("saturated", "max_saturation_fraction", ".3f"),
                        ("TV [V/s]", "voltage_variation_V_per_s", ".0f"))))
        print("\n" + report.table(chaotic, ranges).split("\n~")[0])
    print(f"√(2γλT) at T = {duration:g} s: {math.sqrt(2 * law.gamma * law.lam * duration):.2f}"
          f"; wrote long_run.json, coefficients.png and voltage.png to {args.out}/")


if __name__ == "__main__":
    main()
