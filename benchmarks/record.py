"""Run a benchmark command and keep what it printed: the record a documentation page quotes.

    python benchmarks/record.py NAME -- python benchmarks/step_cost.py --repeat 5

Runs the command from the repository's top folder and writes ``benchmarks/records/NAME.txt``:
a header (the command as given, the commit, the UTC date, the machine's cores and processor,
the Python, NumPy and Pinocchio versions, the load averages over 1 minute before and after,
the command's wall time), then everything the command printed (stdout and stderr, in order),
with this checkout's own folder written as ``.`` and a temporary folder as ``<tmp>``. The
Performance page quotes its figures from these files, as printed;
``tests/test_performance_page.py`` checks that every number on the page is in the records it
cites. Timings only: nothing here is asserted.
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import re
import subprocess
import sys
import tempfile
import time
from importlib.metadata import version
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
RECORDS = ROOT / "benchmarks" / "records"


def processor() -> str:
    """The processor's model name, as the kernel reports it (``platform`` where it cannot)."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def scrubbed(printed: str) -> str:
    """``printed`` without this machine's folders: the checkout as ``.``, a temporary folder
    (``tempfile``'s) as ``<tmp>``."""
    printed = printed.replace(str(ROOT), ".")
    return re.sub(rf"{re.escape(tempfile.gettempdir())}/[\w.-]+", "<tmp>", printed)


def commit() -> str:
    """The checkout's commit, with ``+changes`` when its tracked files differ from it."""
    head = subprocess.run(["git", "rev-parse", "--short=12", "HEAD"], cwd=ROOT,
                          capture_output=True, text=True).stdout.strip() or "unknown"
    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT,
                           capture_output=True, text=True).stdout.strip()
    return head + ("+changes" if dirty else "")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("name", help="the record's name: benchmarks/records/NAME.txt")
    parser.add_argument("command", nargs=argparse.REMAINDER,
                        help="the command after `--`, run from the repository's top folder")
    args = parser.parse_args()
    command = args.command[1:] if args.command[:1] == ["--"] else args.command
    if not command:
        parser.error("no command: give it after `--`")
    if not args.name.replace("-", "").replace("_", "").isalnum():
        parser.error(f"record name {args.name!r}: letters, digits, '-' and '_' only")

    load_before = os.getloadavg()[0]
    start = time.perf_counter()
    # `python` and the toolkit's commands (`lcp-bench`) are this interpreter's and its venv's
    env = dict(os.environ, PATH=os.pathsep.join([str(Path(sys.executable).parent),
                                                 os.environ.get("PATH", "")]))
    done = subprocess.run([sys.executable if command[0] == "python" else command[0],
                           *command[1:]], cwd=ROOT, env=env, stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True)
    wall = time.perf_counter() - start
    load_after = os.getloadavg()[0]
    printed = scrubbed(done.stdout)
    sys.stdout.write(printed)
    if done.returncode != 0:
        sys.exit(f"record.py: the command failed (exit code {done.returncode}); "
                 f"no record written")

    header = [
        f"command: {' '.join(command)}",
        f"commit: {commit()}",
        f"date: {datetime.datetime.now(datetime.UTC):%Y-%m-%d %H:%M} UTC",
        f"machine: {os.cpu_count()} cores, {platform.machine()}, {processor()}",
        f"versions: Python {platform.python_version()}, NumPy {version('numpy')}, "
        f"Pinocchio {version('pin')}, lcp-control {version('lcp-control')}",
        f"load average (1 min): {load_before:.2f} before, {load_after:.2f} after",
        f"wall time: {wall:.1f} s",
        "",
    ]
    RECORDS.mkdir(exist_ok=True)
    path = RECORDS / f"{args.name}.txt"
    path.write_text("\n".join(header) + printed)
    print(f"record.py: wrote {path.relative_to(ROOT)}", file=sys.stderr)


if __name__ == "__main__":
    main()
