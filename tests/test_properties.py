"""Property tests on random small arms: dynamics consistency and the motor power balance."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from custom_laws import OpenLoopVoltage  # tests/custom_laws.py
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.integrate import simpson

import lcp_control as lc


@st.composite
def arms(draw):
    """URDF text of a random serial arm of 1–4 box links on revolute or prismatic joints."""
    n = draw(st.integers(1, 4))
    parts = ['<robot name="random_arm"><link name="l0"/>']
    for i in range(1, n + 1):
        kind = draw(st.sampled_from(["revolute", "prismatic"]))
        axis = np.array(draw(st.tuples(*[st.floats(-1, 1)] * 3)))
        if np.linalg.norm(axis) < 0.1:
            axis = np.array([0.0, 0.0, 1.0])
        axis /= np.linalg.norm(axis)
        xyz = draw(st.tuples(*[st.floats(-0.3, 0.3)] * 3))
        lx, ly, lz = draw(st.tuples(*[st.floats(0.02, 0.4)] * 3))
        mass = draw(st.floats(0.1, 5.0))
        inertia = mass / 12 * np.array([ly**2 + lz**2, lx**2 + lz**2, lx**2 + ly**2])
        parts.append(
            f'<joint name="j{i}" type="{kind}"><parent link="l{i - 1}"/><child link="l{i}"/>'
            f'<origin xyz="{xyz[0]} {xyz[1]} {xyz[2]}"/><axis xyz="{axis[0]} {axis[1]} {axis[2]}"/>'
            f'<limit lower="-1" upper="1" effort="10" velocity="1"/></joint>'
            f'<link name="l{i}"><inertial><origin xyz="{lx / 2} 0 0"/><mass value="{mass}"/>'
            f'<inertia ixx="{inertia[0]}" ixy="0" ixz="0" iyy="{inertia[1]}" iyz="0" '
            f'izz="{inertia[2]}"/></inertial></link>'
        )
    parts.append("</robot>")
    return "".join(parts)


def _robot(xml: str) -> lc.Robot:
    model = pin.buildModelFromXML(xml)
    return lc.Robot(model, f"l{model.nv}")


@settings(max_examples=40, deadline=None)
@given(xml=arms(), seed=st.integers(0, 2**32 - 1))
def test_plant_accelerations_solve_eq2_on_random_arms(xml, seed):
    """The plant's q̈ (ABA with armature) solves eq. (2) built from the rigid model's CRBA."""
    robot = _robot(xml)
    motors = lc.MotorSet.for_robot(robot)
    plant = lc.ElectricPlant(robot, motors)
    rng = np.random.default_rng(seed)
    q = rng.uniform(-1, 1, robot.nq)
    qdot, current = rng.normal(size=robot.nv), rng.normal(size=robot.nv)
    _, qddot, _ = plant.derivative(q, qdot, current, np.zeros(robot.nv))
    mass = robot.mass_matrix(q) + np.diag(motors.rotor_inertia / motors.gear**2)  # CRBA, rigid
    effort = motors.k_b / motors.gear * current - motors.damping / motors.gear**2 * qdot
    expected = np.linalg.solve(mass, effort - robot.bias_forces(q, qdot))
    np.testing.assert_allclose(qddot, expected, rtol=1e-8, atol=1e-8)


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(xml=arms(), volts=st.lists(st.floats(-20, 20), min_size=4, max_size=4))
def test_motor_power_balance_on_random_arms(xml, volts):
    """∫ v·I dt = ∫ (R I² + B_m r⁻² q̇²) dt + ΔE over an open-loop run."""
    robot = _robot(xml)
    motors = lc.MotorSet.for_robot(robot)
    plant = lc.ElectricPlant(robot, motors)
    u = np.array(volts[: robot.nv])
    traj = lc.Circle((0.0, 0.0, 0.0), 0.1, 1.0)
    res = lc.Simulator(plant, OpenLoopVoltage(u), traj).simulate(0.03, 1e-4, np.zeros(robot.nq),
                                                      limit_margin=100.0)
    i, qd = res.current, res.q_dot
    supplied = simpson(np.sum(res.voltage * i, axis=1), x=res.t)
    lost = simpson(np.sum(motors.resistance * i**2 + plant.damping * qd**2, axis=1),
                   x=res.t)
    stored = plant.energy(res.q[-1], qd[-1], i[-1]) - plant.energy(res.q[0], qd[0], i[0])
    scale = simpson(np.sum(np.abs(res.voltage * i), axis=1), x=res.t) + abs(lost) + abs(stored)
    assert abs(supplied - lost - stored) <= 1e-5 * scale + 1e-12


@pytest.mark.parametrize("terms", [1, 2, 11, 99])
def test_legendre_table_is_finite_and_bounded(terms):
    table = lc.LegendreBasis(terms, (0.0, 1.0)).table(np.linspace(-0.5, 1.5, 301))
    assert np.all(np.abs(table) <= 1.0 + 1e-12)  # |P_k(τ)| ≤ 1 on [-1, 1]
