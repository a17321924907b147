"""A batch to profile the compiled loop on: 16 nominal SCARA runs of 2 s, one thread.

    valgrind --tool=callgrind --toggle-collect='lcp::Integration::advance*' \\
        python benchmarks/profile_batch.py
    callgrind_annotate --inclusive=yes callgrind.out.<pid>

``--toggle-collect`` counts instructions inside the integration loop only (not Python's start
or the run's construction); instruction counts repeat whatever else the machine is doing.
Prints nothing; nothing here is asserted.
"""

from __future__ import annotations

from lcp_control import Experiment, load_robot
from lcp_control.engine import ClosedLoop, simulate_batch
from lcp_control.scenarios import build_run


def main() -> None:
    experiment, robot = Experiment().replace({"sim.duration": 2.0}), load_robot("scara")
    loops = []
    for seed in range(16):  # the nominal scenario, P̂(0) from each seed
        run = build_run(experiment.replace({"law.seed": seed}), robot=robot)
        loops.append(ClosedLoop(run.plant, run.controller, run.trajectory, run.q0))
    simulate_batch(loops, experiment.sim.duration, experiment.sim.dt, threads=1)


if __name__ == "__main__":
    main()
