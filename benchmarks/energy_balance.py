"""The energy balance of whole closed-loop runs, with the drive's friction and flexibility on
and off (lcp_control.model.drive; tests/test_drive.py asserts it closes to 1e-6).

    python benchmarks/energy_balance.py

Prints, per run, ∫ u·I_a, the losses, ΔE (kinetic + potential + ½ L I_a² + rotors + springs)
and the residual ∫ u·I_a − losses − ΔE over ∫ u·I_a (with backlash also the share of the
residual's step-by-step increments, in absolute value, made by the steps where a gear enters or
leaves contact): the SCARA (uncertain model, 2 s, dt = 0.25 ms; the study's realistic levels
with tanh and LuGre friction, and backlash at dt, dt/2 and dt/4, with its corners rounded (the
default, 0.1 b) and sharp) and the z1 of example-robot-data (nominal, 2 s, dt = 0.25 ms; its
URDF states damping and friction).
Numbers only: nothing here is asserted.
"""

from __future__ import annotations

import warnings

import numpy as np

from lcp_control import Experiment, load_robot
from lcp_control.experiment.scenarios import arm_experiment, build_run

#: The dotted fields of the drive (motor side).
FR, GEAR = "plant.drive.friction.", "plant.drive.flexibility."
FRICTION = {FR + "coulomb": 0.47, FR + "static": 0.61, FR + "side": "motor"}
LUGRE = {**FRICTION, FR + "model": "lugre"}
FLEXIBLE = {GEAR + "stiffness": 43.0, GEAR + "damping": 0.005}
BACKLASH = {**FRICTION, **FLEXIBLE, GEAR + "backlash": 0.05}
SHARP = {**BACKLASH, GEAR + "corner": 0.0}
#: Every run: 2 s at dt = 0.25 ms, with the energy balance's power terms integrated.
RUN = {"sim.duration": 2.0, "sim.dt": 2.5e-4, "plant.drive.energy": True}
SCARA = (
    ("rigid", {}), ("friction", FRICTION), ("LuGre friction", LUGRE), ("flexible", FLEXIBLE),
    ("flexible + friction", {**FRICTION, **FLEXIBLE}),
    ("flexible + LuGre friction", {**LUGRE, **FLEXIBLE}),
    ("flexible + friction + backlash", BACKLASH),
    ("  the same at dt/2", {**BACKLASH, "sim.dt": 1.25e-4}),
    ("  the same at dt/4", {**BACKLASH, "sim.dt": 6.25e-5}),
    ("  with LuGre friction", {**BACKLASH, **LUGRE}),
    ("  with LuGre friction at dt/2", {**BACKLASH, **LUGRE, "sim.dt": 1.25e-4}),
    ("  sharp corner (flexibility.corner=0)", SHARP),
    ("  sharp corner at dt/2", {**SHARP, "sim.dt": 1.25e-4}),
    ("  sharp corner at dt/4", {**SHARP, "sim.dt": 6.25e-5}),
)
NO_URDF = {"plant.drive.urdf_dynamics": False}
Z1 = (
    ("URDF damping and friction", {}), ("no URDF dynamics", NO_URDF),
    ("URDF + motor friction 0.05 N·m", {FR + "coulomb": 0.05, FR + "side": "motor"}),
    ("URDF friction as LuGre", {FR + "model": "lugre"}),
    ("flexible (K = 0.43), no URDF dynamics", {GEAR + "stiffness": 0.43, **NO_URDF}),
)


def at_contact_changes(plant, result) -> float:
    """The share of Σ |Δ residual| over the run's steps that the steps where a joint's gear
    enters or leaves contact (|θ − q| crosses (b − w)/2) produce: where the residual is made."""
    s = result.drive_state
    stored = np.array([plant.energy(result.q[k], result.q_dot[k], result.current[k], s[k])
                       for k in range(len(result.t))])
    supplied, resistive, viscous, friction = s[:, -4:].T
    steps = np.abs(np.diff(supplied - resistive - viscous - friction - stored))
    spec = plant.drive_spec
    free = 0.5 * (spec["backlash"] - spec["corner"])
    contact = np.abs(s[:, :plant.nv] - result.q) > free
    changes = np.any(contact[1:] != contact[:-1], axis=1)
    return float(steps[changes].sum() / steps.sum())


def line(name: str, run) -> str:
    result = run.simulate()
    b = run.plant.energy_balance(result)
    losses = b["resistive_J"] + b["viscous_J"] + b["friction_J"]
    share = (f"{at_contact_changes(run.plant, result):9.1%}"
             if np.any(run.plant.drive_spec.get("backlash", 0.0)) else "")
    return (f"   {name:<40s}{b['input_J']:9.4f}  {losses:9.4f}  {b['stored_change_J']:9.4f}  "
            f"{b['residual_fraction']:10.2e}  {share}")


def main() -> None:
    header = (f"   {'':40s}{'∫u·I [J]':>9s}  {'losses':>9s}  {'ΔE [J]':>9s}  {'residual':>10s}"
              f"  {'at contact changes':>18s}")
    print("SCARA, uncertain model, 2 s, dt = 0.25 ms\n" + header)
    for name, changes in SCARA:
        experiment = Experiment().replace({**RUN, **changes}).with_scenario("uncertain")
        print(line(name, build_run(experiment)))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        z1 = load_robot("z1")
    print("\nz1 (example-robot-data), nominal, 2 s, dt = 0.25 ms\n" + header)
    for name, changes in Z1:
        experiment = arm_experiment(z1, changes={**RUN, **changes})  # the nominal scenario
        print(line(name, build_run(experiment, robot=z1)))


if __name__ == "__main__":
    main()
