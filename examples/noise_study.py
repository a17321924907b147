"""Does needing less feedback matter? The SCARA's three laws under current-sensor noise.
=====================================================================================

The paper's argument: the conventional robust law needs I_a, İ_a and Ẋ, which are "overwhelmed
by noise" in practice, while the Legendre law needs X and q only. This study puts it to the
test on the shipped SCARA, through the study runner of ``lcp-bench``:

* controllers: the Legendre law (feedback X, q), u_r = 0 (X, q) and the conventional law of
  eq. (8) (X, q, Ẋ, I_a, İ_a), each with the exact and the uncertain nominal model
  (Ĵ = 0.5 J, K̂_r = 0.25 K_r): the six scenarios of :mod:`lcp_control.experiment.scenarios`;
* digital control at 1 kHz with zero-order hold, RK4 at dt = 0.5 ms; Ẋ and İ_a by a dirty
  derivative s/(τs + 1), τ = 2 ms, of the *measured* X and I_a (never the plant's own);
* white noise on the measured currents, σ_I ∈ {0, 0.01, 0.03, 0.1, 0.3, 1} A, five noise
  seeds each; with one seed every controller sees the same noise (X and q are exact).

Writes into ``--out``: the study's files (``runs/``, ``results.csv/json``), ``noise_study.json``
(one row per run: controller, model, noise, rate, seed, C_f, max ``|v|``, chattering index,
saturation), ``cost_vs_noise.png`` (C_f against σ_I), ``voltage_vs_noise.png`` (RMS voltage and
the chattering index against σ_I) and ``worst_voltage.png`` (the voltages of the worst case:
the noisy run whose C_f grew most against its controller without noise), and prints the
table of medians.

::

    python examples/noise_study.py --jobs 2          # 180 runs into ./out/noise

Gallery run: ``python examples/noise_study.py --seeds 1 --out DIR``
(the documentation build's own run: one noise seed instead of five: 36 runs; ``DIR`` is a fresh
folder of the build).
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

from lcp_control import Experiment, LcpError, study
from lcp_control.core.files import write_figure, write_json
from lcp_control.experiment import scenarios
from lcp_control.experiment.definition import result_units
from lcp_control.present import plots as plotting
from lcp_control.study import report

LEVELS = (0.0, 0.01, 0.03, 0.1, 0.3, 1.0)
#: (scenario, law with its feedback, model) of the six controllers of the grid.
CONTROLLERS = tuple((scenario, f"{law} ({feedback})", model)
                    for scenario, law, feedback, model in scenarios.GRID)
#: The swept fields: σ_I [A] of the measured currents, and the seed of the noise.
NOISE, SEED = "sensing.i.noise", "sensing.seed"


def noise_experiment() -> Experiment:
    """The paper's experiment, made digital: 1 kHz, dt = 0.5 ms, dirty-derivative
    estimates."""
    return Experiment().replace({"sampling.rate": 1000.0, "sim.dt": 5e-4,
                                 "sensing.estimator": "dirty", "sensing.tau": 2e-3})


def plan(levels=LEVELS, seeds: int = 5) -> study.StudyPlan:
    sweep = ((NOISE, tuple(levels)), (SEED, tuple(range(seeds))))
    return study.plan_study(noise_experiment(), [11], [c for c, _, _ in CONTROLLERS],
                            sweep=sweep)


def condensed(rows: list[dict]) -> list[dict]:
    """One row per run with what the study compares (lengths in mm, voltages in V)."""
    names = {scenario: (law, model) for scenario, law, model in CONTROLLERS}
    out = []
    for row in rows:
        law, model = names[row["scenario"]]
        sensing = row["sensing"]
        out.append({
            "controller": law, "model": model, "scenario": row["scenario"],
            "feedback": row["feedback"],
            "current_noise_A": row[NOISE],
            "position_noise_m": sensing["sensors"]["x"]["noise"],
            "joint_noise_rad": sensing["sensors"]["q"]["noise"],
            "rate_Hz": sensing["rate"], "estimator": sensing["estimator"],
            "tau_s": sensing["tau"], "seed": row[SEED],
            "C_f_mm": row["C_f_mm"], "max_abs_voltage_V": row["max_abs_voltage_V"],
            "max_abs_voltage_command_V": row["max_abs_voltage_command_V"],
            "rms_voltage_V": row["rms_voltage_V"],
            "chattering_V_per_s": row["voltage_variation_V_per_s"],
            "voltage_above_50Hz_rms_V": row["voltage_hf_rms_V"],
            "saturation_fraction": max(row["saturation_fraction"]),
            "diverged": row["diverged"],
        })
    return out


def medians(runs: list[dict], key: str) -> dict[tuple[str, float], tuple[float, float, float]]:
    """(scenario, σ_I) → (median, min, max) of ``key`` over the seeds."""
    groups: dict[tuple[str, float], list[float]] = {}
    for r in runs:
        groups.setdefault((r["scenario"], r["current_noise_A"]), []).append(r[key])
    return {k: (statistics.median(v), min(v), max(v)) for k, v in groups.items()}


def plot_against_noise(runs: list[dict], keys: list[tuple[str, str]], title: str):
    fig, axes = plotting.subplots(1, len(keys), figsize=(6 * len(keys), 4.2), layout="constrained",
                             squeeze=False)
    levels = sorted({r["current_noise_A"] for r in runs})
    x = range(len(levels))
    for ax, (key, label) in zip(axes[0], keys, strict=True):
        stats = medians(runs, key)
        for scenario, law, model in CONTROLLERS:
            mid = [stats[(scenario, s)][0] for s in levels]
            low = [stats[(scenario, s)][0] - stats[(scenario, s)][1] for s in levels]
            high = [stats[(scenario, s)][2] - stats[(scenario, s)][0] for s in levels]
            ax.errorbar(x, mid, yerr=[low, high], capsize=3, marker="o",
                        linestyle="-" if model == "exact" else "--", label=f"{law}, {model}")
        ax.set_xticks(list(x), [f"{s:g}" for s in levels])
        ax.set(xlabel="current noise σ_I [A]", ylabel=label, yscale="log")
        ax.grid(alpha=0.3)
    plotting.legend_outside(fig, fontsize=7)
    fig.suptitle(f"{title}\nmedian over seeds, bars: min–max", fontsize=10)
    return fig


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out/noise"), help="output folder")
    parser.add_argument("--jobs", type=int, default=1, help="local processes")
    parser.add_argument("--seeds", type=int, default=5, help="noise seeds per level")
    parser.add_argument("--force", action="store_true", help="redo the runs finished in --out")
    args = parser.parse_args()
    try:
        run(args)
    except LcpError as exc:
        sys.exit(f"{parser.prog}: error: {exc}")


def run(args: argparse.Namespace) -> None:
    the_plan = plan(seeds=args.seeds)
    result = study.run_study(the_plan, args.out, jobs=args.jobs, force=args.force,
                             command=[Path(__file__).name, *sys.argv[1:]])
    runs = condensed(result.rows)
    write_json(args.out / "noise_study.json", {
        "units": result_units(),
        "experiment": the_plan.experiment.to_data(), "levels_A": list(LEVELS), "runs": runs})
    write_figure(args.out / "cost_vs_noise.png", plot_against_noise(
        runs, [("C_f_mm", "C_f [mm]")], "C_f against current noise, 1 kHz"))
    write_figure(args.out / "voltage_vs_noise.png", plot_against_noise(
        runs, [("rms_voltage_V", "RMS voltage [V]"),
               ("chattering_V_per_s", "total variation of v [V/s]")],
        "Voltage and chattering against current noise"))
    worst = worst_case(result.rows)
    worst_run = study.simulate_row(the_plan, worst)
    write_figure(args.out / "worst_voltage.png", plotting.plot_voltage(
        worst_run, names=the_plan.robot.dof_names,
        title=f"Worst case: {worst['scenario']}, σ_I = {worst[NOISE]:g} A, "
              f"seed {worst[SEED]} (C_f = {worst['C_f_mm']:.3f} mm)"))
    print(table_of_medians(runs))
    print(f"{result.simulated} runs simulated, {result.reused} reused, {result.wall_s:.1f} s; "
          f"wrote noise_study.json and three figures to {args.out}/")


def worst_case(rows: list[dict]) -> dict:
    """The noisy run whose C_f grew most against the same controller without noise."""
    clean = {row["scenario"]: row["C_f_mm"] for row in rows if row[NOISE] == 0}
    noisy = [row for row in rows if row[NOISE] > 0]
    return max(noisy, key=lambda row: row["C_f_mm"] / clean[row["scenario"]])


def table_of_medians(runs: list[dict]) -> str:
    """C_f, RMS voltage and chattering (medians over seeds) per controller and noise level."""
    cost, rms, tv = (medians(runs, k) for k in ("C_f_mm", "rms_voltage_V",
                                                  "chattering_V_per_s"))
    sat = medians(runs, "saturation_fraction")
    rows = [{"scenario": s, "sigma": level, "C_f": cost[(s, level)][0],
             "C_f_max": cost[(s, level)][2], "rms": rms[(s, level)][0],
             "tv": tv[(s, level)][0], "sat": sat[(s, level)][0]}
            for s, _, _ in CONTROLLERS for level in sorted({r["current_noise_A"] for r in runs})]
    columns = (
        ("scenario", "<22", lambda r: r["scenario"]),
        ("σ_I [A]", ">7", lambda r: f"{r['sigma']:g}"),
        ("C_f [mm]", ">9", lambda r: f"{r['C_f']:.4f}"),
        ("worst", ">8", lambda r: f"{r['C_f_max']:.4f}"),
        ("v_rms [V]", ">9", lambda r: f"{r['rms']:.3f}"),
        ("TV [V/s]", ">9", lambda r: f"{r['tv']:.0f}"),
        ("saturated", ">9", lambda r: f"{r['sat']:.3f}"),
    )
    return report.table(rows, columns) + "\nmedians over the seeds; worst: largest C_f"


if __name__ == "__main__":
    main()
