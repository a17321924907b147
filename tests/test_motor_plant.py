"""The motor model: eq. (2) in the paper's form, and the power balance of an open-loop run."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import random_configuration
from custom_laws import OpenLoopVoltage  # tests/custom_laws.py
from scipy.integrate import simpson

import lcp_control as lc


def test_derivative_satisfies_paper_equations(scara_plant, scara_motors, rng):
    plant, m = scara_plant, scara_motors
    robot = plant.robot
    for _ in range(5):
        q = random_configuration(robot, rng)
        qdot, current = rng.normal(size=3), rng.normal(size=3)
        volts = rng.uniform(-30, 30, size=3)
        _, qddot, di = plant.derivative(q, qdot, current, volts)
        mass, bias = robot.mass_matrix(q), robot.bias_forces(q, qdot)  # D, C q̇ + G
        r = m.gear
        # eq. (2): (J_m r⁻¹ + r D) q̈ + (B_m r⁻¹) q̇ + r (C q̇ + G) = K_b I_a  (row-wise r)
        lhs = (np.diag(m.rotor_inertia / r) + r[:, None] * mass) @ qddot
        lhs += m.damping / r * qdot + r * bias
        np.testing.assert_allclose(lhs, m.k_b * current, rtol=1e-9, atol=1e-12)
        # eq. (4): R I + L İ + K_b r⁻¹ q̇ = v
        np.testing.assert_allclose(
            m.resistance * current + m.inductance * di + m.k_b / r * qdot, volts, rtol=1e-12
        )


def test_voltage_saturates_and_disturbance_subtracts(scara, scara_motors):
    phi = np.array([1.0, -2.0, 0.5])
    plant = lc.ElectricPlant(scara, scara_motors, disturbance=lambda t: phi)
    q, zero = np.array([0.1, 1.0, 0.1]), np.zeros(3)
    _, _, di = plant.derivative(q, zero, zero, np.array([100.0, -100.0, 10.0]))
    np.testing.assert_allclose(di * scara_motors.inductance, np.array([40.0, -40.0, 10.0]) - phi)


def test_open_loop_power_balance(scara, scara_plant, scara_motors):
    """∫ v·I dt = ∫ (R I² + B_m r⁻² q̇²) dt + ΔE (kinetic + potential + ½ L I²)."""
    plant, m = scara_plant, scara_motors
    volts = np.array([6.0, -4.0, 2.0])
    hold = lc.Circle((0.45, 0.15, 0.37), 0.1, 5.0)  # ignored by the controller
    q0 = np.array([0.0, 1.2, 0.1])
    res = lc.Simulator(plant, OpenLoopVoltage(volts), hold).simulate(0.3, 1e-4, q0)
    t, i, qd = res.t, res.current, res.q_dot
    supplied = simpson(np.sum(res.voltage * i, axis=1), x=t)
    dissipated = simpson(np.sum(m.resistance * i**2 + plant.damping * qd**2, axis=1), x=t)
    stored = plant.energy(res.q[-1], qd[-1], i[-1]) - plant.energy(res.q[0], qd[0], i[0])
    assert supplied > 0.3  # the run does real work [J]
    assert supplied == pytest.approx(dissipated + stored, rel=1e-7)


def test_energy_includes_gravity_potential(scara_plant):
    q = np.array([0.0, 0.0, 0.0])
    zero = np.zeros(3)
    lowered = q + np.array([0.0, 0.0, 0.05])
    drop = scara_plant.energy(q, zero, zero) - scara_plant.energy(lowered, zero, zero)
    quill_mass = scara_plant.model.inertias[3].mass
    assert drop == pytest.approx(quill_mass * 9.81 * 0.05, rel=1e-3)


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("resistance", 0.0, "resistance=0.0: expected a value > 0"),
        ("inductance", -1e-3, "inductance=-0.001: expected a value > 0"),
        ("k_b", float("nan"), "k_b=nan: expected a finite number"),
        ("gear", 0.0, "gear=0.0: expected a value > 0"),
        ("damping", -1.0, "damping=-1.0: expected a value ≥ 0"),
        ("v_max", 0.0, "v_max=0.0: expected a value > 0"),
        ("rotor_inertia", "2e-4", "rotor_inertia='2e-4': expected a real number"),
    ],
)
def test_motor_parameters_are_validated(field, value, message):
    with pytest.raises(lc.ParameterError, match=message.replace("(", r"\(")):
        lc.MotorParameters(**{field: value})


def test_motor_count_must_match_joints(scara):
    with pytest.raises(lc.ParameterError, match="2 motors given for 'scara', which has 3"):
        lc.ElectricPlant(scara, lc.MotorSet([lc.PAPER_MOTOR] * 2))


def test_motor_override_for_unknown_joint_lists_joints(scara):
    with pytest.raises(lc.ParameterError, match=r"unknown joints \['wrist'\].*'shoulder'"):
        lc.MotorSet.for_robot(scara, overrides={"wrist": lc.PAPER_MOTOR})


def test_urdf_joint_damping_adds_to_the_motor_damping(tmp_path):
    text = (Path(__file__).parent / "robots" / "planar2.urdf").read_text()
    text = text.replace('<axis xyz="0 0 1"/>', '<axis xyz="0 0 1"/><dynamics damping="0.7"/>', 1)
    path = tmp_path / "damped.urdf"
    path.write_text(text)
    robot = lc.load_robot(path)
    motors = lc.MotorSet.for_robot(robot)
    plant = lc.ElectricPlant(robot, motors)
    np.testing.assert_allclose(plant.damping, motors.joint_damping + np.array([0.7, 0.0]))
    q, qdot, current = np.array([0.3, 0.5]), np.array([0.4, -0.2]), np.array([0.1, 0.2])
    _, qddot, _ = plant.derivative(q, qdot, current, np.zeros(2))
    tau = motors.k_r * current - plant.damping * qdot
    expected = np.linalg.solve(robot.mass_matrix(q) + np.diag(motors.armature),
                               tau - robot.bias_forces(q, qdot))
    np.testing.assert_allclose(qddot, expected, rtol=1e-10)
