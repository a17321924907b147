"""Print a pip constraints file pinning every dependency of pyproject.toml to its lower bound.

    python3 .ci/min_constraints.py [--extra test --extra distributed] > constraints.txt
    pip install -c constraints.txt -e ".[test]"

Each requirement of ``[project] dependencies`` (and of the named optional-dependency groups)
must carry a ``>=`` bound; the output line is ``name==bound`` (extras such as ``dask[distributed]``
are dropped: a constraints file names distributions only). A requirement without a lower bound
is an error, so that every dependency's oldest supported version is really tested.

Standard library only (tomllib, Python ≥ 3.11).
"""

from __future__ import annotations

import argparse
import re
import sys
import tomllib
from pathlib import Path

PYPROJECT = Path(__file__).resolve().parent.parent / "pyproject.toml"
# name[extras] >= version [, other clauses] [; marker]
REQUIREMENT = re.compile(
    r"^\s*(?P<name>[A-Za-z0-9][A-Za-z0-9._-]*)\s*(\[[^\]]*\])?\s*(?P<spec>[^;]*)(;.*)?$"
)
LOWER = re.compile(r">=\s*(?P<version>[0-9][^,\s]*)")


def lower_bound(requirement: str) -> tuple[str, str]:
    """(normalised name, lower-bound version) of one PEP 508 requirement string."""
    match = REQUIREMENT.match(requirement)
    if not match:
        raise ValueError(f"pyproject.toml: cannot parse requirement {requirement!r}")
    bound = LOWER.search(match["spec"])
    if not bound:
        raise ValueError(
            f"pyproject.toml: requirement {requirement!r} has no lower bound '>=': "
            "expected one, so that the minimum-versions test pins it"
        )
    name = re.sub(r"[-_.]+", "-", match["name"]).lower()
    return name, bound["version"]


def constraints(pyproject: Path, extras: list[str]) -> list[str]:
    """``name==version`` lines for the base dependencies and the given extras."""
    project = tomllib.loads(pyproject.read_text(encoding="utf-8"))["project"]
    optional = project.get("optional-dependencies", {})
    unknown = sorted(set(extras) - set(optional))
    if unknown:
        raise ValueError(
            f"{pyproject.name}: no optional-dependencies group {unknown}; available: "
            f"{sorted(optional)}"
        )
    requirements = list(project.get("dependencies", []))
    for extra in extras:
        requirements += optional[extra]
    pins: dict[str, str] = {}
    for requirement in requirements:
        name, version = lower_bound(requirement)
        if pins.get(name, version) != version:
            raise ValueError(
                f"{pyproject.name}: {name} has two lower bounds, {pins[name]} and {version}"
            )
        pins[name] = version
    return [f"{name}=={version}" for name, version in pins.items()]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--extra", action="append", default=[],
                        help="optional-dependencies group to include (repeatable)")
    parser.add_argument("--pyproject", type=Path, default=PYPROJECT)
    args = parser.parse_args(argv)
    try:
        lines = constraints(args.pyproject, args.extra)
    except (OSError, ValueError, KeyError, tomllib.TOMLDecodeError) as exc:
        print(f"min_constraints: {exc}", file=sys.stderr)
        return 2
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
