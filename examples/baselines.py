"""The literature's baselines next to the paper's three laws, on the SCARA circle.
===============================================================================

Runs the grid {exact, uncertain nominal model (Ĵ = 0.5 J, K̂_r = 0.25 K_r)} × {Legendre law,
u_r = 0, conventional law with the known bound of eq. (8), Fourier function approximation of
F, computed torque with a PI current loop, the fixed bound ρ at each of RHO_V} on the default
experiment (10 s, dt = 2 ms), every cell at the start ensemble of
:data:`lcp_control.study.ensemble.START_OFFSETS_M`: a cell whose printed digits move across
its starts is chaotic and is printed as its median (marked ``~``) and its range. The ρ grid is
set around the Legendre law's η̂, which the script measures first and prints. Writes
``baselines.json`` (every key with its unit) and prints the table.

::

    python examples/baselines.py              # writes out/baselines/baselines.json
    python examples/baselines.py --out DIR

Gallery run: ``python examples/baselines.py --out DIR``
(the documentation build's own run: the whole study; ``DIR`` is a fresh folder of the build).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import lcp_control as lc
from lcp_control.control import baselines
from lcp_control.experiment import scenarios
from lcp_control.experiment.definition import result_units
from lcp_control.sim.metrics import COST_DEFINITION
from lcp_control.study import report, sweeps
from lcp_control.study.ensemble import START_OFFSETS_M, summarise

#: The fixed bounds [V]: around the Legendre law's η̂ (≈ 0.7 V exact, ≈ 5 V uncertain model).
RHO_V = (0.5, 1.0, 2.0, 5.0, 10.0)
#: The paper's laws: scenario of each model.
PAPER = {"Legendre": ("nominal", "uncertain"), "u_r = 0": ("no-robust", "uncertain-no-robust"),
         "conventional": ("conventional", "uncertain-conventional")}
MODELS = ("exact", "uncertain")
SIGNALS = {"x": "X", "q": "q", "x_dot": "Ẋ", "q_dot": "q̇", "i": "I_a", "di": "İ_a"}

COLUMNS = (
    ("law", "<22", lambda r: r["law"]),
    ("model", "<9", lambda r: r["model"]),
    ("feedback", "<18", lambda r: r["feedback_needed"]),
    ("C_f [mm]", ">9", lambda r: report.robust_cell(r, "C_f_mm", ".4f")),
    ("final [mm]", ">10", lambda r: report.robust_cell(r, "final_error_mm", ".4f")),
    ("max|v| [V]", ">10", lambda r: report.robust_cell(r, "max_abs_voltage_command_V", ".1f")),
    ("sat", ">5", lambda r: f"{max(r['saturation_fraction']):.2f}"),
)
RANGES = (
    ("law (chaotic)", "<22", lambda r: r["law"]),
    ("model", "<9", lambda r: r["model"]),
    ("C_f range [mm]", ">15", lambda r: report.range_cell(r, "C_f_mm", ".4f")),
    ("final range [mm]", ">17", lambda r: report.range_cell(r, "final_error_mm", ".4f")),
    ("max|v| range [V]", ">17", lambda r: report.range_cell(r, "max_abs_voltage_command_V",
                                                          ".1f")),
)


def baseline_laws(experiment: lc.Experiment) -> list[tuple[str, type, dict]]:
    """(label, class, parameters) of every baseline cell of a model: the function
    approximation with the circle's period and the Legendre law's γ, the fixed bounds with its
    λ (the experiment's, else the defaults of its factory, lcp_control/control/builtin.py)."""
    gamma, lam = (experiment.law.parameters.get(name, sweeps.default_value(f"law.{name}"))
                  for name in ("gamma", "lam"))
    laws = [("function approximation", baselines.FunctionApproximationLaw,
             {"fundamental_period": experiment.path.period, "gamma": gamma}),
            ("computed torque + PI", baselines.ComputedTorqueLaw, {})]
    return laws + [(f"fixed bound ρ = {rho:g} V", baselines.FixedBoundLaw,
                    {"rho": rho, "lam": lam}) for rho in RHO_V]


def ensemble(experiment: lc.Experiment, scenario: str, law=None, *, robot: lc.Robot):
    """The cell's runs at every start of START_OFFSETS_M, in one batch: the scenario's own law,
    or ``law(nominal, kp, **parameters)`` = (class, parameters) on the scenario's nominal model,
    one law object shared by the batch (``lc.simulate_batch(..., laws=...)``). Returns each
    run's law parameters (``describe()``) and results."""
    base = experiment.with_scenario(scenario)
    members = [base.replace({"start.offset": base.start.offset + offset})
               for offset in START_OFFSETS_M]
    laws = None
    if law is not None:
        cls, parameters = law
        nominal = scenarios.build_run(base, robot=robot).controller.nominal
        laws = [cls(nominal, base.law.kp, **parameters)] * len(members)  # shared: one batch
    results = lc.simulate_batch(members, laws=laws, robot=robot)
    return [r.controller for r in results], results


def cell(label: str, model: str, described, results) -> dict:
    """One row: the unperturbed run's summary, its ensemble and the law's parameters."""
    members = [r.summary() for r in results]
    row = {"law": label, "model": model, **members[0],
           "feedback_needed": ", ".join(SIGNALS[s] for s in members[0]["feedback"]),
           "controller_parameters": described[0]}
    row["ensemble"], row["chaotic"] = summarise(members)
    return row


def measure_bound(experiment: lc.Experiment, robot: lc.Robot) -> dict:
    """The Legendre law's η̂ [V] over each model's run: median and max."""
    out = {}
    for model, scenario in zip(MODELS, PAPER["Legendre"], strict=True):
        bound = lc.simulate(experiment.with_scenario(scenario), robot=robot).bound
        out[model] = {"median_V": float(np.median(bound)), "max_V": float(np.max(bound))}
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out/baselines"), help="output folder")
    args = parser.parse_args()
    experiment = lc.Experiment()
    robot = lc.load_robot(experiment.robot.source, experiment.robot.tip)

    eta = measure_bound(experiment, robot)
    print("Legendre law's η̂: " + "; ".join(
        f"{m} model median {e['median_V']:.2f} V, max {e['max_V']:.2f} V" for m, e in eta.items())
        + f"  →  ρ = {', '.join(f'{r:g}' for r in RHO_V)} V")

    rows = []
    for index, model in enumerate(MODELS):
        for label, scenario in PAPER.items():
            rows.append(cell(label, model, *ensemble(experiment, scenario[index], robot=robot)))
        reference = PAPER["u_r = 0"][index]  # the scenario whose nominal model the law gets
        for label, cls, parameters in baseline_laws(experiment):
            rows.append(cell(label, model, *ensemble(experiment, reference, (cls, parameters),
                                                     robot=robot)))

    print()
    print(report.table(rows, COLUMNS))
    chaotic = [r for r in rows if r["chaotic"]]
    if chaotic:  # their ranges over the ensemble (table() would repeat its legend)
        header = "  ".join(f"{h:{fmt}}" for h, fmt, _ in RANGES)
        print("\n" + header + "\n" + "-" * len(header))
        for row in chaotic:
            print("  ".join(f"{cell(row):{fmt}}" for _, fmt, cell in RANGES))
    print(f"\nmax|v|: commanded, before the drives clip it at ±40 V; sat: largest fraction of "
          f"samples over the limit, per joint\n{COST_DEFINITION}")
    args.out.mkdir(parents=True, exist_ok=True)
    path = report.write_json(args.out / "baselines.json", {
        "cost_definition": COST_DEFINITION, "units": result_units(),
        "experiment": experiment.to_data(), "legendre_bound": eta,
        "rho_grid_V": list(RHO_V), "runs": rows})
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
