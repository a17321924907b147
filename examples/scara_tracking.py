"""Reproduce the paper's SCARA study: Legendre robust task-space voltage control.

Runs the nominal law with 11, 13, 15, 17 and 19 Legendre terms, the uncertain case
(Ĵ = 0.5 J, K̂_r = 0.25 K_r), the law without its robust term (u_r = 0) and the conventional
robust law with the known bound of eq. (8); writes the paper's figures, ``summary.json`` and an
HTML snapshot of the nominal run, and prints the table.

    python examples/scara_tracking.py            # writes to ./out/scara
    python examples/scara_tracking.py --out DIR
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from lcp_control import report, scenarios, viewer


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out/scara"), help="output folder")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)

    setup = scenarios.Setup()
    start = time.perf_counter()
    runs, results, rows = {}, {}, []
    for scenario, terms in scenarios.paper_study():
        run = scenarios.build_run(setup, scenario, terms=terms)
        runs[run.name], results[run.name] = run, run.simulate()
        rows.append(scenarios.record(run, results[run.name]))
    wall = time.perf_counter() - start

    nominal = "nominal-legendre-11"
    robot = runs[nominal].robot
    report.write_figures(results, args.out, dof_names=robot.dof_names, nominal=nominal,
                         uncertain="uncertain-legendre-11", conventional="conventional")
    report.write_json(args.out / "summary.json", report.summary(setup, rows, wall_s_total=wall))
    page = viewer.write_html(robot, results[nominal], args.out / "scara_nominal.html")

    print(report.table(rows))
    print(f"\n{report.COST_DEFINITION}")
    print(f"simulated {len(rows)} runs in {wall:.1f} s; wrote figures, summary.json and "
          f"{page.name} to {args.out}/")


if __name__ == "__main__":
    main()
