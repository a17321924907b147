"""What the experiment costs on the way in: reading its file, setting dotted fields, and
building and simulating a 10 s SCARA run from it.

    python benchmarks/experiment_cost.py [--repeat 15]

Prints medians (and minima) of wall times [s] over ``--repeat`` runs, and the machine's load
average while it ran (other work on the machine slows every number alike). Timings only:
nothing here is asserted.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

import lcp_control as lc
from lcp_control.experiment.stages import build_run


def timed(function, repeat: int) -> tuple[float, float]:
    """(median, minimum) wall time [s] of ``function()`` over ``repeat`` calls."""
    walls = []
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        walls.append(time.perf_counter() - start)
    return statistics.median(walls), min(walls)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=15)
    args = parser.parse_args()
    scara = lc.load_robot("scara")
    experiment = lc.Experiment()
    changes = {"sim.duration": 10.0, "law.gamma": 3e4, "plant.drive.friction.coulomb": 0.0,
               "sensing.i.noise": 0.0, "start.offset": 0.0}
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder, "experiment.toml")
        experiment.save(path)
        rows = [
            ("read experiment.toml (every field)", lambda: lc.Experiment.load(path)),
            ("replace 5 dotted fields", lambda: experiment.replace(changes)),
            ("build the run (stages.build_run)", lambda: build_run(experiment, robot=scara)),
            ("build + simulate (lc.simulate)", lambda: lc.simulate(experiment, robot=scara)),
        ]
        load = os.getloadavg()[0]
        print(f"10 s SCARA run, nominal scenario; medians (minima) of {args.repeat} [s]")
        for label, function in rows:
            median, least = timed(function, args.repeat)
            print(f"  {label:40s} {median:9.5f}  ({least:.5f})")
    print(f"load average (1 min): {load:.2f} at the start, {os.getloadavg()[0]:.2f} at the end")


if __name__ == "__main__":
    main()
