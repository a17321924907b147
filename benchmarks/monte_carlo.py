"""Wall time of a Monte-Carlo study as a user runs it: ``lcp-bench --monte-carlo N``.

    python benchmarks/monte_carlo.py [--runs 1000] [--jobs 2] [--batch 64] [--repeat 1]

Runs ``python -m lcp_control.cli.bench --monte-carlo N --vary mass=20% R=10% k_b=5% payload=0:1
--scenarios nominal --jobs J --force`` (10 s SCARA runs, the Legendre law with 11 terms) into a
temporary folder and prints the wall time of the command (interpreter start, planning, worker
start-up, the runs and the results files), of the study itself (``study_wall_s``), the time per
run-step, and the statistics it printed. Target for 1000 runs with ``--jobs 2``: ≤ 40 s.
Timings only: nothing here is asserted.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

from timing import time_command

SPREADS = ["mass=20%", "R=10%", "k_b=5%", "payload=0:1"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=1000)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--batch", type=int, default=64)
    parser.add_argument("--repeat", type=int, default=1, help="studies (median)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "mc"
        command = [sys.executable, "-m", "lcp_control.cli.bench", "--monte-carlo", str(args.runs),
                   "--vary", *SPREADS, "--scenarios", "nominal", "--jobs", str(args.jobs),
                   "--batch", str(args.batch), "--force", "--out", str(out)]
        timing = time_command(command, out, args.repeat)
    wall, study, document, printed = (timing.command, timing.study, timing.document,
                                      timing.printed)
    sim = document["experiment"]["sim"]
    steps = args.runs * int(round(sim["duration"] / sim["dt"]))
    print(f"lcp-bench --monte-carlo {args.runs} --vary {' '.join(SPREADS)} --scenarios nominal "
          f"--jobs {args.jobs} --batch {args.batch}")
    per_step = args.jobs * 1e6 * study / steps
    print(f"  command {wall:.1f} s, study {study:.1f} s (median of {args.repeat}); "
          f"{per_step:.2f} µs per run-step of one core ({args.jobs} processes)")
    print("  target: ≤ 40 s for 1000 runs with --jobs 2\n")
    print(printed)


if __name__ == "__main__":
    main()
