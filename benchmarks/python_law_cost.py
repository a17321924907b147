"""Cost of a voltage law written in Python against the compiled law it reproduces.

    python benchmarks/python_law_cost.py [--duration 2] [--batch 256] [--repeat 3]

The law is eq. (9) with u_r = 0, v = K̂_r Ĵ⁻¹(Ẋ_d + K_p X̃), on the SCARA's exact nominal model
(the "no-robust" scenario, dt = 2 ms, the law at every RK4 stage). Prints, in one process,
medians of ``--repeat`` of the wall time per run and RK4 step:

1. batched: the law as a :class:`~lcp_control.control.PythonLaw` on the provided input
   ``rate_command`` (one NumPy product per stage for the whole batch), B = ``--batch`` runs on
   one thread, against the compiled law at the same B (target ≤ 2×);
2. one run: the law as a :class:`~lcp_control.control.OneRunLaw` on the same provided
   input, a single run, against the compiled law's single run (target ≤ 3×); and the heavier
   form that computes its own Ĵ with Pinocchio and solves with NumPy (feedback X and q only);
3. shared threads: half of a batch on the Python law, half compiled, on 1 and 2 threads (the
   speed-up says whether either kind is held on one thread).

Every run is checked to give the compiled law's voltages exactly (the first and, for the
heavier form, to 1e-9 V). Timings only: nothing here is asserted.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import lcp_control as lc
from lcp_control.experiment.scenarios import build_run
from lcp_control.sim.engine import ClosedLoop, simulate_loops


class NumpyNoRobust(lc.PythonLaw):
    """Eq. (9) with u_r = 0 for a batch: v = K̂_r ⊙ Ĵ⁻¹(Ẋ_d + K_p X̃) [V], (B, nv)."""

    feedback = ("x", "q")
    provided = ("rate_command",)
    label = "u_r = 0 (batched NumPy)"

    def batch_voltage(self, t, inputs, state):
        return self.nominal.k_r * inputs.rate_command


class OneRunNoRobust(lc.OneRunLaw):
    """Eq. (9) with u_r = 0 for one run, on the provided Ĵ⁻¹(Ẋ_d + K_p X̃)."""

    feedback = ("x", "q")
    provided = ("rate_command",)
    label = "u_r = 0 (one run)"

    def voltage(self, inputs, state):
        return self.nominal.k_r * inputs.rate_command


class PinocchioNoRobust(lc.OneRunLaw):
    """Eq. (9) with u_r = 0 for one run, computing Ĵ(q) with Pinocchio and solving with NumPy:
    what a law costs without the provided inputs."""

    feedback = ("x", "q")
    label = "u_r = 0 (one run, own Ĵ)"

    def voltage(self, inputs, state):
        jac = self.nominal.jacobian(inputs.q)
        w = inputs.xd_dot + self.kp @ (inputs.xd - inputs.x)
        return self.nominal.k_r * np.linalg.solve(jac, w)


def per_run_step(loops: list[ClosedLoop], experiment: lc.Experiment, threads: int, repeat: int):
    sim = experiment.sim
    steps = int(round(sim.duration / sim.dt))
    times, results = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        results = simulate_loops(loops, sim.duration, sim.dt, threads=threads)
        times.append((time.perf_counter() - start) / (len(loops) * steps))
    return statistics.median(times), results


def batch_of(experiment: lc.Experiment, count: int, law=None) -> list[ClosedLoop]:
    """``count`` no-robust SCARA runs, from starts 0.1 µm apart (different runs, one law)."""
    run = build_run(experiment.with_scenario("no-robust"))
    controller = (run.controller if law is None
                  else law(run.controller.nominal, experiment.law.kp))
    loops = []
    for k in range(count):
        q0 = run.q0 + 1e-7 * k
        loops.append(ClosedLoop(run.plant, controller, run.trajectory, q0))
    return loops


def max_difference(a, b) -> float:
    return max(float(np.max(np.abs(x.voltage_command - y.voltage_command)))
               for x, y in zip(a, b, strict=True))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--duration", type=float, default=2.0)
    parser.add_argument("--batch", type=int, default=256)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    base = lc.Experiment().replace({"sim.duration": args.duration})
    us = 1e6
    B = args.batch

    compiled, ref = per_run_step(batch_of(base, B), base, 1, args.repeat)
    batched, got = per_run_step(batch_of(base, B, NumpyNoRobust), base, 1, args.repeat)
    print(f"1. batched NumPy law, B = {B}, 1 thread: {batched * us:.3f} µs per run-step, "
          f"compiled {compiled * us:.3f} µs: ratio {batched / compiled:.2f} (target ≤ 2); "
          f"max |Δv| = {max_difference(ref, got):.1e} V")

    compiled1, ref1 = per_run_step(batch_of(base, 1), base, 1, args.repeat)
    one, got1 = per_run_step(batch_of(base, 1, OneRunNoRobust), base, 1, args.repeat)
    heavy, got2 = per_run_step(batch_of(base, 1, PinocchioNoRobust), base, 1, args.repeat)
    print(f"2. one run: compiled {compiled1 * us:.3f} µs per step; one-run law on the provided "
          f"input {one * us:.3f} µs: ratio {one / compiled1:.2f} (target ≤ 3), max |Δv| = "
          f"{max_difference(ref1, got1):.1e} V; own Ĵ with Pinocchio + NumPy solve "
          f"{heavy * us:.3f} µs: ratio {heavy / compiled1:.2f}, max |Δv| = "
          f"{max_difference(ref1, got2):.1e} V")

    mixed = batch_of(base, B // 2, NumpyNoRobust) + batch_of(base, B - B // 2)
    t1, _ = per_run_step(mixed, base, 1, args.repeat)
    t2, _ = per_run_step(mixed, base, 2, args.repeat)
    print(f"3. {B // 2} Python + {B - B // 2} compiled runs: {t1 * us:.3f} µs per run-step on 1 "
          f"thread, {t2 * us:.3f} µs on 2: speed-up {t1 / t2:.2f}")


if __name__ == "__main__":
    main()
