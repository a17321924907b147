"""Compile time of the engine: each translation unit, one after the other and in parallel.

    python benchmarks/build_time.py [--jobs 2]

Runs ``setup.py build_ext --force`` into a temporary folder twice, with the project's own flags:
once with ``LCP_BUILD_JOBS=1`` (the units one after the other, so each unit's time is its own)
and once with ``--jobs`` workers (pybind11's ParallelCompile, as ``pip install`` does). The
compiler is wrapped by a small script that records how long each invocation takes. Prints each
unit's seconds (serial build), the link, and both wall times.

Needs the build requirements in the running interpreter (pip's build isolation provides them to
``pip install``): ``pip install pybind11 "setuptools>=77" cmeel-eigen libpinocchio``.
Timings only: nothing here is asserted.
"""

from __future__ import annotations

import argparse
import os
import shlex
import stat
import subprocess
import sys
import sysconfig
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

WRAPPER = """#!{python}
import subprocess, sys, time
start = time.perf_counter()
code = subprocess.call({compiler!r} + sys.argv[1:])
unit = next((a for a in sys.argv[1:] if a.endswith(".cpp")), "link")
with open({log!r}, "a") as log:
    log.write(f"{{unit}}\\t{{time.perf_counter() - start:.2f}}\\n")
sys.exit(code)
"""


def build(jobs: int, folder: Path) -> tuple[float, dict[str, float]]:
    """Wall time [s] of one forced build with ``jobs`` workers, and each invocation's time."""
    log = folder / f"units-{jobs}.tsv"
    wrapper = folder / f"cxx-{jobs}"
    compiler = shlex.split(os.environ.get("CXX") or sysconfig.get_config_var("CXX") or "c++")
    wrapper.write_text(WRAPPER.format(python=sys.executable, compiler=compiler, log=str(log)))
    wrapper.chmod(wrapper.stat().st_mode | stat.S_IEXEC)
    linker = sysconfig.get_config_var("LDSHARED").split()
    env = {**os.environ, "LCP_BUILD_JOBS": str(jobs), "CC": str(wrapper), "CXX": str(wrapper),
           "LDSHARED": " ".join([str(wrapper), *linker[1:]])}
    start = time.perf_counter()
    subprocess.run([sys.executable, "setup.py", "-q", "build_ext", "--force",
                    "--build-temp", str(folder / f"temp-{jobs}"),
                    "--build-lib", str(folder / f"lib-{jobs}")],
                   cwd=ROOT, env=env, check=True, capture_output=True)
    wall = time.perf_counter() - start
    units = {}
    for line in log.read_text().splitlines():
        name, seconds = line.split("\t")
        units[Path(name).name] = units.get(Path(name).name, 0.0) + float(seconds)
    return wall, units


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1,
                        help="workers of the parallel build (default: one per core)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        serial, units = build(1, folder)
        parallel, _ = build(args.jobs, folder)
    print(f"engine units, compiled one after the other ({os.cpu_count()} cores here):")
    for name, seconds in sorted(units.items(), key=lambda item: -item[1]):
        print(f"   {name:<24s}{seconds:7.1f} s")
    print(f"   {'sum':<24s}{sum(units.values()):7.1f} s")
    print(f"wall time: {serial:.1f} s with 1 worker, {parallel:.1f} s with {args.jobs}")


if __name__ == "__main__":
    main()
