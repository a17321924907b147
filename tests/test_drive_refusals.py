"""Every way into the engine refuses a drive RK4 cannot integrate at dt, naming the field and
the dt that would do: :class:`~lcp_control.sim.simulator.Simulator`, ``simulate_loops``, a study
(``lcp-bench``, and a Monte-Carlo draw alone); and a backlash wider than a tenth of a joint's
travel is refused when the plant is built.

The rates the messages state are computed here again from the model (the diagonal of
D(q0) + J_m r⁻², the gear's reflection), and the dt they propose is run."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import lcp_control as lc
from lcp_control.cli import bench
from lcp_control.experiment import scenarios
from lcp_control.model.drive import (
    BACKLASH_TRAVEL_FRACTION,
    RK4_DRIVE_LIMIT,
    Drive,
    Flexibility,
    Friction,
)
from lcp_control.model.variations import VariationSpec
from lcp_control.sim.engine import ClosedLoop, simulate_loops
from lcp_control.study import RunFailure, plan_monte_carlo, simulate_specs


@pytest.fixture(scope="module")
def nominal(short_experiment, scara):
    return scenarios.build_run(short_experiment, robot=scara)


def _plant(robot, drive: Drive) -> lc.ElectricPlant:
    return lc.ElectricPlant(robot, lc.MotorSet.for_robot(robot), drive=drive)


def test_simulator_refuses_a_stiff_gear_and_runs_at_the_dt_it_names(scara, nominal):
    """Flexibility(4300) at dt = 2 ms diverged at 0.13 s (q → −1e288) with a hint blaming
    L/R: now refused before the run. The quill's mode ω = √(K r⁻² (1/m + 1/(J_m r⁻²)))."""
    plant = _plant(scara, Drive(flexibility=Flexibility(4300.0)))
    motors = plant.motors
    r, mass = motors.gear[2], scara.mass_matrix(nominal.q0)[2, 2]
    omega = math.sqrt(4300.0 / r**2 * (1.0 / mass + 1.0 / motors.armature[2]))
    largest = RK4_DRIVE_LIMIT / omega
    simulator = lc.Simulator(plant, nominal.controller, nominal.trajectory)
    with pytest.raises(lc.ParameterError, match=(
            rf"^the gear stiffness plant.drive.flexibility.stiffness=4300.0 is unstable at "
                rf"dt=0.002 s: "
            rf"joint 2's spring .* λ·dt = {re.escape(f'{omega * 2e-3:.3g}')} > 2.5 \(RK4\); "
            rf"use dt ≤ {re.escape(f'{largest:.3g}')} s or a softer joint$")):
        simulator.simulate(0.2, 2e-3, nominal.q0)
    dt = 0.2 / math.ceil(0.2 / largest)  # the named dt, a whole number of steps in 0.2 s
    result = simulator.simulate(0.2, dt, nominal.q0)
    assert result.diverged is None and np.all(np.isfinite(result.q))


def test_simulator_refuses_a_friction_that_would_run_silently_wrong(scara, nominal):
    """Friction(coulomb=0.5, smoothing=1e-3) at dt = 2 ms ran without a word, creeping 1e4×
    too fast; its slope at rest F_s/v_ε over the quill's inertia is the λ of the message."""
    plant = _plant(scara, Drive(friction=Friction(coulomb=0.5, smoothing=1e-3)))
    r = plant.motors.gear
    inertia = np.diag(scara.mass_matrix(nominal.q0)) + plant.motors.armature
    rate = (0.5 / r) / (1e-3 * r) / inertia
    worst = int(np.argmax(rate))
    with pytest.raises(lc.ParameterError, match=(
            rf"^the friction \(plant.drive.friction.static / smoothing = None / 0.001 rad/s at "
            rf"the motor, with the URDF's\) is unstable at dt=0.002 s: joint {worst}'s .* "
            rf"λ·dt = {re.escape(f'{rate[worst] * 2e-3:.3g}')} > 2.5 \(RK4\); raise the "
            rf"friction smoothing v_ε by .*× or use dt ≤ "
            rf"{re.escape(f'{RK4_DRIVE_LIMIT / rate[worst]:.3g}')} s$")):
        lc.Simulator(plant, nominal.controller, nominal.trajectory).simulate(0.2, 2e-3, nominal.q0)


def test_simulator_refuses_a_lugre_bristle_naming_the_friction_field(scara, nominal):
    plant = _plant(scara, Drive(friction=Friction(coulomb=0.46, model="lugre")))
    with pytest.raises(lc.ParameterError, match=r"use plant.drive.friction.presliding z_s ≥ "
                                                r"0.1231 rad at the motor \(now 0.025; "
                                                r"σ0 = F_s/z_s\) or dt ≤ 0.000406 s$"):
        lc.Simulator(plant, nominal.controller, nominal.trajectory).simulate(0.2, 2e-3, nominal.q0)


def test_simulate_batch_refuses_the_batch_naming_the_run(scara, nominal):
    stiff = _plant(scara, Drive(flexibility=Flexibility(4300.0)))
    loops = [nominal.loop(), ClosedLoop(stiff, nominal.controller, nominal.trajectory,
                                        nominal.q0, name="stiff")]
    with pytest.raises(lc.ParameterError, match=r"^run 1 \('stiff'\): the gear stiffness "
                                                r"plant.drive.flexibility.stiffness=4300.0 is "
                                                r"unstable"):
        simulate_loops(loops, 0.2, 2e-3)


def test_lcp_bench_refuses_an_unstable_drive_with_one_line(tmp_path, capsys):
    code = bench.main(["--set", "plant.drive.flexibility.stiffness=4300", "--sizes", "11",
                       "--scenarios", "nominal", "--duration", "0.2",
                       "--out", str(tmp_path / "out")])
    [line] = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert line.startswith("lcp-bench: error: the gear stiffness "
                           "plant.drive.flexibility.stiffness=4300.0 is unstable at dt=0.002 s")
    assert line.endswith("use dt ≤ 6.71e-05 s or a softer joint")
    assert not (tmp_path / "out").exists()  # refused while planning, before the folder


def test_a_monte_carlo_draw_too_stiff_for_dt_is_refused_alone(scara):
    """K = 4.5 N·m/rad at the motor is stable at dt = 2 ms (λ·dt = 2.4 on the quill); drawn
    ±50 % per joint, the plants whose quill spring passes λ·dt = 2.5 are refused by name, each
    alone, and the others run."""
    setup = scenarios.Experiment().replace({"sim.duration": 0.1,
                                            "plant.drive.flexibility.stiffness": 4.5})
    motors = lc.MotorSet.for_robot(scara)
    r, mass = motors.gear[2], scara.mass_matrix(scara.neutral())[2, 2]  # a prismatic quill
    omega = math.sqrt(4.5 / r**2 * (1.0 / mass + 1.0 / motors.armature[2]))
    assert 2.3 < omega * 2e-3 < 2.5
    plan = plan_monte_carlo(setup, ["no-robust"], 8, VariationSpec.parse(["stiffness=50%"]),
                            robot=scara)
    out = simulate_specs(plan.runs, scara, plan)
    refused = [item for item in out if isinstance(item, RunFailure)]
    rows = [item for item in out if not isinstance(item, RunFailure)]
    assert refused and rows
    for failure in refused:
        assert failure.refused
        assert failure.error.startswith("ParameterError: the gear stiffness "
                                        "plant.drive.flexibility.stiffness=4.5 is unstable at "
                                        "dt=0.002 s: joint 2's spring")
    for row in rows:  # λ ∝ √K: the runs that ran are below the limit
        assert math.sqrt(row["draws"]["stiffness"][2]) * omega * 2e-3 <= RK4_DRIVE_LIMIT
        assert row["diverged"] is None


def test_a_backlash_wider_than_a_tenth_of_the_travel_is_refused(scara):
    """A backlash of 520 rad on a 43 N·m/rad gear at dt = 1.25e-4 s put 0.83 m of dead zone
    on the SCARA's 0.2 m quill; the largest b at the motor is 0.1 × travel / r."""
    travel = scara.upper_limits - scara.lower_limits
    r = lc.MotorSet.for_robot(scara).gear
    largest = np.min(BACKLASH_TRAVEL_FRACTION * travel / r)
    with pytest.raises(lc.ParameterError, match=(
            rf"^plant.drive.flexibility.backlash=520.0 rad at the motor is "
            rf"0.828 m at joint 'quill', more than 0.1 of its travel 0.2 m .*: expected "
            rf"backlash ≤ {re.escape(f'{largest:.3g}')} rad at the motor$")):
        scenarios.build_run(scenarios.Experiment().replace({
            "sim.dt": 1.25e-4, "sim.duration": 0.1, "plant.drive.flexibility.stiffness": 43.0,
            "plant.drive.flexibility.backlash": 520.0}), robot=scara)
    _plant(scara, Drive(flexibility=Flexibility(43.0, backlash=0.999 * largest)))
    with pytest.raises(lc.ParameterError, match=r"more than 0.1 of its travel"):
        _plant(scara, Drive(flexibility=Flexibility(43.0, backlash=1.001 * largest)))
