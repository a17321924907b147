"""Speed and step-size convergence of the SCARA nominal scenario at the default dt.

    python benchmarks/convergence.py [--repeat 5]

Prints the wall time of the default run (10 s simulated, Legendre law, 11 terms) as the median
of ``--repeat`` runs, both for the integration loop alone (``SimulationResult.wall_time``) and
for ``Run.simulate()`` as a whole (X is recorded in the loop); target ≤ 0.25 s.
Then C_f at dt, dt/2 and dt/4, and the relative change of each against the dt/4 run: the
default dt is converged when it is within 1 %. Timings only: nothing here is asserted.
"""

from __future__ import annotations

import argparse
import statistics
import time

from lcp_control import Experiment, load_robot
from lcp_control.experiment.scenarios import build_run, record


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5, help="timed runs (median)")
    args = parser.parse_args()
    experiment = Experiment()  # the nominal scenario: the Legendre law on the exact model
    spec, sim = experiment.robot, experiment.sim
    robot = load_robot(spec.source, spec.tip, axes=spec.axes)

    loop, whole, row, run = [], [], None, None
    for _ in range(args.repeat):
        run = build_run(experiment, robot=robot)
        start = time.perf_counter()
        result = run.simulate()
        whole.append(time.perf_counter() - start)
        loop.append(result.wall_time)
        row = record(run, result)
    print(f"SCARA nominal, {run.terms} terms, {sim.duration:g} s simulated at "
          f"dt = {sim.dt:g} s (median of {args.repeat})")
    print(f"  integration loop   {statistics.median(loop):7.3f} s   "
          f"({sim.duration / statistics.median(loop):6.1f} simulated s per wall s)")
    print(f"  Run.simulate()     {statistics.median(whole):7.3f} s   (target ≤ 0.25 s)")
    print(f"  C_f                {row['C_f_mm']:.6f} mm\n")

    costs = {}
    for divisor in (1, 2, 4):
        dt = sim.dt / divisor
        run = build_run(experiment.replace({"sim.dt": dt}), robot=robot)
        costs[divisor] = (dt, record(run, run.simulate())["C_f_mm"])
    reference = costs[4][1]
    print(f"  {'dt [s]':>9}  {'C_f [mm]':>10}  {'vs dt/4':>9}")
    for dt, cost in costs.values():
        print(f"  {dt:9.3g}  {cost:10.6f}  {(cost - reference) / reference:+9.2e}")
    change = abs(costs[1][1] - reference) / reference
    verdict = "converged" if change < 0.01 else "NOT converged"
    print(f"  default dt: {change * 100:.2g} % from dt/4 -> {verdict} (criterion: < 1 %)")


if __name__ == "__main__":
    main()
