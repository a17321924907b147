"""Reproduce the paper's SCARA study: Legendre robust task-space voltage control.

Runs the nominal law with 11, 13, 15, 17 and 19 Legendre terms, the uncertain case
(Ĵ = 0.5 J, K̂_r = 0.25 K_r), the law without its robust term (u_r = 0) and the conventional
robust law with the known bound, then writes the paper's figures, ``summary.json`` and an
HTML snapshot, and prints the table.

    python examples/scara_tracking.py            # writes to ./out/scara
    python examples/scara_tracking.py --out DIR
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from lcp_control import plotting, scenarios
from lcp_control.metrics import COST_DEFINITION


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out/scara"), help="output folder")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)

    setup = scenarios.Setup()
    start = time.perf_counter()
    runs, results = {}, {}
    for scenario, terms in scenarios.paper_study():
        run = scenarios.build_run(setup, scenario, terms=terms)
        runs[run.name], results[run.name] = run, run.simulate()
    rows = [scenarios.record(runs[name], results[name]) for name in runs]
    total = time.perf_counter() - start

    nominal, uncertain = results["nominal-legendre-11"], results["uncertain-legendre-11"]
    names = runs["nominal-legendre-11"].robot.dof_names
    out = args.out
    plotting.save(plotting.plot_plane(nominal, title="Fig. 1 – tracking in the xy plane"),
                  out / "fig1_xy_tracking.png")
    plotting.save(plotting.plot_error(nominal, title="Fig. 2 – task-space tracking error"),
                  out / "fig2_error.png")
    plotting.save(plotting.plot_voltage(nominal, names=names, title="Fig. 3 – motor voltages"),
                  out / "fig3_voltage.png")
    plotting.save(plotting.plot_coefficients(nominal, title="Fig. 4 – Legendre coefficients"),
                  out / "fig4_coefficients.png")
    plotting.save(plotting.plot_error(uncertain, title="Fig. 5 – error, Ĵ = 0.5 J, K̂r = 0.25 Kr"),
                  out / "fig5_error_uncertain.png")
    plotting.save(plotting.plot_voltage(uncertain, names=names,
                                        title="Fig. 6 – voltages, Ĵ = 0.5 J, K̂r = 0.25 Kr"),
                  out / "fig6_voltage_uncertain.png")
    plotting.save(plotting.plot_bounds({"η̂ nominal (Legendre, 11)": nominal,
                                        "η̂ uncertain (Legendre, 11)": uncertain,
                                        "η conventional, eq. (8)": results["conventional"]}),
                  out / "fig7_bounds.png")

    summary = {
        "cost_definition": COST_DEFINITION,
        "parameters": setup.to_dict(),
        "runs": [{k: v for k, v in row.items() if k != "controller_parameters"}
                 | {"controller_parameters": row["controller_parameters"]} for row in rows],
        "wall_s_total": total,
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2))

    try:
        from lcp_control import viewer
    except ImportError:  # the viewer needs meshcat; figures and numbers do not
        viewer = None
    if viewer is not None:
        viewer.write_html(runs["nominal-legendre-11"].robot, nominal, out / "scara_nominal.html")

    header = (f"{'run':24s} {'feedback':22s} {'C_f [mm]':>9s} {'IAE [mm·s]':>11s} "
              f"{'RMS [mm]':>9s} {'max|v| [V]':>10s} {'final [mm]':>10s} {'wall [s]':>8s}")
    print(header)
    print("-" * len(header))
    for row in rows:
        print(f"{row['name']:24s} {','.join(row['feedback']):22s} {row['C_f']:9.4f} "
              f"{row['iae'] * 1e3:11.4f} {row['rms'] * 1e3:9.4f} {row['max_abs_voltage']:10.2f} "
              f"{row['final_error'] * 1e3:10.4f} {row['wall_s']:8.2f}")
    print(f"\nC_f: {COST_DEFINITION}")
    print(f"wrote figures, summary.json to {out}/ in {total:.1f} s")


if __name__ == "__main__":
    main()
