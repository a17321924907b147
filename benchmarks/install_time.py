"""Wall time of the README's install on a fresh clone, quiet or under load.

    python benchmarks/install_time.py [--load 0] [--extras test]

Clones this repository's HEAD into a temporary folder, then times what the README's first
command does there: ``python3 -m venv .venv && .venv/bin/pip install -e ".[EXTRAS]"`` (pip's
build isolation fetches the build requirements and compiles the engine). With ``--load N``, N
busy loops run on the machine meanwhile (two on the 2-core machine: every core busy). Packages
come from pip's cache where it has them, as on a machine that installed them before. Prints the
wall time of the venv and of the install. Timings only: nothing here is asserted.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BUSY = "while True: pass"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--load", type=int, default=0, help="busy loops running meanwhile")
    parser.add_argument("--extras", default="test", help="extras of the install")
    args = parser.parse_args()
    busy = [subprocess.Popen([sys.executable, "-c", BUSY]) for _ in range(args.load)]
    try:
        with tempfile.TemporaryDirectory() as tmp:
            clone = Path(tmp, "lcp-control")
            subprocess.run(["git", "clone", "-q", str(ROOT), str(clone)], check=True)
            start = time.perf_counter()
            subprocess.run(["python3", "-m", "venv", ".venv"], cwd=clone, check=True)
            venv = time.perf_counter() - start
            start = time.perf_counter()
            subprocess.run([".venv/bin/pip", "install", "-q", "-e", f".[{args.extras}]"],
                           cwd=clone, check=True, stdout=subprocess.DEVNULL)
            install = time.perf_counter() - start
    finally:
        for process in busy:
            process.kill()
    print(f"fresh clone, {args.load} busy loops: venv {venv:.1f} s, pip install -e "
          f"\".[{args.extras}]\" {install:.1f} s, total {venv + install:.1f} s")


if __name__ == "__main__":
    main()
