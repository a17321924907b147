"""Wall time of the noise study (examples/noise_study.py): 6 controllers × 6 current-noise
levels × 5 seeds = 180 runs of 10 s of the SCARA, digital control at 1 kHz, RK4 at 0.5 ms.

    python benchmarks/noise_study.py [--jobs 2] [--repeat 1]

Runs the example into a temporary folder (``--force``) and prints the wall time of the whole
command (interpreter start, planning, worker start-up, the 180 runs, files and figures) and of
the study itself (``study_wall_s`` of results.json). Target with ``--jobs 2``: ≤ 60 s.
Timings only: nothing here is asserted.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

from timing import time_command

EXAMPLE = Path(__file__).parent.parent / "examples" / "noise_study.py"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--repeat", type=int, default=1, help="studies (median)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "noise"
        command = [sys.executable, str(EXAMPLE), "--jobs", str(args.jobs), "--force",
                   "--out", str(out)]
        timing = time_command(command, out, args.repeat)
    print(f"examples/noise_study.py --jobs {args.jobs}: {len(timing.document['rows'])} runs")
    print(f"  command {timing.command:.1f} s, study {timing.study:.1f} s "
          f"(median of {args.repeat})")
    print("  target: ≤ 60 s with --jobs 2")


if __name__ == "__main__":
    main()
