"""Wall time of the whole default study (``lcp-bench``), as a user runs it.

    python benchmarks/study.py [--jobs 1 2] [--repeat 3]

Runs ``python -m lcp_control.cli.bench --jobs N --force`` into a temporary folder ``--repeat``
times per N and prints the median wall time of the command (interpreter start, robot loading,
worker start-up and results files included) and of the study itself (``study_wall_s`` of
``results.json``); target ≤ 3 s for the command. Then the last study's table, as
``lcp-bench`` prints it.
Timings only: nothing here is asserted.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

from timing import time_command

from lcp_control.study import report


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--repeat", type=int, default=3, help="studies per --jobs (median)")
    args = parser.parse_args()
    doc = None
    print(f"default study, median of {args.repeat}")
    print(f"  {'jobs':>4}  {'command [s]':>11}  {'study [s]':>9}   runs")
    with tempfile.TemporaryDirectory() as tmp:
        for jobs in args.jobs:
            out = Path(tmp) / f"jobs{jobs}"
            command = [sys.executable, "-m", "lcp_control.cli.bench", "--jobs", str(jobs),
                       "--force", "--out", str(out)]
            timing = time_command(command, out, args.repeat)
            doc, walls = timing.document, timing.commands
            print(f"  {jobs:4d}  {timing.command:11.2f}  {timing.study:9.2f}   "
                  f"{doc['runs_simulated']} simulated for {len(doc['rows'])} rows "
                  f"(min {min(walls):.2f} s, max {max(walls):.2f} s)")
    print("  target: ≤ 3 s for the command\n")

    print(report.table(doc["rows"]))


if __name__ == "__main__":
    main()
