"""Where does the default lie against the drift boundary? γ × λ maps for runs of 10, 20, 60 s.
===========================================================================================

Without leakage P̂ keeps integrating γ‖μ‖ξ while the error is not zero, so a longer run or a
larger γ drives η̂ up until u_r leaves its boundary layer and the drives saturate. This study
sweeps γ over 3·10⁴ × 10^(k/4), k = −6…6 (13 values, 950 to 9.5·10⁵) and λ over
10⁻⁴ × 10^(k/2), k = −4…4 (9 values, 10⁻⁶ to 10⁻²), so the default (γ = 3·10⁴, λ = 10⁻⁴) is a
grid point, for the nominal and the uncertain model of the SCARA, at three run lengths (the
basis window follows the run, as in the paper), through the study runner of ``lcp-bench``
(``lcp-bench --sizes 11 --scenarios nominal uncertain --duration T --sweep law.gamma=...
law.lam=...`` with these values).

Writes into ``--out``: ``T10/``, ``T20/``, ``T60/`` (each a study folder whose ``results.png``
holds the heat maps of C_f, saturated fraction, max ``|P̂|`` and chattering), ``boundary.png`` (the
saturation boundary of each run length on one γ × λ plane per scenario, the default ★), and
``maps.json`` (per run length and scenario: the default's C_f, saturation and max ``|P̂|``, and the
fraction of the map that saturates), and prints that summary.

::

    python examples/stability_maps.py --jobs 2

Not run in the gallery: its 702 runs (of 10, 20 and 60 s) take too long for a documentation build,
and no option of the script shortens them; its page shows the code only. Run it as above.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from lcp_control import Experiment, LcpError, study
from lcp_control.core.files import write_figure, write_json
from lcp_control.present import plots as plotting
from lcp_control.study import maps, report, sweeps

SWEEP = (("law.gamma", tuple(3e4 * 10 ** (k / 4) for k in range(-6, 7))),
         ("law.lam", tuple(1e-4 * 10 ** (k / 2) for k in range(-4, 5))))
#: The default of each swept field: the Legendre law's own γ [V²/m²] and λ [m²/s].
DEFAULT = {name: sweeps.default_value(name) for name, _ in SWEEP}
SCENARIOS = ("nominal", "uncertain")
DURATIONS = (10.0, 20.0, 60.0)


def run_map(duration: float, out: Path, jobs: int, force: bool) -> study.StudyResult:
    plan = study.plan_study(Experiment().replace({"sim.duration": duration}), [11], SCENARIOS,
                            sweep=SWEEP)
    return study.run_study(plan, out, jobs=jobs, force=force,
                           command=[Path(__file__).name, *sys.argv[1:]])


def summary(results: dict[float, study.StudyResult]) -> list[dict]:
    out = []
    for duration, result in results.items():
        for scenario in SCENARIOS:
            rows = [r for r in result.rows if r["scenario"] == scenario]
            [here] = [r for r in rows if all(r[k] == v for k, v in DEFAULT.items())]
            saturated = [max(r["saturation_fraction"]) > 0 for r in rows]
            out.append({
                "duration_s": duration, "scenario": scenario,
                "default_C_f_mm": here["C_f_mm"],
                "default_saturated_fraction": max(here["saturation_fraction"]),
                "default_max_abs_coefficient_V": here["max_abs_coefficient_V"],
                "map_fraction_saturating": sum(saturated) / len(saturated),
                "best_C_f_mm": min(r["C_f_mm"] for r in rows),
            })
    return out


def plot_boundaries(results: dict[float, study.StudyResult]):
    (fx, vx), (fy, vy) = SWEEP
    fig, axes = plotting.subplots(1, len(SCENARIOS), figsize=(6 * len(SCENARIOS), 4.5),
                             layout="constrained", squeeze=False)
    colors = {10.0: "tab:blue", 20.0: "tab:orange", 60.0: "tab:red"}
    for ax, scenario in zip(axes[0], SCENARIOS, strict=True):
        for duration, result in results.items():
            saturated = maps.grid(result.rows, scenario, (fx, fy), (vx, vy), "saturation") > 0
            if saturated.any() and not saturated.all():
                ax.contour(saturated.astype(float), levels=[0.5], colors=colors[duration])
            ax.plot([], [], color=colors[duration], label=f"T = {duration:g} s")
        px = maps.position(DEFAULT[fx], vx)
        py = maps.position(DEFAULT[fy], vy)
        ax.plot(px, py, "*", color="black", ms=14, label="default")
        ax.set_xticks(range(len(vx)), [f"{v:.2g}" for v in vx], rotation=45, fontsize=7)
        ax.set_yticks(range(len(vy)), [f"{v:.2g}" for v in vy], fontsize=7)
        ax.set(xlabel="γ", ylabel="λ", xlim=(-0.5, len(vx) - 0.5), ylim=(-0.5, len(vy) - 0.5),
               title=f"{scenario}: saturation starts right of / below each line")
        plotting.legend_outside(ax, fontsize=8)
        ax.grid(alpha=0.2)
    return fig


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out/maps"), help="output folder")
    parser.add_argument("--jobs", type=int, default=1, help="local processes")
    parser.add_argument("--force", action="store_true", help="redo the runs finished in --out")
    args = parser.parse_args()
    try:
        results = {T: run_map(T, args.out / f"T{T:g}", args.jobs, args.force) for T in DURATIONS}
    except LcpError as exc:
        sys.exit(f"{parser.prog}: error: {exc}")
    rows = summary(results)
    write_json(args.out / "maps.json", {"sweep": {k: list(v) for k, v in SWEEP}, "rows": rows})
    write_figure(args.out / "boundary.png", plot_boundaries(results))
    columns = (
        ("T [s]", ">5", lambda r: f"{r['duration_s']:g}"),
        ("scenario", "<10", lambda r: r["scenario"]),
        ("default C_f [mm]", ">16", lambda r: f"{r['default_C_f_mm']:.4f}"),
        ("saturated", ">9", lambda r: f"{r['default_saturated_fraction']:.3f}"),
        ("max|P̂|", ">8", lambda r: f"{r['default_max_abs_coefficient_V']:.2f}"),
        ("map saturating", ">14", lambda r: f"{r['map_fraction_saturating']:.2f}"),
        ("best C_f [mm]", ">13", lambda r: f"{r['best_C_f_mm']:.4f}"),
    )
    print(report.table(rows, columns))
    runs = sum(r.simulated for r in results.values())
    print(f"{runs} runs simulated; wrote T10/ T20/ T60/, boundary.png and maps.json to "
          f"{args.out}/")


if __name__ == "__main__":
    main()
