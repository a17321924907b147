"""No number the documentation prints from a chaotic run is printed as exact.

Each claim below names where a number stands in the pages under ``docs/`` (a pattern matching
it once in all of them), the
cells it comes from and the quantity. The test runs those cells with their start ensemble
(:mod:`lcp_control.study.ensemble`: the run and six starts moved by 10⁻¹⁵ … 10⁻¹² m) and
decides from the printed digits themselves: a number whose cell spreads across its starts by
more than half a unit of its last printed digit is chaotic there and must be printed as a range
a–b, whose ends are the ensemble's min and max at those digits; an exact number must be the
run's own value at its digits. Every chaotic value is then looked for anywhere else in the
pages on the paper's study, printed bare with its unit.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np
import pytest
from docs_text import page, printed, text

from lcp_control import load_robot, study
from lcp_control.experiment.definition import Experiment
from lcp_control.experiment.scenarios import build_run, record
from lcp_control.sim.engine import simulate_loops
from lcp_control.study.ensemble import START_OFFSETS_M, summarise

#: The cells the claims come from: name → (dotted changes of the experiment, scenario, basis
#: terms).
CELLS = {
    "m1": ({}, "uncertain", 1),
    "uncertain": ({}, "uncertain", 11),
    "uncertain-conventional": ({}, "uncertain-conventional", 11),
    "motor-conventional": ({}, "motor-conventional", 11),
    "lam1e-6": ({"law.lam": 1e-6}, "uncertain", 11),
    "lam1e-5": ({"law.lam": 1e-5}, "uncertain", 11),
    **{f"H20-m{m}": ({"law.basis_horizon": 20.0}, "uncertain", m) for m in (3, 5, 11, 19)},
}
#: The uncertain runs of the long-run study (`examples/long_run.py [--duration 20]`), by name:
#: their length [s]; their saturated fraction and max |P̂| are not kept by study ensembles.
LONG_CELLS = {"T20": 20.0, "T60": 60.0}
LONG_KEYS = {"max_saturation_fraction": 5e-4, "max_abs_coefficient_V": 5e-3}
UNITS = {"C_f_mm": "mm", "final_error_mm": "mm", "max_abs_voltage_command_V": "V",
         "max_saturation_fraction": "%"}
#: A printed value: one number or a range a–b.
VALUE = r"[\d.]+(?:–[\d.]+)?"
MEDIAN_RANGE = r"[\d.]+ \([\d.]+–[\d.]+\)"
#: The conventional law's feedback as the results table prints it.
FEEDBACK = r"x, q, ẋ, I_a, İ_a"


@dataclass(frozen=True)
class Claim:
    where: str             # regex with a group ``v``: the printed number, matched once
    cells: tuple[str, ...]
    key: str
    scale: float = 1.0     # printed = scale × the row's value (100 for a percentage)


def lam_row(lam: str, part: int, unit: str) -> str:
    """Part ``part`` (0 C_f, 1 final error, 2 command) of the uncertain cell of the λ table."""
    before = r"[^/|]+/\s*" * part
    return rf"\| {lam} \|(?:[^|]+\|){{3}} ~ {before}(?P<v>{MEDIAN_RANGE})" + (
        f" {unit}" if unit else r" /")


CLAIMS = (
    Claim(r"m = 1 is worse \(C_f (?P<v>[\d.–]+) mm", ("m1",), "C_f_mm"),
    Claim(r"m = 1 is worse \(C_f [\d.–]+ mm, final error\s+(?P<v>[\d.–]+) mm", ("m1",),
          "final_error_mm"),
    Claim(r"final error\s+[\d.–]+ mm, (?P<v>[\d.–]+) V peak command", ("m1",),
          "max_abs_voltage_command_V"),
    Claim(r"H = T = 10 s: m = 1 gives (?P<v>[\d.–]+) mm", ("m1",), "C_f_mm"),
    Claim(r"\| uncertain \(Ĵ = 0\.5 J, K̂_r = 0\.25 K_r\) \| x, q \| (?P<v>[\d.]+) \|",
          ("uncertain",), "C_f_mm"),
    Claim(r"\| \*\*10⁻⁴\*\* \(default\) \|(?:[^|]+\|){3} (?P<v>[\d.]+) /", ("uncertain",),
          "C_f_mm"),
    Claim(rf"\| uncertain, conventional ~ \| {FEEDBACK} \| (?P<v>{MEDIAN_RANGE}) \|",
          ("uncertain-conventional",), "C_f_mm"),
    Claim(rf"\| uncertain, conventional ~ \| {FEEDBACK} \|(?:[^|]+\|){{3}} "
          rf"(?P<v>{MEDIAN_RANGE}) \|",
          ("uncertain-conventional",), "final_error_mm"),
    Claim(rf"with C_f (?P<v>{VALUE}) mm over its seven starts\. This is",
          ("uncertain-conventional",), "C_f_mm"),
    Claim(rf"95 % of samples at ±40 V, C_f (?P<v>{VALUE}) mm", ("uncertain-conventional",),
          "C_f_mm"),
    Claim(rf"model \((?P<v>{VALUE}) mm over its seven starts, the drives saturated",
          ("uncertain-conventional",), "C_f_mm"),
    Claim(rf"over its seven starts\): C_f (?P<v>{MEDIAN_RANGE}) /", ("uncertain-conventional",),
          "C_f_mm"),
    Claim(r"per-joint K̂_r errors: [\d.–]+ V, 93 %, (?P<v>[\d.–]+) mm", ("motor-conventional",),
          "C_f_mm"),
    Claim(r"per-joint K̂_r errors: (?P<v>[\d.–]+) V, 93 %", ("motor-conventional",),
          "max_abs_voltage_command_V"),
    *(Claim(lam_row(lam, part, unit), (f"lam{name}",), key)
      for lam, name in (("10⁻⁶", "1e-6"), ("10⁻⁵", "1e-5"))
      for part, (key, unit) in enumerate((("C_f_mm", ""), ("final_error_mm", "mm"),
                                          ("max_abs_voltage_command_V", "V")))),
    Claim(rf"at H = 20 s Legendre gives (?P<v>{VALUE}) mm",
          tuple(f"H20-m{m}" for m in (3, 5, 11, 19)), "C_f_mm"),
    Claim(rf"saturates (?P<v>{VALUE}) % of its samples at T = 20 s", ("T20",),
          "max_saturation_fraction", 100.0),
    Claim(r"of its samples at T = 20 s and (?P<v>\d+) % at 60 s", ("T60",),
          "max_saturation_fraction", 100.0),
    Claim(rf"\(max \\\|P̂\\\| (?P<v>{VALUE}) and", ("T20",), "max_abs_coefficient_V"),
    Claim(rf"\(max \\\|P̂\\\| {VALUE} and (?P<v>{VALUE}); ranges", ("T60",),
          "max_abs_coefficient_V"),
    Claim(rf"the paper's law lets it reach (?P<v>{VALUE});", ("T60",), "max_abs_coefficient_V"),
    Claim(r"chatters \((?P<v>[\d–]+) % of the\s+samples saturated at 20 s", ("T20",),
          "max_saturation_fraction", 100.0),
)


@pytest.fixture(scope="module")
def ensembles(tmp_path_factory) -> dict[str, dict]:
    """Each cell's row with its start ensemble: one study per experiment for :data:`CELLS`, and
    the long runs of :data:`LONG_CELLS` as ``examples/long_run.py`` runs them."""
    robot = load_robot("scara")
    rows = {}
    for name, duration in LONG_CELLS.items():
        experiment = Experiment().with_scenario("uncertain").replace({"sim.duration": duration})
        runs = [build_run(experiment.replace({"start.offset": offset}), robot=robot)
                for offset in START_OFFSETS_M]
        members = []
        for run, result in zip(runs, simulate_loops([run.loop() for run in runs], duration,
                                                    experiment.sim.dt), strict=True):
            row = record(run, result)
            members.append({**row, "max_saturation_fraction": max(row["saturation_fraction"])})
        members[0]["ensemble"], _ = summarise(members, LONG_KEYS)
        rows[name] = members[0]
    by_setup: dict[tuple, list[str]] = {}
    for name, (changes, _, _) in CELLS.items():
        by_setup.setdefault(tuple(sorted(changes.items())), []).append(name)
    for k, (changes, names) in enumerate(by_setup.items()):
        cells = [CELLS[name][1:] for name in names]
        plan = study.plan_runs(Experiment().replace(dict(changes)), cells, robot=robot)
        result = study.run_study(plan, tmp_path_factory.mktemp(f"study{k}"), ensemble=True)
        found = {(row["scenario"], row["terms"]): row for row in result.rows}
        for name in names:
            _, scenario, terms = CELLS[name]
            # a scenario without a basis runs once, whatever its terms
            rows[name] = found.get((scenario, terms)) or next(
                row for (s, _), row in found.items() if s == scenario)
    return rows


def located(claim: Claim) -> str:
    found = [m.group("v") for m in re.finditer(claim.where, text())]
    assert len(found) == 1, f"docs: {claim.where!r} matches {len(found)} times, expected once"
    return found[0]


def spread(rows: list[dict], key: str, scale: float = 1.0) -> tuple[float, float]:
    """The smallest and the largest of ``key`` × ``scale`` over the rows' ensembles."""
    return (scale * min(r["ensemble"][key]["min"] for r in rows),
            scale * max(r["ensemble"][key]["max"] for r in rows))


@pytest.mark.parametrize("claim", CLAIMS, ids=lambda c: c.where[:48])
def test_a_chaotic_number_is_printed_as_its_range(claim, ensembles):
    cell = located(claim)
    number = printed(cell)
    rows = [ensembles[name] for name in claim.cells]
    low, high = spread(rows, claim.key, claim.scale)
    tolerance = number.half_digit * (1 + 1e-9)
    if not number.is_range:
        assert len(rows) == 1, f"{cell!r} stands for several cells: expected a range"
        assert high - low <= tolerance, (
            f"the docs print {cell!r} as exact, but its start ensemble spreads over "
            f"{low:.6g}–{high:.6g}: print it as a range")
        assert abs(claim.scale * rows[0][claim.key] - number.low) <= tolerance
    else:
        assert abs(number.low - low) <= tolerance and abs(number.high - high) <= tolerance, (
            f"the docs print {cell!r}; the start ensemble gives {low:.6g}–{high:.6g}")


#: The pages on the paper's study, where the claims' values may recur.
STUDY_PAGES = ("model/choices.md", "reproduction/index.md", "reproduction/what-reproduces.md",
               "reproduction/baselines.md")


def test_no_chaotic_value_is_printed_bare_elsewhere(ensembles):
    """Each chaotic cell's own value and median, at the digits the pages print of it (three
    significant digits or more), with its unit and no range: nowhere in the pages on the
    paper's study."""
    body = "\n".join(page(name) for name in STUDY_PAGES)
    assert body.count("\n|") > 50  # the pages were found
    for claim in CLAIMS:
        rows = [ensembles[name] for name in claim.cells]
        number = printed(located(claim))
        low, high = spread(rows, claim.key, claim.scale)
        if high - low <= number.half_digit * (1 + 1e-9) or claim.key not in UNITS:
            continue
        decimals = int(round(-np.log10(2 * number.half_digit)))
        for row in rows:
            for value in (claim.scale * row[claim.key],
                          claim.scale * row["ensemble"][claim.key]["median"]):
                digits = f"{value:.{decimals}f}"
                if len(digits.replace(".", "").lstrip("0")) < 3:
                    continue  # "14 %", "2.8 mm": too common to tell this cell's from others
                bare = re.escape(digits)
                unit = re.escape(UNITS[claim.key])
                hits = re.findall(rf"(?<![\d.–(]){bare}(?![\d–])(?!\s*\()\s*{unit}(?!\w)", body)
                assert not hits, (f"the docs print {value:.{decimals}f} {unit} bare, a value of a "
                                  f"chaotic cell ({claim.cells}): print its range")
