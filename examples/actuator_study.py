"""Friction and flexibility: which law copes? The SCARA's laws on drives as they are.
==================================================================================

Robust laws exist to absorb what the nominal model leaves out; here the true plant gets what
no nominal model of the grid knows (:mod:`lcp_control.model.drive`), and every law of the grid runs
on it: the Legendre law, u_r = 0 and the conventional law of eq. (8), each with the exact and
the uncertain nominal model (the six scenarios of :mod:`lcp_control.experiment.scenarios`).

Conditions (every value on the motor side of the gear, the same for each joint):

* friction off, realistic, 2× realistic. Realistic is the PUMA 560's motor-side Coulomb
  friction (Corke & Armstrong-Hélouvry 1994, joint 1: τ_C = +0.395 / −0.435 N·m, mean
  0.415 N·m, made symmetric) scaled to the same armature current on this toolkit's motor:
  F_c = 0.415 N·m × K_b / K_m,PUMA = 0.415 × 0.26 / 0.228 = 0.47 N·m. The PUMA set has no
  Stribeck data: F_s = 1.3 F_c and v_s = 1 rad/s (0.02 rad/s at the joint) are assumptions,
  and its viscous 1.5e-3 N·m·s/rad is already the motor's own B_m = 1e-3, so F_v = 0;
* joints rigid, realistic, soft. Realistic is the Manutec r3's gear spring of the Modelica
  robot library (RobotR3.Utilities.GearType1, joint 1: c = 43 N·m/rad, d = 0.005 N·m·s/rad;
  its SpringDamper sits between the motor flange and the IdealGear of ratio 105, so these are
  motor-side values) behind this toolkit's gear r = 0.02 instead of 1/105, so
  K = c/r² = 1.1e5 N·m/rad at the joint; soft is a tenth of it (c = 4.3, d = 0.0005; a belt
  drive). The same model's motor-side Coulomb friction, Rv0 = 0.4 N·m, is close to the
  PUMA level above;
* backlash 0 and realistic, b = 0.05 rad at the motor = 1 mrad (3.4 arcmin) at the joint, a
  precision planetary gearhead's (neither literature set states one; with rigid joints there
  is no gear to play, so backlash runs only with a flexible gear).

RK4 at dt = 0.125 ms (the stability check of :func:`lcp_control.model.drive.check_drive_step` with
2× friction on a rotor and tanh's scale v_ε = 0.5 rad/s at the motor), 10 s, the paper's
continuous-time feedback. ``--convergence`` also reruns the realistic friction + flexible +
backlash condition at dt/2, at dt/2 with v_ε/2 and at dt/2 with the backlash's rounded corner
w/2: C_f's change is the step's and the two regularisations' error; and with LuGre's sticking
friction (``plant.drive.friction.model = "lugre"``) in place of tanh, the model's own
difference.

Writes into ``--out``: each condition's study files (``<condition>/runs``, ``results.*``),
``actuator_study.json`` (one row per run), ``actuator_study.png`` (C_f, final error and the
chattering index per condition and law) and prints the tables.

::

    python examples/actuator_study.py --jobs 2 --convergence    # 90 runs into ./out/actuator

Gallery run: ``python examples/actuator_study.py --duration 0.2 --out DIR``
(the documentation build's own run: every condition and law runs 0.2 s instead of 10 s, so the
figure shows the start of the runs; ``DIR`` is a fresh folder of the build).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from lcp_control import Experiment, LcpError, study
from lcp_control.core.files import write_figure, write_json
from lcp_control.experiment import scenarios
from lcp_control.experiment.definition import result_units
from lcp_control.present import plots as plotting
from lcp_control.study import report

#: (scenario, law, model) of the six controllers of the grid.
CONTROLLERS = tuple((scenario, law, model) for scenario, law, _, model in scenarios.GRID)
#: PUMA 560 joint 1 (motor side), scaled to the same current: F_c [N·m].
COULOMB = 0.415 * 0.26 / 0.228
#: The dotted fields of the drive (motor side) that the conditions set.
FR, GEAR = "plant.drive.friction.", "plant.drive.flexibility."
FRICTION = {
    "off": {},
    "realistic": {FR + "coulomb": COULOMB, FR + "static": 1.3 * COULOMB},
    "2x": {FR + "coulomb": 2 * COULOMB, FR + "static": 2 * 1.3 * COULOMB},
}
#: Manutec r3 joint 1 gear spring (motor side) [N·m/rad], [N·m·s/rad].
SPRING, DAMPER = 43.0, 0.005
JOINTS = {
    "rigid": {},
    "realistic": {GEAR + "stiffness": SPRING, GEAR + "damping": DAMPER},
    "soft": {GEAR + "stiffness": SPRING / 10, GEAR + "damping": DAMPER / 10},
}
BACKLASH = {"0": 0.0, "realistic": 0.05}
DT = 1.25e-4
COMMON = {"sim.dt": DT, FR + "stribeck_velocity": 1.0, FR + "smoothing": 0.5,
          FR + "side": "motor"}


def conditions() -> list[tuple[str, dict, dict]]:
    """(name, labels, experiment changes) of every condition; backlash only with a gear
    spring."""
    out = []
    for f_name, friction in FRICTION.items():
        for j_name, joints in JOINTS.items():
            for b_name, backlash in BACKLASH.items():
                if j_name == "rigid" and backlash:
                    continue
                changes = {**COMMON, **friction, **joints}
                if backlash:
                    changes[GEAR + "backlash"] = backlash
                name = f"friction-{f_name}_joints-{j_name}_backlash-{b_name}"
                out.append((name, {"friction_level": f_name, "joints": j_name,
                                   "backlash_level": b_name},
                            changes))
    return out


def condensed(labels: dict, changes: dict, rows: list[dict]) -> list[dict]:
    """One row per run with what the study compares (lengths in mm, voltages in V)."""
    names = {scenario: (law, model) for scenario, law, model in CONTROLLERS}
    out = []
    for row in rows:
        law, model = names[row["scenario"]]
        out.append({
            **labels, "law": law, "model": model, "scenario": row["scenario"],
            FR + "coulomb": changes.get(FR + "coulomb", 0.0),
            GEAR + "stiffness": changes.get(GEAR + "stiffness"),
            GEAR + "backlash": changes.get(GEAR + "backlash", 0.0),
            "C_f_mm": row["C_f_mm"], "final_error_mm": row["final_error_mm"],
            # a chattering run: the median and range over starts moved by ≤ 1e-12 m
            "chaotic": row.get("chaotic", False), "ensemble": row.get("ensemble"),
            "saturation_fraction": max(row["saturation_fraction"]),
            "chattering_V_per_s": row["voltage_variation_V_per_s"],
            "voltage_above_50Hz_rms_V": row["voltage_hf_rms_V"],
            "max_abs_voltage_command_V": row["max_abs_voltage_command_V"],
            "diverged": row["diverged"],
        })
    return out


def label(row: dict) -> str:
    return f"{row['friction_level']} / {row['joints']} / {row['backlash_level']}"


def grid_table(runs: list[dict], key: str, fmt: str) -> str:
    """One line per condition, one column per controller."""
    by = {(label(r), r["scenario"]): r for r in runs}
    lines = list(dict.fromkeys(label(r) for r in runs))
    rows = [{"condition": c, **{s: by[(c, s)] for s, _, _ in CONTROLLERS}} for c in lines]

    def cell(scenario):
        def value(row):
            run = row[scenario]
            if run["diverged"]:
                return "diverged"
            if run["chaotic"] and key in run["ensemble"]:
                span = run["ensemble"][key]
                return (f"{span['median']:{fmt}}~ ({span['min']:{fmt}}–{span['max']:{fmt}})")
            return format(run[key], fmt)
        return value
    columns = [("friction / joints / backlash", "<32", lambda r: r["condition"])]
    columns += [(f"{law[:5]}. {model[:3]}.", ">26", cell(s)) for s, law, model in CONTROLLERS]
    return report.table(rows, columns)


def figure(runs: list[dict]):
    keys = (("C_f_mm", "C_f [mm]"), ("final_error_mm", "final error [mm]"),
            ("chattering_V_per_s", "total variation of v [V/s]"))
    names = list(dict.fromkeys(label(r) for r in runs))
    by = {(label(r), r["scenario"]): r for r in runs}
    fig, axes = plotting.subplots(len(keys), 1, figsize=(13, 11), layout="constrained",
                                  squeeze=False)
    width = 0.8 / len(CONTROLLERS)
    x = np.arange(len(names))
    for ax, (key, text) in zip(axes[:, 0], keys, strict=True):
        for k, (scenario, law, model) in enumerate(CONTROLLERS):
            values = [np.nan if by[(n, scenario)]["diverged"] else by[(n, scenario)][key]
                      for n in names]
            ax.bar(x + (k - 2.5) * width, values, width, label=f"{law}, {model}",
                   hatch="" if model == "exact" else "//")
        ax.set(ylabel=text, yscale="log")
        ax.set_xticks(x, names, rotation=30, ha="right", fontsize=7)
        ax.grid(alpha=0.3, axis="y")
    axes[0, 0].legend(fontsize=7, ncol=2)
    fig.suptitle("SCARA, six laws × friction / joints / backlash (motor side; missing bar: "
                 "diverged)", fontsize=10)
    return fig


def convergence(out: Path, duration: float, jobs: int, force: bool) -> list[dict]:
    """C_f of realistic friction + realistic joints + backlash at (dt, v_ε, w), (dt/2, v_ε, w),
    (dt/2, v_ε/2, w) and (dt/2, v_ε, w/2) (w the backlash's rounded corner), and with LuGre's
    sticking friction in place of tanh at dt, for the uncertain model's three laws."""
    base = {**COMMON, **FRICTION["realistic"], **JOINTS["realistic"],
            GEAR + "backlash": BACKLASH["realistic"]}
    rows = []
    for name, changes in (("dt", {}), ("dt-half", {"sim.dt": DT / 2}),
                          ("dt-half_smoothing-half", {"sim.dt": DT / 2, FR + "smoothing": 0.25}),
                          ("dt-half_corner-half", {"sim.dt": DT / 2, GEAR + "corner": 0.05}),
                          ("lugre", {FR + "model": "lugre"})):
        experiment = Experiment().replace({"sim.duration": duration, **base, **changes})
        plan = study.plan_study(experiment, [11],
                                [s for s, _, m in CONTROLLERS if m == "uncertain"])
        result = study.run_study(plan, out / "convergence" / name, jobs=jobs, force=force)
        drive = experiment.plant.drive
        for row in result.rows:
            rows.append({"case": name, "scenario": row["scenario"], "sim.dt": experiment.sim.dt,
                         FR + "smoothing": drive.friction.smoothing,
                         GEAR + "corner": drive.flexibility.corner,
                         FR + "model": drive.friction.model, "C_f_mm": row["C_f_mm"]})
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=10.0, help="run length [s]")
    parser.add_argument("--convergence", action="store_true",
                        help="also rerun one condition at dt/2, v_ε/2, w/2 and with LuGre")
    parser.add_argument("--out", type=Path, default=Path("out/actuator"), help="output folder")
    parser.add_argument("--jobs", type=int, default=1, help="local processes")
    parser.add_argument("--force", action="store_true", help="redo the runs finished in --out")
    try:
        run(parser.parse_args())
    except LcpError as exc:
        parser.exit(1, f"{parser.prog}: error: {exc}\n")


def run(args: argparse.Namespace) -> None:
    runs, wall, simulated = [], 0.0, 0
    for name, labels, changes in conditions():
        experiment = Experiment().replace({"sim.duration": args.duration, **changes})
        plan = study.plan_study(experiment, [11], [s for s, _, _ in CONTROLLERS])
        result = study.run_study(plan, args.out / name, jobs=args.jobs, force=args.force,
                                 ensemble=True, command=[Path(__file__).name, *sys.argv[1:]])
        runs += condensed(labels, changes, result.rows)
        wall += result.wall_s
        simulated += result.simulated
    checks = (convergence(args.out, args.duration, args.jobs, args.force) if args.convergence
              else [])
    write_json(args.out / "actuator_study.json", {
        "units": result_units(),
        "experiment": Experiment().replace({"sim.duration": args.duration,
                                            **COMMON}).to_data(),
        "conditions": {name: changes for name, _, changes in conditions()},
        "runs": runs, "convergence": checks})
    write_figure(args.out / "actuator_study.png", figure(runs))
    for key, text, fmt in (("C_f_mm", "C_f [mm]", ".3f"),
                           ("final_error_mm", "final error [mm]", ".3f"),
                           ("saturation_fraction", "saturated fraction (worst joint)", ".3f"),
                           ("chattering_V_per_s", "total variation of v [V/s]", ".0f")):
        print(f"\n{text}\n{grid_table(runs, key, fmt)}")
    if checks:
        print("\nconvergence (friction realistic, joints realistic, backlash realistic)")
        print(report.table(checks, (
            ("case", "<24", lambda r: r["case"]), ("scenario", "<24", lambda r: r["scenario"]),
            ("dt [s]", ">9", lambda r: f"{r['sim.dt']:.4g}"),
            ("model", ">6", lambda r: r[FR + "model"]),
            ("v_ε [rad/s]", ">11", lambda r: f"{r[FR + 'smoothing']:g}"),
            ("w / b", ">6", lambda r: f"{r[GEAR + 'corner']:g}"),
            ("C_f [mm]", ">10", lambda r: f"{r['C_f_mm']:.4f}"))))
    print(f"\n{simulated} runs simulated, {wall:.1f} s; wrote actuator_study.json and "
          f"actuator_study.png to {args.out}/")


if __name__ == "__main__":
    main()
