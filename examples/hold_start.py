"""The start of a run under gravity: from zero current (the paper's) or held and settled.
======================================================================================

::

    python examples/hold_start.py                    # every arm of the docs' arm table
    python examples/hold_start.py --robots ur5 panda --duration 10

For each arm of example-robot-data that loads with ≥ 2 degrees of freedom, the experiment of
:func:`lcp_control.experiment.arms.arm_experiment` (the arm table of the docs: a 5 cm circle
about the tip's start, 10 s, the Legendre law) runs twice: with ``start.current = "zero"``
(I_a(0) = 0, the arm sags under gravity until the law catches it) and ``"hold"`` (the loop
settles on X_d(0) for ``start.settle`` seconds first, from the holding current). Prints, per
arm, the peak task error over the first 0.1 s and C_f both ways, then their ratios' median and
range.

Gallery run: ``python examples/hold_start.py --robots ur5 panda --duration 2``
(the documentation build's own run: two arms instead of every arm of the table, 2 s runs instead of
10 s).
"""

from __future__ import annotations

import argparse
import statistics
import warnings

import numpy as np

from lcp_control import LcpError, load_robot, simulate_batch
from lcp_control.experiment.arms import arm_experiment
from lcp_control.model.loading import example_robots

#: The first part of a run whose peak task error the table reports [s].
EARLY = 0.1


def early_peak(result) -> float:
    """The largest task error [mm] over t ≤ :data:`EARLY` s."""
    error = np.linalg.norm(result.xd - result.x, axis=1)
    return float(1e3 * error[result.t <= EARLY].max())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", nargs="+", default=None, metavar="NAME",
                        help="arms by name (default: every arm that loads with ≥ 2 DOF)")
    parser.add_argument("--duration", type=float, default=10.0, help="run length [s]")
    parser.add_argument("--settle", type=float, default=None,
                        help="start.settle [s] of the hold start (default: the experiment's)")
    args = parser.parse_args()
    if args.robots:
        names = args.robots
    else:  # one name per file, the shortest (as examples/arm_survey.py lists them)
        by_file: dict = {}
        for name, path in sorted(example_robots().items(), key=lambda item: -len(item[0])):
            by_file[path.resolve()] = name
        names = sorted(by_file.values())
    print(f"{'arm':32s} {'peak 0-0.1 s [mm]: zero':>24s} {'hold':>8s} {'ratio':>7s}   "
          f"{'C_f [mm]: zero':>15s} {'hold':>8s}")
    ratios, costs = [], []
    for name in names:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                robot = load_robot(name)
            except LcpError:
                continue
        if robot.nv < 2:
            continue
        try:
            zero = arm_experiment(robot, changes={"sim.duration": args.duration})
        except LcpError as error:
            print(f"{name:32s} no placement: {str(error).splitlines()[0][:80]}")
            continue
        hold = zero.replace({"start.current": "hold"} | (
            {} if args.settle is None else {"start.settle": args.settle}))
        try:
            runs = simulate_batch([zero, hold], robot=robot)
        except LcpError as error:
            print(f"{name:32s} refused: {str(error).splitlines()[0][:80]}")
            continue
        peaks = [early_peak(r) for r in runs]
        cost = [r.metrics()["C_f_mm"] for r in runs]
        ratio = peaks[0] / peaks[1]
        ratios.append(ratio)
        costs.append(cost[0] / cost[1])
        print(f"{name:32s} {peaks[0]:24.3f} {peaks[1]:8.3f} {ratio:7.1f}   "
              f"{cost[0]:15.3f} {cost[1]:8.3f}")
    if ratios:
        print(f"\n{len(ratios)} arms; early peak zero/hold: median "
              f"{statistics.median(ratios):.1f}, range {min(ratios):.2f}–{max(ratios):.1f}; "
              f"C_f zero/hold: median "
              f"{statistics.median(costs):.2f}, range {min(costs):.2f}–{max(costs):.2f}")


if __name__ == "__main__":
    main()
