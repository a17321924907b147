"""The same Legendre law on an arm of example-robot-data (or any URDF): a circle it can follow.
============================================================================================

::

    python examples/arm_tracking.py --robot ur5      # writes to ./out/ur5
    python examples/arm_tracking.py --robot panda --out DIR
    python examples/arm_tracking.py --robot path/to/arm.urdf --tip tool0
    python examples/arm_tracking.py --robot tests/robots/planar2.urdf   # axes xy inferred
    python examples/arm_tracking.py --robot double_pendulum   # CAD limits, tip off joint 2's axis
    python examples/arm_tracking.py --robot ur5 --q0 0 -1 1.5 -0.5 1.57 0 --radius 0.03 --plane xz

A URDF's CAD placeholder limits (all four values 0) are read as none, and a default tip frame on
its last joint's axis moves to a frame of the same body off it; each says so in one warning
(``load_robot``). Start pose, controlled axes, plane and radius are the ones given, else the
first candidate that the arm reaches and its motors can drive (``scenarios.arm_placement``; a
planar arm such as a double pendulum controls the two axes of its plane); the choice is printed
and recorded in ``summary.json`` under "placement". Runs the nominal law, the uncertain case
(Ĵ = 0.5 J, K̂_r = 0.25 K_r) and u_r = 0, writes the figures, ``summary.json`` and an HTML
snapshot, and prints the table, through the study runner of ``lcp-bench`` (the folder also
holds ``runs/`` and ``results.*``; a second run reuses the finished runs, ``--force`` redoes them).

Gallery run: ``python examples/arm_tracking.py --robot ur5 --out DIR``
(the documentation build's own run: the whole study on the UR5; ``DIR`` is a fresh folder of the
build).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from lcp_control import LcpError, RobotDescriptionError, load_robot, study
from lcp_control.experiment import scenarios
from lcp_control.present import viewer
from lcp_control.study import report
from lcp_control.study.plan import DEFAULT_TERMS

#: The option of each placed field (:func:`lcp_control.experiment.arms.arm_placement`).
PLACED = {"axes": "robot.axes", "plane": "path.plane", "radius": "path.radius"}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", default="ur5", help="example-robot-data name or URDF path")
    parser.add_argument("--tip", default=None, help="task frame (default: the end effector)")
    parser.add_argument("--axes", default=None,
                        help="controlled task axes, e.g. xz (default: all the arm moves in)")
    parser.add_argument("--plane", default=None,
                        help="plane of the circle, e.g. xz (default: the first that fits)")
    parser.add_argument("--q0", type=float, nargs="+", default=None, metavar="Q",
                        help="start configuration, nq values [rad, m] (default: searched)")
    parser.add_argument("--radius", type=float, default=None,
                        help="radius of the circle [m] (default: 0.05, else 0.02 or 0.01)")
    parser.add_argument("--out", type=Path, default=None, help="output folder (./out/<robot>)")
    parser.add_argument("--force", action="store_true", help="redo the runs finished in --out")
    args = parser.parse_args()
    try:
        run_arm(args)
    except LcpError as exc:  # bad robot, frame, axes, path: a message, not a traceback
        sys.exit(f"{parser.prog}: error: {exc}")


def run_arm(args: argparse.Namespace) -> None:
    explicit = {field: v for option, field in PLACED.items()
                if (v := getattr(args, option)) is not None}
    experiment, placement = scenarios.arm_placement(load_robot(args.robot, args.tip), args.q0,
                                                    changes=explicit)
    robot = placement.robot
    print(f"{robot}: {placement}")
    out = args.out or Path("out") / Path(str(args.robot)).stem
    # the study runner of lcp-bench: resumable runs, the same rows and table
    terms = experiment.law.parameters.get("terms", DEFAULT_TERMS)
    cells = [(scenario, terms) for scenario in ("nominal", "uncertain", "no-robust")]
    plan = study.plan_runs(experiment, cells, robot=robot)
    result = study.run_study(plan, out, force=args.force,
                             command=[Path(__file__).name, *sys.argv[1:]])
    # the figures need arrays, which the study's files do not keep: simulate those two again
    by_name = {row["name"]: row for row in result.rows}
    nominal, uncertain = "nominal-legendre-11", "uncertain-legendre-11"
    results = {name: study.simulate_row(plan, by_name[name]) for name in (nominal, uncertain)}
    report.write_figures(results, out, dof_names=robot.dof_names, nominal=nominal,
                         uncertain=uncertain, plane=experiment.path.plane)
    report.write_json(out / "summary.json", report.summary(
        experiment, result.rows, wall_total_s=result.wall_s, placement=placement.describe()))
    try:
        page = viewer.write_html(robot, results[nominal], out / f"{robot.name}_nominal.html")
        wrote = f"figures, summary.json and {page.name}"
    except RobotDescriptionError as exc:  # a mesh the viewer cannot show: the runs still count
        wrote = f"figures and summary.json (no 3-D page: {exc})"

    print(report.study_table(result))
    print(f"wrote {wrote} and results.csv/json/png to {out}/")


if __name__ == "__main__":
    main()
