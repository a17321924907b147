"""Memory and time of a long run: a day of operation with every 1000th sample kept.

    python benchmarks/long_run_memory.py [--duration 86400] [--record-every 1000]

Runs the SCARA's nominal scenario (the paper's experiment; Legendre law, 11 terms, dt = 2 ms) for
``--duration`` seconds, the engine advancing it in chunks of ``CHUNK_STEPS`` steps, and prints:

* what the same run would need with every sample kept (:func:`memory_estimate`, with the
  engine's chunks), which the engine refuses above its 4 GiB budget, and the estimate with
  ``--record-every``;
* the bytes the result's arrays really hold, the process's peak resident memory (all of
  Python, NumPy and Pinocchio included) and the peak resident memory before the run;
* the wall time, and C_f and the final error over every step of the run.

Nothing here is asserted; the figures vary with the machine.
"""

from __future__ import annotations

import argparse
import resource
import time

import numpy as np

from lcp_control import Experiment, ParameterError
from lcp_control.experiment.scenarios import build_run
from lcp_control.sim.engine import CHUNK_STEPS, memory_estimate

ARRAYS = ("t", "q", "q_dot", "current", "voltage_command", "law_state", "bound",
          "robust_voltage", "near_singular", "x", "xd", "xd_dot")


def _peak_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # Linux: KiB


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=86400.0, help="run length [s]")
    parser.add_argument("--record-every", type=int, default=1000, help="keep every n-th sample")
    args = parser.parse_args()
    experiment = Experiment().replace({"sim.duration": args.duration,
                                       "sim.record_every": args.record_every})
    sim = experiment.sim
    run = build_run(experiment)  # the nominal scenario
    steps = int(round(sim.duration / sim.dt))
    full = memory_estimate(run.loop(), steps, 1, CHUNK_STEPS) / 2**30
    kept = memory_estimate(run.loop(), steps, sim.record_every, CHUNK_STEPS) / 2**20
    print(f"{sim.duration:g} s at dt = {sim.dt:g} s: {steps} steps")
    print(f"  every sample kept: {full:.2f} GiB estimated", end="")
    try:
        build_run(experiment.replace({"sim.record_every": 1})).simulate()
        print(" (ran)")
    except ParameterError:
        print(" (refused before the run: above the 4 GiB budget)")
    print(f"  record_every = {sim.record_every}: {kept:.1f} MiB estimated "
          f"(chunks of {CHUNK_STEPS} steps)")
    before = _peak_mib()
    start = time.perf_counter()
    result = run.simulate()
    wall = time.perf_counter() - start
    held = sum(np.asarray(getattr(result, name)).nbytes for name in ARRAYS) / 2**20
    metrics = result.metrics()
    print(f"  kept {result.t.size} samples, {held:.1f} MiB of arrays")
    print(f"  peak resident memory {_peak_mib():.0f} MiB (before the run {before:.0f} MiB)")
    print(f"  wall {wall:.1f} s ({1e6 * wall / steps:.2f} µs per step)")
    print(f"  C_f {metrics['C_f_mm']:.4f} mm, final error {metrics['final_error_mm']:.4f} mm "
          f"(every step)")


if __name__ == "__main__":
    main()
