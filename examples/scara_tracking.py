"""Reproduce the paper's SCARA study: Legendre robust task-space voltage control.
==============================================================================

Runs, through the study runner of ``lcp-bench``, the nominal law with 11, 13, 15, 17 and 19
Legendre terms, and the grid {exact, uncertain model (Ĵ = 0.5 J, K̂_r = 0.25 K_r)} × {Legendre
law, u_r = 0, conventional robust law with the known bound of eq. (8)}; writes the paper's
figures (Fig. 5–6 also for u_r = 0 and the conventional law on the uncertain model),
``summary.json``, an HTML snapshot of the nominal run and the study's own files (``runs/``,
``results.csv/json/png``), and prints the table.

::

    python examples/scara_tracking.py            # writes to ./out/scara
    python examples/scara_tracking.py --out DIR  # a second run reuses the finished runs
    python examples/scara_tracking.py --force    # simulate every run again

Gallery run: ``python examples/scara_tracking.py --out DIR``
(the documentation build's own run: the whole study; ``DIR`` is a fresh folder of the build).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from lcp_control import Experiment, LcpError, study
from lcp_control.experiment import scenarios
from lcp_control.present import viewer
from lcp_control.study import report

NOMINAL, UNCERTAIN, CONVENTIONAL = "nominal-legendre-11", "uncertain-legendre-11", "conventional"
UNCERTAIN_OTHERS = {"uncertain_no_robust": "uncertain-no-robust",
                    "uncertain_conventional": "uncertain-conventional"}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out/scara"), help="output folder")
    parser.add_argument("--force", action="store_true", help="redo the runs finished in --out")
    args = parser.parse_args()
    try:
        run_paper_study(args)
    except LcpError as exc:  # e.g. --out locked by a running study: a message, no traceback
        sys.exit(f"{parser.prog}: error: {exc}")


def run_paper_study(args: argparse.Namespace) -> None:
    experiment = Experiment()
    plan = study.plan_runs(experiment, scenarios.paper_study())
    # ensemble=True: the chaotic cell (uncertain model, conventional law) is reported as the
    # median and range over starts moved by ≤ 1e-12 m, not as one run's digits
    result = study.run_study(plan, args.out, force=args.force, ensemble=True,
                             command=[Path(__file__).name, *sys.argv[1:]])

    # The figures need the runs' arrays, which the study's files do not keep: simulate those
    # runs again (deterministic: the same runs, sample for sample).
    rows = {row["name"]: row for row in result.rows}
    results = {name: study.simulate_row(plan, rows[name])
               for name in (NOMINAL, UNCERTAIN, CONVENTIONAL, *UNCERTAIN_OTHERS.values())}
    report.write_figures(results, args.out, dof_names=plan.robot.dof_names, nominal=NOMINAL,
                         uncertain=UNCERTAIN, conventional=CONVENTIONAL,
                         uncertain_others=UNCERTAIN_OTHERS)
    report.write_json(args.out / "summary.json",
                      report.summary(experiment, result.rows, wall_total_s=result.wall_s))
    page = viewer.write_html(plan.robot, results[NOMINAL], args.out / "scara_nominal.html")

    print(report.study_table(result))
    uncertain = results[UNCERTAIN]
    k = int(np.argmax(uncertain.error))
    nominal = results[NOMINAL]
    current_rms = np.sqrt(np.mean(nominal.current**2, axis=0))
    print(f"\n{UNCERTAIN}: the error peaks at {1e3 * uncertain.error[k]:.2f} mm at "
          f"t = {uncertain.t[k]:.2f} s")
    print(f"{NOMINAL}: |I_a| at most {np.max(np.abs(nominal.current)):.3f} A, RMS per motor "
          + " / ".join(f"{c:.3f}" for c in current_rms) + " A")
    print(f"\n{report.COST_DEFINITION}")
    print(f"wrote figures, summary.json, {page.name} and results.csv/json/png to {args.out}/")


if __name__ == "__main__":
    main()
