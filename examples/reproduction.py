"""Which of the paper's relations hold on the shipped SCARA, and which do not: three studies.
==========================================================================================

::

    python examples/reproduction.py grid  --jobs 2   # uncertainty models × laws, payload, bound
    python examples/reproduction.py basis --jobs 2   # sizes from 1, three bases, three windows
    python examples/reproduction.py costs --jobs 2   # RMS / ISE / IAE, with and without offset
    python examples/reproduction.py choices          # the inverse of Ĵ, the start pose, u_r / η̂

Each runs through the study runner of ``lcp-bench`` into ``--out``/<study>/ (resumable), writes
``<study>.json`` there and prints its table. With ``--ensemble`` every cell is run again from
its start moved by 1e-15 … 1e-12 m (:mod:`lcp_control.study.ensemble`): a chaotic cell prints
its median, marked ``~``, and its ranges follow the table.

* ``grid``: the nominal models exact, uncertain (Ĵ = 0.5 J, K̂_r = 0.25 K_r), kinematic (link
  lengths ±10 %, which rotates Ĵ) and motor (K̂_r × 0.6, 1.4, 1.0 joint by joint) × the Legendre
  law, u_r = 0 and the conventional law; then, on the exact model, a 1 kg payload the nominal
  model does not know, picked up at t = 2 s, and a disturbance φ = 0.5 V step at 2 s + 0.3 V
  band-limited noise (20 Hz) on every motor, whose bound the conventional law is told right
  (its true max ‖φ‖, about 2 V) or wrong (0.1 V).
* ``basis``: the nominal and the uncertain Legendre runs with m = 1, 3, 5, 11, 19 terms of the
  Legendre, Chebyshev and Fourier bases over windows H = 5, 10, 20 s (the run is 10 s). m = 1
  is a single adaptive gain, the control that tells whether the series matters.
* ``costs``: the default grid with the arm starting on the path and 20 mm off it, every cost
  definition (RMS = C_f, ISE, IAE, final error), and which definition reproduces the paper's
  ratios nominal → uncertain (0.06892 / 0.03709 = ×1.86) and nominal → u_r = 0
  (0.06941 / 0.03709 = ×1.87), counted as reproduced when within a factor 1.25.
* ``choices``: what the choices table of the docs (docs/model/choices.md) states of the
  paper's study, measured on its runs (``scenarios.paper_study()``): the smallest singular
  value of Ĵ over every step of each run against the threshold of the damped inverse, the
  start pose's inverse kinematics and the other elbow branch, and how large u_r gets against
  η̂ (at the same instant, and peak to peak).

Gallery run: ``python examples/reproduction.py costs --out DIR``
(the documentation build's own run: the cost-definition study, one of the four; ``DIR`` is a fresh
folder of the build).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

from lcp_control import Experiment, LcpError, load_robot, study
from lcp_control.core.files import write_json
from lcp_control.experiment.definition import result_units
from lcp_control.experiment.scenarios import ALL_SCENARIOS, SCENARIOS, Run, build_run, paper_study
from lcp_control.study import report
from lcp_control.study.plan import run_experiment

#: The paper's C_f: nominal, uncertain, u_r = 0.
PAPER = {"nominal": 0.03709, "uncertain": 0.06892, "no-robust": 0.06941}
#: A ratio counts as reproduced within this factor of the paper's.
TOLERANCE = 1.25
PAYLOAD = {"plant.payload.mass": 1.0, "plant.payload.time": 2.0}
PHI = {"plant.disturbance": "step:0.5@2+noise:0.3:20"}
WRONG_BOUND = {**PHI, "law.disturbance_bound": 0.1}


def _run(experiment: Experiment, sizes, scenarios, out: Path, args,
         sweep=()) -> study.StudyResult:
    plan = study.plan_study(experiment, sizes, scenarios,
                            robot=load_robot(experiment.robot.source), sweep=sweep)
    return study.run_study(plan, out, jobs=args.jobs, force=args.force, ensemble=args.ensemble,
                           command=[Path(__file__).name, *sys.argv[1:]])


def _saturated(row: dict) -> float:
    return max(row["saturation_fraction"])


ROW_COLUMNS = (
    ("case", "<44", lambda r: r["case"]),
    ("C_f [mm]", ">9", lambda r: report.robust_cell(r, "C_f_mm", ".4f")),
    ("final [mm]", ">10", lambda r: report.robust_cell(r, "final_error_mm", ".3f")),
    ("max|v| cmd [V]", ">14", lambda r: report.robust_cell(r, "max_abs_voltage_command_V", ".1f")),
    ("saturated", ">9", lambda r: f"{_saturated(r):.3f}"),
    ("TV [V/s]", ">9", lambda r: f"{r['voltage_variation_V_per_s']:.0f}"),
)
#: With --ensemble: the ranges of the chaotic cells over their start ensembles.
RANGE_COLUMNS = (
    ("case (chaotic)", "<44", lambda r: r["case"]),
    ("C_f range [mm]", ">15", lambda r: report.range_cell(r, "C_f_mm", ".4f")),
    ("final range [mm]", ">16", lambda r: report.range_cell(r, "final_error_mm", ".3f")),
    ("max|v| cmd range [V]", ">20",
     lambda r: report.range_cell(r, "max_abs_voltage_command_V", ".1f")),
)


def _print_ranges(rows: list[dict]) -> None:
    """The chaotic rows' ranges (rows with ``case``), after a table; nothing without them."""
    chaotic = [r for r in rows if r.get("chaotic")]
    if chaotic:  # table() would repeat its legend
        header = "  ".join(f"{h:{fmt}}" for h, fmt, _ in RANGE_COLUMNS)
        print("\n" + header + "\n" + "-" * len(header))
        for row in chaotic:
            print("  ".join(f"{cell(row):{fmt}}" for _, fmt, cell in RANGE_COLUMNS))


def grid(args) -> None:
    out = args.out / "grid"
    rows = []
    result = _run(Experiment(), [11], ALL_SCENARIOS, out / "models", args)
    rows += [{**r, "case": r["scenario"]} for r in result.rows]
    for label, folder, changes, scenarios in (
            ("payload 1 kg at 2 s", "payload", PAYLOAD, ("nominal", "no-robust", "conventional")),
            ("φ, true bound", "phi", PHI, ("nominal", "no-robust", "conventional")),
            ("φ, bound stated 0.1 V", "phi-wrong-bound", WRONG_BOUND, ("conventional",))):
        result = _run(Experiment().replace(changes), [11], scenarios, out / folder, args)
        for r in result.rows:
            bound = r["controller_parameters"].get("disturbance_bound")
            extra = "" if bound is None or not r["disturbance"]["phi"] else f" ({bound:.2f} V)"
            rows.append({**r, "case": f"{r['scenario']}, {label}{extra}"})
    rows = [{**r, "best": False, "shared": False} for r in rows]  # no marks of size studies
    write_json(out / "grid.json", {"rows": rows})
    print(report.table(rows, ROW_COLUMNS))
    _print_ranges(rows)


def basis(args) -> None:
    out = args.out / "basis"
    rows = []
    for name in ("legendre", "chebyshev", "fourier"):
        result = _run(Experiment().replace({"law.basis": name}), [1, 3, 5, 11, 19],
                      ("nominal", "uncertain"), out / name, args,
                      sweep=(("law.basis_horizon", (5.0, 10.0, 20.0)),))
        rows += [{**r, "best": False, "shared": False} for r in result.rows]
    write_json(out / "basis.json", {"rows": rows})
    table = []
    for model in ("nominal", "uncertain"):
        for name in ("legendre", "chebyshev", "fourier"):
            for horizon in (5.0, 10.0, 20.0):
                cells = {r["terms"]: r for r in rows if r["scenario"] == model
                         and r["basis"] == name and r["law.basis_horizon"] == horizon}
                table.append({"model": model, "basis": name, "H": horizon,
                              **{f"m{m}": report.robust_cell(cells[m], "C_f_mm", ".4f")
                                 for m in (1, 3, 5, 11, 19)},
                              "sat": max(_saturated(c) for c in cells.values())})
    columns = (("model", "<10", lambda r: r["model"]), ("basis", "<10", lambda r: r["basis"]),
               ("H [s]", ">5", lambda r: f"{r['H']:g}"),
               *((f"m = {m}", ">9", lambda r, m=m: r[f"m{m}"]) for m in (1, 3, 5, 11, 19)),
               ("saturated", ">9", lambda r: f"{r['sat']:.3f}"))
    print(report.table(table, columns))
    print("C_f [mm] of 10 s runs; m = 1 is one constant coefficient (a plain adaptive gain)")
    _print_ranges([{**r, "case": f"{r['scenario']}, {r['basis']}, "
                                 f"H = {r['law.basis_horizon']:g} s, m = {r['terms']}"}
                   for r in rows])


def _ratio_rows(rows: list[dict]) -> list[dict]:
    out = []
    for offset in (0.0, 0.02):
        here = {r["scenario"]: r for r in rows if r["start.offset"] == offset}
        for key, label in (("rms_m", "RMS (C_f)"), ("ise_m2s", "ISE"), ("iae_ms", "IAE"),
                           ("final_error_mm", "final error")):
            entry = {"offset_mm": 1e3 * offset, "definition": label}
            for scenario in ("uncertain", "no-robust"):
                ratio = here[scenario][key] / here["nominal"][key]
                paper = PAPER[scenario] / PAPER["nominal"]
                entry[f"{scenario}_ratio"] = ratio
                entry[f"{scenario}_holds"] = abs(math.log(ratio / paper)) < math.log(TOLERANCE)
            out.append(entry)
    return out


def costs(args) -> None:
    out = args.out / "costs"
    result = _run(Experiment(), [11], SCENARIOS, out, args,
                  sweep=(("start.offset", (0.0, 0.02)),))
    rows = [{**r, "best": False, "shared": False} for r in result.rows]
    ratios = _ratio_rows(rows)
    write_json(out / "costs.json", {"units": result_units(),
                                    "rows": rows, "ratios": ratios,
                                    "paper_C_f": PAPER, "tolerance_ratio": TOLERANCE})
    columns = (
        ("offset", ">6", lambda r: f"{1e3 * r['start.offset']:g} mm"),
        ("scenario", "<22", lambda r: r["scenario"]),
        ("RMS = C_f [mm]", ">14", lambda r: report.robust_cell(r, "C_f_mm", ".4f")),
        ("ISE [mm²·s]", ">11", lambda r: f"{1e6 * r['ise_m2s']:.4f}"),
        ("IAE [mm·s]", ">10", lambda r: report.robust_cell(r, "iae_ms", ".3f", 1e3)),
        ("final [mm]", ">10", lambda r: report.robust_cell(r, "final_error_mm", ".3f")),
    )
    print(report.table(rows, columns))
    _print_ranges([{**r, "case": f"{1e3 * r['start.offset']:g} mm, {r['scenario']}"}
                   for r in rows])
    mark = {True: "yes", False: "no"}
    columns = (
        ("offset", ">6", lambda r: f"{r['offset_mm']:g} mm"),
        ("definition", "<12", lambda r: r["definition"]),
        ("uncertain / nominal", ">19", lambda r: f"×{r['uncertain_ratio']:.2f}"),
        ("(paper ×1.86)", ">13", lambda r: mark[r["uncertain_holds"]]),
        ("u_r = 0 / nominal", ">17", lambda r: f"×{r['no-robust_ratio']:.2f}"),
        ("(paper ×1.87)", ">13", lambda r: mark[r["no-robust_holds"]]),
    )
    print()
    print(report.table(ratios, columns))
    print(f"'yes': within a factor {TOLERANCE} of the paper's ratio")


def _smallest_singular_values(run: Run, q: np.ndarray) -> np.ndarray:
    """σ_min(Ĵ(q)) [m/rad or m/m] of the run's nominal model at every row of ``q``."""
    nominal = run.controller.nominal
    return np.array([np.linalg.svd(nominal.jacobian(qk), compute_uv=False)[-1] for qk in q])


def choices(args) -> None:
    experiment = Experiment()
    robot = load_robot(experiment.robot.source)
    rows = []
    for scenario, terms in paper_study():
        run = build_run(run_experiment(experiment, scenario, terms), robot=robot)
        result = run.simulate()
        summary = result.summary()
        sigma = _smallest_singular_values(run, result.q)
        k = int(np.argmin(sigma))
        nominal = run.controller.nominal
        rows.append({"run": f"{scenario}, {terms} terms", "sigma_min_m": float(sigma[k]),
                     "at_s": float(result.t[k]),
                     "singular_threshold_m": nominal.singular_threshold,
                     "inverse_damping_m": nominal.damping,
                     "near_singular_fraction": float(np.mean(result.near_singular)),
                     **{key: summary[key] for key in ("max_robust_voltage_V", "max_bound_V",
                                                      "max_robust_to_bound_ratio")}})
    (args.out / "choices").mkdir(parents=True, exist_ok=True)
    write_json(args.out / "choices" / "choices.json", {"runs": rows})

    def ratio(r: dict, key: str) -> str:
        return "-" if r[key] is None else f"{100 * r[key]:.2f} %"

    print(report.table(rows, (
        ("run", "<34", lambda r: r["run"]),
        ("min σ(Ĵ) [m]", ">12", lambda r: f"{r['sigma_min_m']:.4f}"),
        ("at t [s]", ">8", lambda r: f"{r['at_s']:.3f}"),
        ("threshold [m]", ">13", lambda r: f"{r['singular_threshold_m']:g}"),
        ("δ [m]", ">6", lambda r: f"{r['inverse_damping_m']:g}"),
        ("damped", ">6", lambda r: f"{r['near_singular_fraction']:.3f}"),
        ("max ‖u_r‖ [V]", ">13", lambda r: report.robust_cell(r, "max_robust_voltage_V", ".4f")),
        ("max |η| [V]", ">11", lambda r: report.robust_cell(r, "max_bound_V", ".4f")),
        ("peak/peak", ">9", lambda r: "-" if r["max_robust_voltage_V"] is None
         else f"{100 * r['max_robust_voltage_V'] / r['max_bound_V']:.2f} %"),
        ("same instant", ">12", lambda r: ratio(r, "max_robust_to_bound_ratio")))))
    print("min σ(Ĵ): smallest singular value of the nominal Ĵ over every step; damped: fraction "
          "of samples below the threshold (the damped inverse); peak/peak: max ‖u_r‖ / max |η|; "
          "same instant: max over t of ‖u_r(t)‖ / |η(t)|")

    q0 = build_run(experiment, robot=robot).q0
    target = robot.tip_position(q0)
    guess = experiment.start.guess
    other = np.array(guess) * np.array([1.0, -1.0, 1.0])  # the elbow's other side
    q1, residual = robot.inverse_kinematics(target, other)
    print(f"\nstart: q0 = {np.round(q0, 6).tolist()} (from start.guess = {list(guess)}), "
          f"tip {np.round(target, 6).tolist()} m; from {other.tolist()} the other branch "
          f"q = {np.round(q1, 6).tolist()} (residual {residual:.1e} m)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("study", choices=("grid", "basis", "costs", "choices"))
    parser.add_argument("--out", type=Path, default=Path("out/reproduction"))
    parser.add_argument("--jobs", type=int, default=1, help="local processes")
    parser.add_argument("--force", action="store_true", help="redo the runs finished in --out")
    parser.add_argument("--ensemble", action="store_true",
                        help="run every cell again from starts moved by 1e-15 … 1e-12 m and "
                             "report a chaotic cell as its median (~) and range "
                             "(lcp_control.study.ensemble)")
    args = parser.parse_args()
    try:
        {"grid": grid, "basis": basis, "costs": costs, "choices": choices}[args.study](args)
    except LcpError as exc:
        sys.exit(f"{parser.prog}: error: {exc}")


if __name__ == "__main__":
    main()
