"""Which arms of example-robot-data the toolkit loads by name, and why the others are refused.
===========================================================================================

::

    python examples/arm_survey.py

Lists every URDF file of example-robot-data, the name :func:`lcp_control.load_robot` reaches it
by (:func:`lcp_control.model.loading.example_robots`; a file whose name another file takes has
none), and what loading it gives: its degrees of freedom, or the one-line reason it is refused.
The arms with at least 2 degrees of freedom are those ``examples/arm_tracking.py --robot NAME``
runs (the arm table of the docs, docs/reproduction/arms.md); prints the counts at the end.

Gallery run: ``python examples/arm_survey.py``
(the documentation build's own run: the whole survey, as above).
"""

from __future__ import annotations

import warnings
from collections import Counter

from lcp_control import LcpError, load_robot
from lcp_control.model.loading import example_robot_data_share, example_robots


def main() -> None:
    share = example_robot_data_share()
    if share is None:
        raise SystemExit("arm_survey.py: example-robot-data is not installed")
    files = sorted(share.rglob("*.urdf"))
    by_file: dict = {}
    for name, path in sorted(example_robots().items(), key=lambda item: -len(item[0])):
        by_file[path.resolve()] = name  # the shortest of a file's names

    outcome: Counter[str] = Counter()
    for path in files:
        name = by_file.get(path.resolve())
        if name is None:
            print(f"{path.name:45s} (no name of its own: another file takes it)")
            outcome["no name"] += 1
            continue
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                robot = load_robot(name)
            except LcpError as exc:
                reason = str(exc).splitlines()[0].replace(f"{path}: ", "")
                print(f"{name:45s} refused: {reason[:150]}")
                outcome["refused"] += 1
                continue
        kind = "runs" if robot.nv >= 2 else "fewer than 2 DOF"
        print(f"{name:45s} {robot.nv:2d} DOF, tip {robot.tip!r}")
        outcome[kind] += 1
    print(f"\n{len(files)} files: {outcome['runs']} load with ≥ 2 DOF, "
          f"{outcome['fewer than 2 DOF']} with fewer, {outcome['refused']} refused, "
          f"{outcome['no name']} without a name of their own")


if __name__ == "__main__":
    main()
