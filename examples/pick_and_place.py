"""A pick-and-place cycle on the SCARA: the grid of laws on a waypoint path with a payload.
========================================================================================

The tip approaches the pick point from above, descends, waits while a payload the controllers
do not know is picked up (``plant.payload.mass`` at ``plant.payload.time``, the middle of the
wait), lifts, moves over and descends to the place point, where it waits again. Each leg is a
straight, rest-to-rest segment timed from a speed and an acceleration limit
(:class:`lcp_control.paths.curves.Waypoints`), given to the study as the text of
``path.shape``, so the same path runs in ``lcp-bench --set path.shape='...'``. Runs the six
scenarios {exact, uncertain model} × {Legendre law, u_r = 0, conventional law} through the study
runner of ``lcp-bench``; writes the figures (Fig. 1 in 3-D), ``summary.json`` and the study's
files, and prints the schedule and the table.

::

    python examples/pick_and_place.py                  # writes to ./out/pick_and_place
    python examples/pick_and_place.py --payload 1.0 --out DIR

Gallery run: ``python examples/pick_and_place.py --out DIR``
(the documentation build's own run: the whole study; ``DIR`` is a fresh folder of the build).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from lcp_control import Experiment, LcpError, Waypoints, format_path, study
from lcp_control.experiment import scenarios
from lcp_control.study import report
from lcp_control.study.plan import DEFAULT_TERMS

#: The cycle [m, world frame] and the wait at each point [s]; the pick is the third point.
CYCLE = (
    ("start", (0.55, 0.15, 0.42), 0.0),
    ("above pick", (0.40, 0.35, 0.42), 0.0),
    ("pick", (0.40, 0.35, 0.32), 0.6),
    ("lifted", (0.40, 0.35, 0.42), 0.0),
    ("above place", (0.50, -0.10, 0.42), 0.0),
    ("place", (0.50, -0.10, 0.32), 0.6),
)
PICK = 2
#: Speed [m/s] and acceleration [m/s²] limits of every leg; the run lasts this long [s] after
#: the cycle ends.
SPEED, ACCELERATION, HOLD = 0.2, 1.0, 0.5
NOMINAL, UNCERTAIN, CONVENTIONAL = "nominal-legendre-11", "uncertain-legendre-11", "conventional"


def cycle_path() -> Waypoints:
    """The waypoint path of :data:`CYCLE`."""
    return Waypoints([point for _, point, _ in CYCLE], v_max=SPEED, a_max=ACCELERATION,
                     dwell=[wait for _, _, wait in CYCLE])


def command_line() -> argparse.ArgumentParser:
    """The example's options: the payload [kg], the output folder, --force."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--payload", type=float, default=0.5, help="payload picked up [kg]")
    parser.add_argument("--out", type=Path, default=Path("out/pick_and_place"),
                        help="output folder")
    parser.add_argument("--force", action="store_true", help="redo the runs finished in --out")
    return parser


def main() -> None:
    parser = command_line()
    args = parser.parse_args()
    try:  # a bad payload or a locked --out: one line, no traceback
        run_cycle(args.payload, args.out, force=args.force)
    except LcpError as exc:
        parser.exit(1, f"{parser.prog}: error: {exc}\n")


def run_cycle(payload: float, out: Path, *, force: bool = False) -> None:
    """The six scenarios on the cycle with ``payload`` [kg], into the folder ``out``."""
    path = cycle_path()
    pick_time = float(path.arrival_times[PICK] + path.dwell[PICK] / 2)
    experiment = Experiment().replace({
        "path.shape": format_path(path), "sim.duration": math.ceil(path.end_time + HOLD),
        "plant.payload.mass": payload, "plant.payload.time": pick_time})
    plan = study.plan_runs(experiment, [(s, DEFAULT_TERMS) for s in scenarios.SCENARIOS])
    # ensemble=True: a chattering cell is reported as its median and range over starts moved
    # by ≤ 1e-12 m (lcp_control.study.ensemble)
    result = study.run_study(plan, out, force=force, ensemble=True,
                             command=[Path(__file__).name, *sys.argv[1:]])

    # the figures need the runs' arrays, which the study's files do not keep: simulate again
    rows = {row["name"]: row for row in result.rows}
    results = {name: study.simulate_row(plan, rows[name])
               for name in (NOMINAL, UNCERTAIN, CONVENTIONAL)}
    figures = report.write_figures(results, out, dof_names=plan.robot.dof_names,
                                   nominal=NOMINAL, uncertain=UNCERTAIN,
                                   conventional=CONVENTIONAL)
    report.write_json(out / "summary.json",
                      report.summary(experiment, result.rows, wall_total_s=result.wall_s))

    print(f"path: {experiment.path.shape}")
    print(f"{'phase':<12} {'point [m]':<20} {'arrives [s]':>11} {'waits [s]':>9}")
    for (name, point, wait), arrival in zip(CYCLE, path.arrival_times, strict=True):
        print(f"{name:<12} {str(point):<20} {arrival:>11.3f} {wait:>9.1f}")
    print(f"payload {payload:g} kg picked up at t = {pick_time:.3f} s; run "
          f"{experiment.sim.duration:g} s\n")
    print(report.study_table(result))
    print(f"\nwrote {', '.join(f.name for f in figures)}, summary.json and "
          f"results.csv/json/png to {out}/")


if __name__ == "__main__":
    main()
