"""The energy balance of whole closed-loop runs, with the drive's friction and flexibility on
and off (lcp_control.drive; tests/test_drive.py asserts it closes to 1e-6).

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

from lcp_control import load_robot
from lcp_control.scenarios import Setup, arm_setup, build_run

FRICTION = {"friction_coulomb": 0.47, "friction_static": 0.61, "friction_side": "motor"}
LUGRE = {**FRICTION, "friction_model": "lugre"}
FLEXIBLE = {"joint_stiffness": 43.0, "spring_damping": 0.005}
BACKLASH = {**FRICTION, **FLEXIBLE, "backlash": 0.05}
SHARP = {**BACKLASH, "backlash_corner": 0.0}
SCARA = (
    ("rigid", {}), ("friction", FRICTION), ("LuGre friction", LUGRE), ("flexible", FLEXIBLE),
    ("flexible + friction", {**FRICTION, **FLEXIBLE}),
    ("flexible + LuGre friction", {**LUGRE, **FLEXIBLE}),
    ("flexible + friction + backlash", BACKLASH),
    ("  the same at dt/2", {**BACKLASH, "dt": 1.25e-4}),
    ("  the same at dt/4", {**BACKLASH, "dt": 6.25e-5}),
    ("  with LuGre friction", {**BACKLASH, **LUGRE}),
    ("  with LuGre friction at dt/2", {**BACKLASH, **LUGRE, "dt": 1.25e-4}),
    ("  sharp corner (backlash_corner=0)", SHARP),
    ("  sharp corner at dt/2", {**SHARP, "dt": 1.25e-4}),
    ("  sharp corner at dt/4", {**SHARP, "dt": 6.25e-5}),
)
Z1 = (
    ("URDF damping and friction", {}), ("no URDF dynamics", {"urdf_dynamics": False}),
    ("URDF + motor friction 0.05 N·m", {"friction_coulomb": 0.05, "friction_side": "motor"}),
    ("URDF friction as LuGre", {"friction_model": "lugre"}),
    ("flexible (K = 0.43), no URDF dynamics", {"joint_stiffness": 0.43,
                                                "urdf_dynamics": False}),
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
        setup = Setup(duration=2.0, dt=2.5e-4, energy_balance=True).replace(**changes)
        print(line(name, build_run(setup, "uncertain")))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        z1 = load_robot("z1")
    print("\nz1 (example-robot-data), nominal, 2 s, dt = 0.25 ms\n" + header)
    for name, changes in Z1:
        setup = arm_setup(z1, duration=2.0, dt=2.5e-4, energy_balance=True, **changes)
        print(line(name, build_run(setup, "nominal", robot=z1)))


if __name__ == "__main__":
    main()
