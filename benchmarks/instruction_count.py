"""Instructions of the compiled loop against its floor, and where they go, counted by callgrind.

    python benchmarks/instruction_count.py [--robots scara ur5 panda] [--jobs 2]

Runs ``benchmarks/profile_batch.py --robot R`` under ``valgrind --tool=callgrind``, counting
instructions only inside the engine's integration loop (``lcp::Integration::advance``) and
inside the compiled floor on the runs' own states (``floor_seconds``), then reads the
inclusive counts of ``callgrind_annotate`` and prints, per robot: the loop's instructions, the
floor's, their ratio and both per run-step; and the loop's shares: the plant's mechanics
(``lcp::Plant::mechanics``: ABA, and J and X from its first pass), the law
(``lcp::TaskSpaceLaw::evaluate``), of the law the damped solve of eq. (9)'s Ĵ⁻¹
(``lcp::damped_solve``), and the rest (RK4, the motor circuit, the sensing, the recording).
Instruction counts do not depend on the machine's load; they are the load-independent form of
``step_cost.py``'s "× compiled". Needs ``valgrind`` (Debian's package) and what
``step_cost.py`` needs to build its floor module. Nothing here is asserted.
"""

from __future__ import annotations

import argparse
import re
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

HERE = Path(__file__).resolve().parent
#: What each count is, as the function whose inclusive instructions give it.
PARTS = {
    "loop": r"lcp::Integration::advance\(int\)",
    "floor": r"floor_seconds\(",
    "mechanics": r"lcp::Plant::mechanics\(",
    "law": r"lcp::TaskSpaceLaw::evaluate\(",
    "damped solve": r"lcp::damped_solve",
}


def count(robot: str, folder: Path) -> tuple[dict[str, int], str]:
    """The inclusive instructions of each of :data:`PARTS` for ``robot``, and what
    profile_batch.py printed."""
    out = folder / f"callgrind.{robot}"
    done = subprocess.run(
        ["valgrind", "--tool=callgrind", "--toggle-collect=lcp::Integration::advance*",
         "--toggle-collect=*floor_seconds*", f"--callgrind-out-file={out}",
         sys.executable, str(HERE / "profile_batch.py"), "--robot", robot],
        capture_output=True, text=True, check=True)
    annotated = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--threshold=100",
                                str(out)], capture_output=True, text=True, check=True).stdout
    counts = {}
    for part, pattern in PARTS.items():
        found = [int(m.group(1).replace(",", "")) for line in annotated.splitlines()
                 if re.search(pattern, line) and (m := re.match(r"\s*([\d,]+) ", line))]
        if not found:
            raise SystemExit(f"instruction_count.py: {robot}: no {part} ({pattern}) in "
                             f"callgrind's output")
        counts[part] = max(found)
    return counts, done.stdout.strip()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", nargs="+", default=["scara", "ur5", "panda"],
                        choices=("scara", "ur5", "panda"))
    parser.add_argument("--jobs", type=int, default=2, help="robots counted at once")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp, ThreadPoolExecutor(args.jobs) as pool:
        results = list(pool.map(lambda robot: count(robot, Path(tmp)), args.robots))
    print("instructions [M] inside the loop and inside the floor (callgrind, inclusive)")
    for counts, printed in results:
        steps = int(re.search(r"= (\d+) run-steps", printed).group(1))
        loop, floor = counts["loop"], counts["floor"]
        print(f"\n{printed}")
        print(f"  loop  {loop / 1e6:9.1f} M  ({loop / steps / 1e3:.1f} k per run-step)")
        print(f"  floor {floor / 1e6:9.1f} M  ({floor / steps / 1e3:.1f} k per run-step)")
        print(f"  loop / floor {loop / floor:.2f}")
        rest = loop - counts["mechanics"] - counts["law"]
        for part, n in (("mechanics", counts["mechanics"]), ("law", counts["law"]),
                        ("  of it the damped solve", counts["damped solve"]), ("rest", rest)):
            print(f"  {part:<26s}{100 * n / loop:5.1f} % of the loop")


if __name__ == "__main__":
    main()
