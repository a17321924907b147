"""Start-perturbation ensembles: which cells of a study are chaotic, and their ranges.

A run whose voltage chatters (u_r switching outside its boundary layer, drives at ±v_max) is
sensitive to rounding: its C_f moves in the third or fourth digit when its start moves by
10⁻¹⁵ m. Printing one such run's digits would claim a precision it does not have. So every cell
of a study is run again with its start moved by each offset of :data:`START_OFFSETS_M` along
the path plane's first axis (``start.offset``; the path and everything else
unchanged), and a cell is **chaotic** when one of :data:`PRINTED` moves across the ensemble by
more than half a unit of the digit the table prints. A chaotic cell is reported as the median
and the range [min, max] over the ensemble (the unperturbed run is one of its members); the
other cells print their own run, which every member agrees with to the printed digits.

Each row gains ``ensemble`` (the offsets and, per quantity, its median, min and max over the
members) and ``chaotic`` (bool).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from lcp_control.study.execution import simulate_specs
from lcp_control.study.results import ENSEMBLE_KEYS, StudyResult

#: The ensemble's start offsets [m] (start.offset is ≥ 0): the run itself and six
#: perturbations ≤ 10⁻¹² m.
START_OFFSETS_M = (0.0, 1e-15, 3e-15, 1e-14, 1e-13, 3e-13, 1e-12)
#: The quantities compared across the ensemble (results.ENSEMBLE_KEYS), and half a unit of the
#: last digit the tables print of each (C_f, IAE, final error: 4 decimals in mm, mm·s;
#: command: 1 decimal in V).
PRINTED = dict(zip(ENSEMBLE_KEYS, (5e-5, 5e-8, 5e-5, 0.05), strict=True))


def add_ensembles(result: StudyResult, *, threads: int = 1) -> None:
    """Run every distinct cell of ``result`` at the perturbed starts and attach ``ensemble``
    and ``chaotic`` to its rows (in place). Monte-Carlo studies are ensembles already and are
    left alone."""
    plan = result.plan
    if plan.variation is not None:
        return
    specs = {spec.key: spec for spec in plan.runs}
    keys = [key for key in dict.fromkeys(row["key"] for row in result.rows)
            for _ in START_OFFSETS_M[1:]]
    moved = [dataclasses.replace(specs[key], experiment=specs[key].experiment.replace(
                 {"start.offset": specs[key].experiment.start.offset + offset}))
             for key in dict.fromkeys(keys) for offset in START_OFFSETS_M[1:]]
    by_key: dict[str, list[dict]] = {}
    for key, row in zip(keys, simulate_specs(moved, plan.robot, plan, threads=threads),
                        strict=True):
        by_key.setdefault(key, []).append(row)
    for row in result.rows:
        row["ensemble"], row["chaotic"] = summarise([row, *by_key[row["key"]]])


def summarise(members: list[dict], printed: dict[str, float] | None = None
              ) -> tuple[dict, bool]:
    """The ``ensemble`` entry of a cell from its members' rows (the unperturbed run first),
    and whether it is chaotic: whether one of ``printed`` (key → half a unit of its printed
    digit; default :data:`PRINTED`) spreads by more across the members."""
    entry: dict = {"start_offsets_m": list(START_OFFSETS_M)}
    chaotic = False
    for key, half_digit in (PRINTED if printed is None else printed).items():
        values = np.array([np.nan if m[key] is None else m[key] for m in members], dtype=float)
        entry[key] = {"median": float(np.median(values)), "min": float(np.min(values)),
                      "max": float(np.max(values))}
        spread = float(np.max(values) - np.min(values))
        chaotic |= not np.isfinite(spread) or spread > half_digit
    return entry, bool(chaotic)
