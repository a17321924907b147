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
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

EXAMPLE = Path(__file__).parent.parent / "examples" / "noise_study.py"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--repeat", type=int, default=1, help="studies (median)")
    args = parser.parse_args()
    walls, inner = [], []
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "noise"
        command = [sys.executable, str(EXAMPLE), "--jobs", str(args.jobs), "--force",
                   "--out", str(out)]
        for _ in range(args.repeat):
            start = time.perf_counter()
            subprocess.run(command, check=True, capture_output=True, text=True)
            walls.append(time.perf_counter() - start)
            document = json.loads((out / "results.json").read_text())
            inner.append(document["study_wall_s"])
        runs = len(document["rows"])
    print(f"examples/noise_study.py --jobs {args.jobs}: {runs} runs")
    print(f"  command {statistics.median(walls):.1f} s, study {statistics.median(inner):.1f} s "
          f"(median of {args.repeat})")
    print("  target: ≤ 60 s with --jobs 2")


if __name__ == "__main__":
    main()
