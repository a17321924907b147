"""Wall time of a γ × λ map: ``lcp-bench --sweep`` over 13 × 9 values with 2 scenarios, 234 runs
of 10 s of the SCARA (the maps of examples/stability_maps.py at T = 10 s).

    python benchmarks/sweep_map.py [--jobs 2] [--repeat 1]

Runs ``python -m lcp_control.cli.bench --sizes 11 --scenarios nominal uncertain --sweep
law.gamma=1e3:1e6:log:13 law.lam=1e-6:1e-2:log:9 --jobs J --force`` into a temporary folder
and prints the wall time of the command (interpreter start, planning, workers, runs, files and
the heat maps) and of the study itself. Target with ``--jobs 2``: ≤ 90 s. Timings only: nothing
here is asserted.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

from timing import time_command

SWEEP = ["law.gamma=1e3:1e6:log:13", "law.lam=1e-6:1e-2:log:9"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--repeat", type=int, default=1, help="studies (median)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "map"
        command = [sys.executable, "-m", "lcp_control.cli.bench", "--sizes", "11", "--scenarios",
                   "nominal", "uncertain", "--sweep", *SWEEP, "--jobs", str(args.jobs),
                   "--force", "--out", str(out)]
        timing = time_command(command, out, args.repeat)
    print(f"lcp-bench --sizes 11 --scenarios nominal uncertain --sweep {' '.join(SWEEP)} "
          f"--jobs {args.jobs}: {len(timing.document['rows'])} runs")
    print(f"  command {timing.command:.1f} s, study {timing.study:.1f} s "
          f"(median of {args.repeat})")
    print("  target: ≤ 90 s with --jobs 2")


if __name__ == "__main__":
    main()
