"""Build of the compiled closed loop, ``lcp_control._engine`` (everything else is in pyproject).

The engine's C++ is in ``lcp_control/csrc/``, one concept per file: ``core/`` (the closed loop,
no Python) and ``python/`` (reading Python's dicts, the Python-law adapter, the bindings).
``bench/`` is not shipped: benchmarks build it on demand (:func:`extension`). Its units compile in
parallel (pybind11's ``ParallelCompile``: ``LCP_BUILD_JOBS`` workers, default one per core).
Pinocchio is used header-only: the headers come from the ``libpinocchio`` wheel, Eigen from
``cmeel-eigen`` and Boost from ``cmeel-boost``, all build requirements (pyproject.toml), found in
their ``cmeel.prefix`` folder. The extension links to no Pinocchio library, so it does not depend
on the binary interface of the installed ``pin`` wheel; it receives models as arrays.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import sysconfig
import tempfile
from pathlib import Path

from pybind11.setup_helpers import ParallelCompile, Pybind11Extension, build_ext
from setuptools import setup

CSRC = Path("lcp_control", "csrc")
#: Units that take longest first (benchmarks/build_time.py), so that the workers finish together.
_HEAVY = ("core/rigid_body", "core/dynamics", "core/kinematics", "core/linalg",
          "python/bindings", "core/configuration", "python/python_law", "python/law_spec",
          "python/batch_run_spec", "python/plant_spec", "python/body_spec", "python/fields")
_UNITS = sorted(p.relative_to(CSRC).with_suffix("").as_posix()
                for folder in ("core", "python") for p in (CSRC / folder).glob("*.cpp"))
SOURCES = [str(CSRC / f"{name}.cpp") for name in _HEAVY if name in _UNITS] + [
    str(CSRC / f"{name}.cpp") for name in _UNITS if name not in _HEAVY]


def _cmeel_include() -> Path:
    for entry in map(Path, sys.path):
        include = entry / "cmeel.prefix" / "include"
        if (include / "pinocchio" / "multibody.hpp").is_file() and (include / "eigen3").is_dir():
            return include
    raise SystemExit(
        "lcp-control's build needs Pinocchio's headers (libpinocchio) and Eigen (cmeel-eigen) in "
        "a cmeel.prefix folder on sys.path; install them or build with pip's build isolation"
    )


def _check_compiler() -> None:
    """Stop with one line when no C++17 compiler is found (the engine is C++)."""
    compiler = (os.environ.get("CXX") or sysconfig.get_config_var("CXX") or "c++").split()
    fix = ("install one (Debian/Ubuntu: apt-get install g++; Fedora: dnf install gcc-c++; "
           "macOS: xcode-select --install; Windows: the MSVC Build Tools) or set CXX")
    if sys.platform == "win32":
        return  # MSVC is found by setuptools itself, which names what is missing
    if shutil.which(compiler[0]) is None:
        raise SystemExit(f"lcp-control: no C++ compiler: {compiler[0]!r} is not on PATH; {fix}")
    with tempfile.TemporaryDirectory() as folder:
        probe = Path(folder, "probe.cpp")
        probe.write_text("#include <optional>\nint main() { std::optional<int> x; return 0; }\n")
        done = subprocess.run([*compiler, "-std=c++17", "-c", str(probe), "-o",
                               str(Path(folder, "probe.o"))], capture_output=True)
    if done.returncode != 0:
        raise SystemExit(f"lcp-control: {' '.join(compiler)} does not compile C++17; {fix}")


def extension(name: str, sources: list[str]) -> Pybind11Extension:
    """A pybind11 module of the engine's units with the engine's flags (the shipped engine, or a
    benchmark's module of csrc/bench/)."""
    include = _cmeel_include()
    return Pybind11Extension(
        name,
        sources,
        include_dirs=[str(CSRC), str(include), str(include / "eigen3")],
        depends=sorted(str(p) for p in CSRC.glob("*/*.hpp")),
        define_macros=[
            # Pinocchio's own interface definitions (its CMake config), without its template
            # instantiation library: the algorithms compile into this extension.
            ("BOOST_MPL_LIMIT_LIST_SIZE", "30"),
            ("BOOST_MPL_LIMIT_VECTOR_SIZE", "30"),
            ("BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS", None),
            ("BOOST_FUSION_INVOKE_MAX_ARITY", "12"),
            ("EIGEN_MPL2_ONLY", None),
            # the engine's joint collection has no mimic joint (csrc/core/serial_model.hpp)
            ("BOOST_VARIANT_USE_RELAXED_GET_BY_DEFAULT", None),
        ],
        # -O3: 10 % faster per step than -O2 (benchmarks/step_cost.py); -g0: no debug information
        # (Python's default flags ask for it, and it costs compile time and memory); MSVC needs
        # /bigobj for Pinocchio's units.
        extra_compile_args=(["/O2", "/bigobj", "/EHsc"] if sys.platform == "win32"
                            else ["-O3", "-g0", "-Wno-deprecated-declarations"]),
        cxx_std=17,
    )


if __name__ == "__main__":  # setuptools runs this file as __main__; benchmarks import it
    if any(command.startswith(("build", "bdist", "editable", "install", "develop"))
           for command in sys.argv[1:]):
        _check_compiler()
    ParallelCompile("LCP_BUILD_JOBS", default=0).install()
    setup(ext_modules=[extension("lcp_control._engine", SOURCES)],
          cmdclass={"build_ext": build_ext})
