"""Build of the compiled closed loop, ``lcp_control._engine`` (everything else is in pyproject).

Pinocchio is used header-only: the headers come from the ``libpinocchio`` wheel, Eigen from
``cmeel-eigen`` and Boost from ``cmeel-boost``, all build requirements (pyproject.toml), found in
their ``cmeel.prefix`` folder. The extension links to no Pinocchio library, so it does not depend
on the binary interface of the installed ``pin`` wheel; it receives models as arrays.
"""

from __future__ import annotations

import sys
from pathlib import Path

from pybind11.setup_helpers import Pybind11Extension, build_ext
from setuptools import setup


def _cmeel_include() -> Path:
    for entry in map(Path, sys.path):
        include = entry / "cmeel.prefix" / "include"
        if (include / "pinocchio" / "multibody.hpp").is_file() and (include / "eigen3").is_dir():
            return include
    raise RuntimeError(
        "lcp-control's build needs Pinocchio's headers (libpinocchio) and Eigen (cmeel-eigen) in "
        "a cmeel.prefix folder on sys.path; install them or build with pip's build isolation"
    )


include = _cmeel_include()
engine = Pybind11Extension(
    "lcp_control._engine",
    ["lcp_control/_engine.cpp"],
    include_dirs=[str(include), str(include / "eigen3")],
    # Pinocchio's own interface definitions (its CMake config), without template instantiation:
    # the algorithms compile into this extension.
    define_macros=[
        ("BOOST_MPL_LIMIT_LIST_SIZE", "30"),
        ("BOOST_MPL_LIMIT_VECTOR_SIZE", "30"),
        ("BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS", None),
        ("BOOST_FUSION_INVOKE_MAX_ARITY", "12"),
        ("EIGEN_MPL2_ONLY", None),
    ],
    extra_compile_args=["-O3", "-Wno-deprecated-declarations"],
    cxx_std=17,
)

setup(ext_modules=[engine], cmdclass={"build_ext": build_ext})
