"""Wall time of the SCARA scorecard (protocol v1) for the seven laws of the first leaderboard,
with ``--jobs 2``: runs ``lcp-bench score`` into a fresh folder and prints the runs simulated,
the wall time, runs per second and the load average before and after (the machine may be
shared: the load says how much of it the score had).

    python benchmarks/score_time.py [--out DIR] [--jobs N]
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: The first leaderboard's laws.
LAWS = ("legendre", "no-robust", "conventional", "fixed-bound(rho=2)", "fixed-bound(rho=5)",
        "function-approximation", "computed-torque")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=None, help="output folder (default: a fresh "
                        "temporary one, removed afterwards)")
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="score-time-"))
    command = [sys.executable, "-m", "lcp_control.cli.bench", "score", "--jobs", str(args.jobs),
               "--out", str(out)]
    for law in LAWS:
        command += ["--law", law]
    load_before = os.getloadavg()
    start = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True)
    wall = time.perf_counter() - start
    load_after = os.getloadavg()
    if done.returncode:
        sys.stderr.write(done.stderr)
        return done.returncode
    runs = len(list((out / "runs").glob("*.json")))
    board = json.loads((out / "scorecard.json").read_text())
    print(f"protocol {board['protocol']['name']} {board['protocol']['sha256'][:12]}, "
          f"{board['robot']}, {len(LAWS)} laws, --jobs {args.jobs}")
    print(f"{runs} runs in {wall:.1f} s: {runs / wall:.2f} runs/s")
    print(f"load average (1, 5, 15 min) before {load_before[0]:.2f} {load_before[1]:.2f} "
          f"{load_before[2]:.2f}, after {load_after[0]:.2f} {load_after[1]:.2f} "
          f"{load_after[2]:.2f} on {os.cpu_count()} cores")
    print(done.stdout.strip().splitlines()[-1])
    if not args.out:
        shutil.rmtree(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
