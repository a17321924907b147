"""A batch to profile the compiled loop on: 16 nominal runs of 2 s, one thread, and the same
run-steps of the compiled floor (benchmarks/step_cost.py), to count both with callgrind.

    valgrind --tool=callgrind --toggle-collect='lcp::Integration::advance*' \\
        --toggle-collect='*floor_seconds*' python benchmarks/profile_batch.py [--robot ur5]
    callgrind_annotate --inclusive=yes callgrind.out.<pid>

``--toggle-collect`` counts instructions inside the integration loop and inside the floor only
(not Python's start or the runs' construction); instruction counts repeat whatever else the
machine is doing, so their ratio (the engine's inclusive count over the floor's, the floor made
on the runs' own states and as many run-steps) is the load-independent form of step_cost.py's
"× compiled". The floor module is built on first use (step_cost.py's ``floor_module``).
Prints the run-steps counted; nothing here is asserted.
"""

from __future__ import annotations

import argparse
import warnings

import numpy as np
from step_cost import compiled_floor, floor_module

from lcp_control import Experiment, load_robot
from lcp_control.experiment.arms import arm_experiment
from lcp_control.experiment.scenarios import build_run
from lcp_control.sim.engine import ClosedLoop, simulate_loops


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", default="scara", choices=("scara", "ur5", "panda"))
    parser.add_argument("--runs", type=int, default=16)
    args = parser.parse_args()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # Panda's mimic fingers are frozen, and says so
        robot = load_robot(args.robot)
    experiment = (Experiment().replace({"sim.duration": 2.0}) if args.robot == "scara"
                  else arm_experiment(robot, changes={"sim.duration": 2.0}))
    floor = floor_module()
    loops, plant = [], None
    for seed in range(args.runs):  # the nominal scenario, P̂(0) from each seed
        run = build_run(experiment.replace({"law.seed": seed}), robot=robot)
        plant = run.plant
        loops.append(ClosedLoop(run.plant, run.controller, run.trajectory, run.q0))
    sim = experiment.sim
    results = simulate_loops(loops, sim.duration, sim.dt, threads=1)
    steps = int(round(sim.duration / sim.dt))
    q = np.concatenate([result.q[:-1] for result in results])  # one row per run-step
    compiled_floor(floor, plant, q, 1)
    print(f"{args.robot}: {len(loops)} runs × {steps} steps = {len(loops) * steps} run-steps; "
          f"the floor on {len(q)} of their states")


if __name__ == "__main__":
    main()
