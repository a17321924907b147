"""The drive between motor and joint (lcp_control.model.drive): friction against its closed form and
against an exact stick–slip integration, a joint held below F_s, the flexible joint's natural
frequency, the backlash's dead zone, the energy balance of whole closed-loop runs, refusals."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from custom_laws import OpenLoopVoltage  # tests/custom_laws.py
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

import lcp_control as lc
from lcp_control.experiment import scenarios
from lcp_control.model.drive import Drive, Flexibility, Friction, friction_torque

ROBOTS = Path(__file__).parent / "robots"
#: A disk turning about the vertical axis: gravity does no work on it.
DISK = """<?xml version="1.0"?>
<robot name="disk">
  <link name="base"/>
  <joint name="j" type="revolute">
    <parent link="base"/><child link="disk"/><origin xyz="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-100" upper="100" effort="50" velocity="30"/>
  </joint>
  <link name="disk">
    <inertial><origin xyz="0.1 0 0"/><mass value="2.0"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/></inertial>
  </link>
  <joint name="tip_joint" type="fixed"><parent link="disk"/><child link="tip"/>
    <origin xyz="0.2 0 0"/></joint>
  <link name="tip"/>
</robot>
"""


@pytest.fixture
def disk(tmp_path):
    path = tmp_path / "disk.urdf"
    path.write_text(DISK)
    return lc.load_robot(path)


HOLD = lc.Circle((0.2, 0.0, 0.0), 0.01, 5.0)  # a trajectory the open-loop laws ignore


def tau_f(v, f_c, f_s, v_s, v_eps, f_v):
    """τ_f(v) = (F_c + (F_s − F_c) e^{−(v/v_s)²}) tanh(v/v_ε) + F_v v, written out again."""
    return (f_c + (f_s - f_c) * math.exp(-(v / v_s) ** 2)) * math.tanh(v / v_eps) + f_v * v


def test_friction_torque_is_its_closed_form_at_the_joint(planar2, rng):
    robot = planar2
    motors = lc.MotorSet.for_robot(robot)
    friction = Friction(coulomb=0.4, static=0.55, viscous=2e-3, stribeck_velocity=1.5,
                        smoothing=0.3)
    rough = lc.ElectricPlant(robot, motors, drive=Drive(friction=friction))
    smooth = lc.ElectricPlant(robot, motors)
    r = motors.gear
    for _ in range(5):
        q, qdot = rng.uniform(-1, 1, 2), rng.normal(scale=0.05, size=2)
        current = rng.normal(size=2)
        _, a_rough, di_rough = rough.derivative(q, qdot, current, np.zeros(2))
        _, a_smooth, di_smooth = smooth.derivative(q, qdot, current, np.zeros(2))
        mass = robot.mass_matrix(q) + np.diag(motors.armature)
        # motor-side values reflected through r: torque / r, velocity · r, viscous / r²
        expected = np.array([tau_f(qdot[k], 0.4 / r[k], 0.55 / r[k], 1.5 * r[k], 0.3 * r[k],
                                   2e-3 / r[k] ** 2) for k in range(2)])
        np.testing.assert_allclose(mass @ (a_smooth - a_rough), expected, rtol=1e-9)
        np.testing.assert_array_equal(di_rough, di_smooth)  # eq. (4) does not see friction
        # drive.friction_torque, the closed form on the engine's dict, is the same torque
        np.testing.assert_allclose(friction_torque(rough.drive_spec, qdot), expected,
                                   rtol=1e-12)


def test_the_urdf_friction_smoothing_is_one_rule(tmp_path):
    """One v_ε per joint: Drive.urdf_smoothing at the joint for the URDF's friction alone; the
    stated Friction's v_ε · r once one is given, for the URDF's friction too (2× sharper at
    r = 0.01 with the default v_ε; unchanged at the paper's r = 0.02, where 0.5 · 0.02 =
    0.01); a Friction(smoothing=urdf_smoothing / r) keeps it. The compiled torque follows."""
    text = (ROBOTS / "planar2.urdf").read_text().replace(
        '<axis xyz="0 0 1"/>', '<axis xyz="0 0 1"/><dynamics friction="1.5"/>', 1)
    path = tmp_path / "rough.urdf"
    path.write_text(text)
    robot = lc.load_robot(path)
    for gear, given, v_eps in (
            (0.02, None, 0.01), (0.02, Friction(coulomb=0.1), 0.5 * 0.02),
            (0.01, None, 0.01), (0.01, Friction(coulomb=0.1), 0.5 * 0.01),
            (0.01, Friction(coulomb=0.1, smoothing=0.01 / 0.01), 0.01)):
        motors = lc.MotorSet.for_robot(robot, overrides={
            name: lc.MotorParameters(gear=gear) for name in robot.dof_names})
        plant = lc.ElectricPlant(robot, motors, drive=Drive(friction=given))
        np.testing.assert_allclose(plant.drive_spec["smoothing"], [v_eps, v_eps], rtol=1e-15)
        bare = lc.ElectricPlant(robot, motors, drive=Drive(urdf_dynamics=False))
        q, qdot = np.array([0.3, 0.5]), np.array([0.004, -0.002])
        _, a, _ = plant.derivative(q, qdot, np.zeros(2), np.zeros(2))
        _, a_bare, _ = bare.derivative(q, qdot, np.zeros(2), np.zeros(2))
        level = np.array([1.5, 0.0]) + (0.0 if given is None else 0.1 / gear)
        mass = robot.mass_matrix(q) + np.diag(motors.armature)
        np.testing.assert_allclose(mass @ (a_bare - a), level * np.tanh(qdot / v_eps),
                                   rtol=1e-9, atol=1e-12)


def test_lugre_friction_and_bristle_rate_are_their_closed_form_at_the_joint(planar2, rng):
    robot = planar2
    motors = lc.MotorSet.for_robot(robot)
    friction = Friction(coulomb=0.4, static=0.55, viscous=2e-3, stribeck_velocity=1.5,
                        model="lugre", presliding=0.02, bristle_damping=0.3)
    rough = lc.ElectricPlant(robot, motors, drive=Drive(friction=friction))
    smooth = lc.ElectricPlant(robot, motors)
    r = motors.gear
    sigma0 = 0.55 / 0.02 / r**2  # σ0 = F_s/z_s at the motor, / r² at the joint
    sigma1 = 0.3 / r**2
    np.testing.assert_allclose(rough.drive_spec["bristle_stiffness"], sigma0, rtol=1e-12)
    np.testing.assert_allclose(rough.drive_spec["bristle_damping"], sigma1, rtol=1e-12)
    for _ in range(5):
        q, qdot = rng.uniform(-1, 1, 2), rng.normal(scale=0.05, size=2)
        current, z = rng.normal(size=2), rng.normal(scale=1e-4, size=2)
        _, a_rough, _, rate = rough.drive_derivative(q, qdot, current, np.zeros(2), 0.0, z)
        _, a_smooth, _ = smooth.derivative(q, qdot, current, np.zeros(2))
        mass = robot.mass_matrix(q) + np.diag(motors.armature)
        level = np.array([g_level(qdot[k], 0.4 / r[k], 0.55 / r[k], 1.5 * r[k])
                          for k in range(2)])
        z_rate = qdot - sigma0 * np.abs(qdot) * z / level  # ż = v − σ0 |v| z / g(v)
        expected = sigma0 * z + sigma1 * z_rate + 2e-3 / r**2 * qdot
        np.testing.assert_allclose(rate, z_rate, rtol=1e-12)
        np.testing.assert_allclose(mass @ (a_smooth - a_rough), expected, rtol=1e-9)


def test_urdf_friction_is_coulomb_at_the_joint_and_can_be_dropped(tmp_path):
    text = (ROBOTS / "planar2.urdf").read_text().replace(
        '<axis xyz="0 0 1"/>', '<axis xyz="0 0 1"/><dynamics damping="0.7" friction="1.5"/>', 1)
    path = tmp_path / "rough.urdf"
    path.write_text(text)
    robot = lc.load_robot(path)
    motors = lc.MotorSet.for_robot(robot)
    plant = lc.ElectricPlant(robot, motors)
    bare = lc.ElectricPlant(robot, motors, drive=Drive(urdf_dynamics=False))
    q, qdot, current = np.array([0.3, 0.5]), np.array([0.4, -0.2]), np.array([0.1, 0.2])
    mass = robot.mass_matrix(q) + np.diag(motors.armature)
    bias = robot.bias_forces(q, qdot)
    _, a, _ = plant.derivative(q, qdot, current, np.zeros(2))
    _, a_bare, _ = bare.derivative(q, qdot, current, np.zeros(2))
    coulomb = np.array([1.5 * math.tanh(0.4 / 0.01), 0.0])  # F_c = F_s = 1.5, v_ε = 0.01
    tau = motors.k_r * current - (motors.joint_damping + [0.7, 0.0]) * qdot - coulomb
    np.testing.assert_allclose(a, np.linalg.solve(mass, tau - bias), rtol=1e-10)
    tau_bare = motors.k_r * current - motors.joint_damping * qdot
    np.testing.assert_allclose(a_bare, np.linalg.solve(mass, tau_bare - bias), rtol=1e-10)


def _creep(plant, volts):
    """The steady velocity [rad/s] of a joint at constant voltage: K_b r⁻¹ (v − K_b r⁻¹ ω)/R
    = τ_f(ω) + B_m r⁻² ω, solved by brentq (an independent root of the closed form)."""
    m, s = plant.motors, plant.drive_spec
    k, res = m.k_r[0], m.resistance[0]
    def balance(w):
        return (k * (volts - k * w) / res
                - tau_f(w, s["coulomb"][0], s["stiction"][0], s["stribeck"][0],
                        s["smoothing"][0], s["viscous"][0]) - plant.damping[0] * w)
    return brentq(balance, 0.0, volts / k)


def test_a_joint_held_below_static_friction_stays_stuck(disk):
    motors = lc.MotorSet.for_robot(disk)
    friction = Friction(coulomb=0.3, static=0.45, stribeck_velocity=5.0, smoothing=0.2)
    plant = lc.ElectricPlant(disk, motors, drive=Drive(friction=friction))
    stiction = plant.drive_spec["stiction"][0]  # F_s at the joint [N·m]
    held = 0.8 * stiction * motors.resistance[0] / motors.k_r[0]  # torque 0.8 F_s at rest
    dt = 2e-4
    plant.check_step(dt)
    res = lc.Simulator(plant, OpenLoopVoltage(held), HOLD).simulate(1.0, dt, np.zeros(1))
    creep = _creep(plant, held)
    v_eps = plant.drive_spec["smoothing"][0]
    # v ≤ v_ε atanh(τ/F_s): the back-EMF and B_m only slow it (measured 5 % below)
    assert 0.9 * v_eps * math.atanh(0.8) < creep < v_eps * math.atanh(0.8)
    assert res.q_dot[-1, 0] == pytest.approx(creep, rel=1e-6)
    assert abs(res.q[-1, 0]) < 1.01 * creep * 1.0 < 5e-3  # stuck: creeps < 5 mrad in 1 s
    # above F_s it breaks away: at 1.2 F_s it moves an order of magnitude more (the back-EMF
    # then holds it near 0.1 rad/s)
    free = lc.Simulator(plant, OpenLoopVoltage(1.5 * held), HOLD).simulate(1.0, dt, np.zeros(1))
    assert free.q[-1, 0] > 10 * abs(res.q[-1, 0])


def _stick_slip(plant, volts, duration):
    """The joint with a discontinuous Coulomb friction (F_s = F_c, no regularisation), by
    solve_ivp from switch to switch: slip J ω̇ = K_r I − B ω − F_c sgn ω, stick ω = 0 while
    |K_r I| ≤ F_c; events at ω = 0 (slip → stick or reversal) and |K_r I| = F_c (breakaway).
    State (q, ω, I)."""
    m = plant.motors
    k, res, ind = m.k_r[0], m.resistance[0], m.inductance[0]
    inertia = plant.robot.mass_matrix(np.zeros(1))[0, 0] + m.armature[0]
    b, f_c = plant.damping[0], plant.drive_spec["coulomb"][0]

    def slip(sign):
        def f(t, y):
            return [y[1], (k * y[2] - b * y[1] - f_c * sign) / inertia,
                    (volts(t) - res * y[2] - k * y[1]) / ind]
        return f

    def stick(t, y):
        return [0.0, 0.0, (volts(t) - res * y[2]) / ind]

    t, y = 0.0, np.zeros(3)
    ts, ys = [], []
    mode = 0  # 0: stuck, ±1: slipping that way
    while t < duration:
        if mode == 0:
            def breakaway(t, y):
                return abs(k * y[2]) - f_c
            breakaway.terminal, breakaway.direction = True, 1
            sol = solve_ivp(stick, (t, duration), y, events=breakaway, rtol=1e-11,
                            atol=1e-13, max_step=1e-3, dense_output=True)
        else:
            def stop(t, y, sign=mode):
                return sign * y[1]  # > 0 while slipping; 0 at the start is no crossing
            stop.terminal, stop.direction = True, -1
            sol = solve_ivp(slip(mode), (t, duration), y, events=stop, rtol=1e-11,
                            atol=1e-13, max_step=1e-3, dense_output=True)
        ts.append(sol.t)
        ys.append(sol.y)
        t, y = sol.t[-1], sol.y[:, -1].copy()
        if sol.status != 1:
            break
        if mode == 0:
            mode = int(np.sign(y[2]))
            continue
        y[1] = 0.0  # ω reached 0: stick if the motor cannot overcome F_c, else reverse
        torque = k * y[2]
        mode = 0 if abs(torque) <= f_c else int(np.sign(torque))
    return np.concatenate(ts), np.concatenate(ys, axis=1)


def _coulomb_swing(disk):
    """The disk with Coulomb friction F_c = 0.3 N·m at the motor, driven by a 2 Hz sinusoid
    of 2.5 F_c R / K_r [V] (it sticks and slips), and its exact stick–slip run over 1 s:
    (motors, plant, v(t), t, y)."""
    motors = lc.MotorSet.for_robot(disk)
    plant = lc.ElectricPlant(disk, motors, drive=Drive(friction=Friction(coulomb=0.3)))
    f_c = plant.drive_spec["coulomb"][0]
    amplitude = 2.5 * f_c * motors.resistance[0] / motors.k_r[0]

    def volts(t):
        return amplitude * math.sin(2 * math.pi * 2.0 * t)
    t, y = _stick_slip(plant, volts, 1.0)
    return motors, plant, volts, t, y


def test_coulomb_joint_matches_an_exact_stick_slip_integration(disk):
    """The regularised joint converges to the exact stick–slip run as v_ε → 0 (dt with it,
    at RK4's stability limit): its error is the creep of the stuck phases, O(v_ε)."""
    motors, exact_plant, volts, t, y = _coulomb_swing(disk)
    stuck = np.mean(np.abs(y[1]) < 1e-12)
    assert 0.1 < stuck < 0.9  # the exact run does stick and slip
    span = np.ptp(y[0])
    errors = []
    for dt, smoothing in ((1e-4, 0.1), (5e-5, 0.05)):  # F_s = F_c: pure Coulomb
        plant = lc.ElectricPlant(disk, motors, drive=Drive(friction=Friction(
            coulomb=0.3, smoothing=smoothing)))
        plant.check_step(dt)
        res = lc.Simulator(plant, OpenLoopVoltage(volts), HOLD).simulate(1.0, dt, np.zeros(1))
        errors.append(np.max(np.abs(res.q[:, 0] - np.interp(res.t, t, y[0]))))
    assert errors[0] < 0.01 * span  # measured 0.4 %
    assert 1.8 < errors[0] / errors[1] < 2.2  # first order in v_ε


def g_level(v, f_c, f_s, v_s):
    """The Stribeck level g(v) = F_c + (F_s − F_c) e^{−(v/v_s)²}, written out again."""
    return f_c + (f_s - f_c) * math.exp(-(v / v_s) ** 2)


def _lugre_joint(plant, volts):
    """The disk's joint with LuGre friction as its own ODE in (q, ω, I, z), for solve_ivp:
    J ω̇ = K_r I − B ω − (σ0 z + σ1 ż + F_v ω), ż = ω − σ0 |ω| z / g(ω), L İ = v − R I − K_r ω."""
    m, s = plant.motors, plant.drive_spec
    k, res, ind = m.k_r[0], m.resistance[0], m.inductance[0]
    inertia = plant.robot.mass_matrix(np.zeros(1))[0, 0] + m.armature[0]
    b = plant.damping[0]
    sigma0, sigma1, f_v = s["bristle_stiffness"][0], s["bristle_damping"][0], s["viscous"][0]

    def f(t, y):
        _, w, i, z = y
        z_rate = w - sigma0 * abs(w) * z / g_level(w, s["coulomb"][0], s["stiction"][0],
                                                   s["stribeck"][0])
        friction = sigma0 * z + sigma1 * z_rate + f_v * w
        return [w, (k * i - b * w - friction) / inertia, (volts(t) - res * i - k * w) / ind,
                z_rate]
    return f


def _slide(plant, volts):
    """The steady sliding velocity [rad/s] at constant voltage, where the steady LuGre
    friction g(ω) + F_v ω (ż = 0: σ0 z = g) balances the motor: K_r (v − K_r ω)/R − B ω."""
    m, s = plant.motors, plant.drive_spec
    k, res = m.k_r[0], m.resistance[0]

    def balance(w):
        return (k * (volts - k * w) / res - g_level(w, s["coulomb"][0], s["stiction"][0],
                                                    s["stribeck"][0])
                - s["viscous"][0] * w - plant.damping[0] * w)
    return brentq(balance, 1e-9, volts / k)


@pytest.mark.parametrize("model", ["lugre", "tanh"])
def test_lugre_joint_held_below_static_friction_sticks_and_tanh_creeps(disk, model):
    """0.8 F_s from rest for 2 s. LuGre: the bristle settles at its steady state z = τ/σ0 and
    the joint does not move in the second second; the joint's displacement (the bristle's
    plus the microslip while it loads, 2.3 τ/σ0 here) is an exact LuGre solution
    (solve_ivp). tanh: the same test creeps, so the test can fail."""
    motors = lc.MotorSet.for_robot(disk)
    friction = Friction(coulomb=0.3, static=0.45, stribeck_velocity=5.0, smoothing=0.2,
                        viscous=1e-3, model=model)
    plant = lc.ElectricPlant(disk, motors, drive=Drive(friction=friction))
    stiction = plant.drive_spec["stiction"][0]
    torque = 0.8 * stiction
    held = torque * motors.resistance[0] / motors.k_r[0]  # at rest I = v/R, K_r I = 0.8 F_s
    dt = 2e-4
    plant.check_step(dt)
    res = lc.Simulator(plant, OpenLoopVoltage(held), HOLD).simulate(2.0, dt, np.zeros(1))
    half = len(res.t) // 2
    drift = abs(res.q[-1, 0] - res.q[half, 0])
    if model == "tanh":
        assert drift > 1e-3  # creeps v_ε atanh(0.8) ≈ 4 mrad/s (the tanh test above)
        return
    sigma0 = plant.drive_spec["bristle_stiffness"][0]
    assert res.drive_state[-1, 0] == pytest.approx(torque / sigma0, rel=1e-6)
    assert drift < 1e-9
    assert 0 < res.q[-1, 0] < 3 * torque / sigma0
    exact = solve_ivp(_lugre_joint(plant, lambda t: held), (0.0, 2.0), np.zeros(4),
                      method="LSODA", rtol=1e-10, atol=1e-13, t_eval=res.t, max_step=1e-3)
    np.testing.assert_allclose(res.q[:, 0], exact.y[0], atol=1e-6 * res.q[-1, 0])


def test_lugre_joint_above_static_friction_slides_at_its_steady_velocity(disk):
    motors = lc.MotorSet.for_robot(disk)
    friction = Friction(coulomb=0.3, static=0.45, stribeck_velocity=0.05, viscous=1e-3,
                        model="lugre")
    plant = lc.ElectricPlant(disk, motors, drive=Drive(friction=friction))
    volts = 1.2 * plant.drive_spec["stiction"][0] * motors.resistance[0] / motors.k_r[0]
    res = lc.Simulator(plant, OpenLoopVoltage(volts), HOLD).simulate(2.0, 2e-4, np.zeros(1))
    speed = _slide(plant, volts)
    assert speed > 10 * plant.drive_spec["stribeck"][0]  # it broke away past the peak
    assert res.q_dot[-1, 0] == pytest.approx(speed, rel=1e-6)
    sigma0 = plant.drive_spec["bristle_stiffness"][0]
    level = g_level(speed, *(plant.drive_spec[k][0] for k in ("coulomb", "stiction",
                                                              "stribeck")))
    assert res.drive_state[-1, 0] == pytest.approx(level / sigma0, rel=1e-6)  # σ0 z = g


def test_lugre_joint_matches_its_exact_integration_and_coulombs_stick_slip(disk):
    """The sinusoid of the tanh test on LuGre: the RK4 run is the LSODA solution of the same
    ODE (to 1e-6 of the swing), and LuGre tends to the exact Coulomb stick–slip run as its
    presliding displacement z_s → 0 (dt with it: the sliding bristle's rate is ~ v/z_s)."""
    motors, coulomb, volts, t, y = _coulomb_swing(disk)
    span = np.ptp(y[0])
    errors = []
    for dt, presliding in ((5e-5, 0.01), (2.5e-5, 0.005)):
        plant = lc.ElectricPlant(disk, motors, drive=Drive(friction=Friction(
            coulomb=0.3, model="lugre", presliding=presliding)))
        plant.check_step(dt)
        res = lc.Simulator(plant, OpenLoopVoltage(volts), HOLD).simulate(1.0, dt, np.zeros(1))
        errors.append(np.max(np.abs(res.q[:, 0] - np.interp(res.t, t, y[0]))))
    exact = solve_ivp(_lugre_joint(plant, volts), (0.0, 1.0), np.zeros(4), method="LSODA",
                      rtol=1e-10, atol=1e-13, t_eval=res.t, max_step=1e-3)
    assert np.max(np.abs(res.q[:, 0] - exact.y[0])) < 1e-6 * span
    assert errors[0] < 0.03 * span  # measured 2.3 % at z_s = 0.01 rad, 1.4 % at 0.005
    assert 1.4 < errors[0] / errors[1] < 2.2  # it converges (measured order 0.75 in z_s)


class TwistedPlant(lc.ElectricPlant):
    """A plant whose rotor starts ``twist`` [rad at the link] ahead of its link."""

    twist = 1e-3

    def initial_drive_state(self, q0, qdot0):
        state = super().initial_drive_state(q0, qdot0)
        state[0] += self.twist
        return state


def test_flexible_joint_natural_frequency(disk):
    # a high-resistance motor with no rotor damping: the free twist oscillation is undamped
    # to first order (back-EMF damping K_r²/R ≪ the mode's √(K J))
    quiet = lc.MotorParameters(resistance=1e3, inductance=1.0, damping=0.0)
    motors = lc.MotorSet([quiet])
    k_motor = 40.0  # N·m/rad at the motor
    plant = TwistedPlant(disk, motors, drive=Drive(flexibility=Flexibility(k_motor)))
    q0 = np.array([0.3])
    j_link = disk.mass_matrix(q0)[0, 0]  # D(q) at the configuration
    j_rotor = quiet.rotor_inertia / quiet.gear ** 2  # J_m reflected: J_m / r²
    omega = math.sqrt(k_motor / quiet.gear ** 2 * (1 / j_link + 1 / j_rotor))
    period = 2 * math.pi / omega
    dt = period / 200
    plant.check_step(dt, q0)
    res = lc.Simulator(plant, OpenLoopVoltage(0.0), HOLD).simulate(20 * period, dt, q0)
    twist = res.drive_state[:, 0] - res.q[:, 0]
    twist = twist - twist.mean()
    cross = np.flatnonzero(np.sign(twist[:-1]) != np.sign(twist[1:]))
    times = res.t[cross] - twist[cross] * dt / (twist[cross + 1] - twist[cross])
    measured = math.pi * (len(times) - 1) / (times[-1] - times[0])
    assert len(times) > 30
    assert measured == pytest.approx(omega, rel=1e-3)


def test_backlash_transmits_no_torque_inside_its_dead_zone(disk):
    motors = lc.MotorSet.for_robot(disk)
    flex = Flexibility(stiffness=40.0, damping=0.01, backlash=0.1)  # motor side, corner 0.1 b
    plant = lc.ElectricPlant(disk, motors, drive=Drive(flexibility=flex))
    s = plant.drive_spec
    half, k, d = 0.5 * s["backlash"][0], s["stiffness"][0], s["spring_damping"][0]
    width = s["corner"][0]
    assert width == pytest.approx(0.1 * s["backlash"][0], rel=1e-12)
    q, qdot = np.array([0.2]), np.array([0.3])
    j_link = disk.mass_matrix(q)[0, 0]
    zero = np.zeros(1)
    inner = half - width / 2  # the dead zone short of its rounded corner
    for twist, rate in ((0.0, 1.0), (0.9 * inner, -2.0), (-0.999 * inner, 5.0)):
        state = np.array([q[0] + twist, qdot[0] + rate])
        _, qddot, _, drive_rate = plant.drive_derivative(q, qdot, zero, zero, 0.0, state)
        assert qddot[0] == 0.0  # no spring, no damper: the free link (no damping, no gravity)
        assert drive_rate[1] == pytest.approx(-plant.motors.joint_damping[0] * state[1]
                                              / plant.motors.armature[0], rel=1e-12)
    for twist in (1.5 * half, -3 * half, half + 0.3 * width, -(half - 0.2 * width)):
        state = np.array([q[0] + twist, qdot[0] + 0.5])
        _, qddot, _, _ = plant.drive_derivative(q, qdot, zero, zero, 0.0, state)
        u = min(max((abs(twist) - inner) / width, 0.0), 1.0)  # across the corner, 0 → 1
        if u < 1:  # s = w ∫₀ᵘ (6x⁵ − 15x⁴ + 10x³) dx, the damper scaled by the slope
            stretch = width * (u**6 - 3 * u**5 + 2.5 * u**4)
            slope = 6 * u**5 - 15 * u**4 + 10 * u**3
        else:
            stretch, slope = abs(twist) - half, 1.0
        spring = k * math.copysign(stretch, twist) + d * slope * 0.5
        assert qddot[0] * j_link == pytest.approx(spring, rel=1e-10)


#: Realistic drive levels of the study (examples/actuator_study.py), motor side.
FRICTION = {"plant.drive.friction.coulomb": 0.46, "plant.drive.friction.static": 0.6,
            "plant.drive.friction.stribeck_velocity": 1.0,
            "plant.drive.friction.smoothing": 0.5, "plant.drive.friction.side": "motor"}
FLEXIBLE = {"plant.drive.flexibility.stiffness": 43.0, "plant.drive.flexibility.damping": 0.005}
#: A 2 s run at dt = 0.25 ms that integrates the energy terms.
ENERGY = {"sim.duration": 2.0, "sim.dt": 2.5e-4, "plant.drive.energy": True}


def _energy_residual(run):
    """(∫ u·I − ∫ R I² − viscous − friction losses − ΔE) / ∫ u·I of a whole run."""
    res = run.simulate()
    plant, s = run.plant, res.drive_state
    stored = [plant.energy(res.q[k], res.q_dot[k], res.current[k], s[k]) for k in (0, -1)]
    supplied, resistive, viscous, friction = s[-1, -4:]
    assert supplied > 0.5  # the run does real work [J]
    return (supplied - resistive - viscous - friction - (stored[1] - stored[0])) / supplied


LUGRE = {**FRICTION, "plant.drive.friction.model": "lugre"}


@pytest.mark.parametrize("drive", [{}, FRICTION, LUGRE, FLEXIBLE, {**FRICTION, **FLEXIBLE},
                                   {**LUGRE, **FLEXIBLE}],
                         ids=["rigid", "friction", "lugre", "flexible", "flexible+friction",
                              "flexible+lugre"])
def test_energy_balance_of_a_closed_loop_scara_run(drive):
    experiment = lc.Experiment().replace({**ENERGY, **drive}).with_scenario("uncertain")
    assert abs(_energy_residual(scenarios.build_run(experiment))) < 1e-6


@pytest.mark.parametrize("friction", [FRICTION, LUGRE], ids=["tanh", "lugre"])
def test_energy_balance_with_backlash_closes_to_1e6_and_converges(friction):
    """The dead zone's corners are rounded (C³ over 0.1 b), so RK4 keeps its order across
    them: the balance closes below 1e-6 and falls when dt halves (measured 2.7e-7 → 2.3e-8
    with tanh, 1.1e-7 → 1.7e-8 with LuGre, whose |v| is a kink at each reversal). With the
    sharp corner (plant.drive.flexibility.corner=0) it missed: 2.1e-6 → 2.2e-7 here, and
    3.9e-8 → 9.1e-8 → 1.8e-7 at dt = 0.25, 0.125, 0.0625 ms at F_c = 0.47 N·m, not monotone
    in dt."""
    drive = {**friction, **FLEXIBLE, "plant.drive.flexibility.backlash": 0.05}
    residuals = []
    for dt in (2.5e-4, 1.25e-4):
        experiment = lc.Experiment().replace({**ENERGY, **drive, "sim.dt": dt})
        residuals.append(abs(_energy_residual(
            scenarios.build_run(experiment.with_scenario("uncertain")))))
    assert max(residuals) < 1e-6
    assert residuals[0] > 4 * residuals[1]


@pytest.mark.parametrize("drive", [{}, {"plant.drive.urdf_dynamics": False},
                                   {"plant.drive.friction.coulomb": 0.05,
                                    "plant.drive.friction.side": "motor"},
                                   {"plant.drive.friction.model": "lugre"},
                                   {"plant.drive.flexibility.stiffness": 0.43,
                                    "plant.drive.urdf_dynamics": False}],
                         ids=["urdf dynamics", "none", "friction", "lugre", "flexible"])
def test_energy_balance_of_a_closed_loop_arm_run(z1, drive):
    robot = z1  # its URDF states damping and friction on every joint
    assert np.all(np.asarray(robot.model.friction) > 0)
    experiment = scenarios.arm_experiment(robot, changes={**ENERGY, **drive})
    run = scenarios.build_run(experiment, robot=robot)
    assert abs(_energy_residual(run)) < 1e-6


def test_urdf_joint_friction_beside_a_motor_side_friction_on_a_gear_is_refused(z1):
    robot = z1
    drive = Drive(friction=Friction(coulomb=0.05, side="motor"),
                  flexibility=Flexibility(stiffness=0.43))
    with pytest.raises(lc.ParameterError, match=r"set plant.drive.urdf_dynamics=false"):
        lc.ElectricPlant(robot, lc.MotorSet.for_robot(robot), drive=drive)


def test_rigid_runs_are_unchanged_by_the_energy_states_and_a_zero_drive():
    short = lc.Experiment().replace({"sim.duration": 0.5}).with_scenario("uncertain")
    base = lc.simulate(short)
    for changes in ({"plant.drive.energy": True},
                    {"plant.drive.friction.coulomb": 0.0}):
        other = lc.simulate(short.replace(changes))
        for name in ("q", "q_dot", "current", "voltage_command", "law_state"):
            np.testing.assert_array_equal(getattr(other, name), getattr(base, name))


def test_motor_encoder_hands_the_law_the_motor_angle():
    experiment = lc.Experiment().replace({
        "sim.duration": 0.2, "sim.dt": 5e-4, "plant.drive.flexibility.stiffness": 0.5,
        "plant.drive.flexibility.backlash": 0.02, "sensing.motor_encoder": True})
    res = lc.simulate(experiment)
    theta = res.drive_state[:, :3]
    np.testing.assert_array_equal(res.measured["q"], theta[:len(res.measured["q"])])
    assert np.max(np.abs(theta - res.q)) > 1e-4  # θ is not q


@pytest.mark.parametrize(("changes", "message"), [
    ({"friction.coulomb": -0.1}, r"friction.coulomb: friction coulomb=-0.1: expected"),
    ({"friction.coulomb": math.nan}, r"friction.coulomb: friction coulomb=nan"),
    ({"flexibility.stiffness": -1.0}, r"flexibility.stiffness: joint stiffness=-1.0"),
    ({"flexibility.stiffness": math.inf}, r"flexibility.stiffness: joint stiffness=inf"),
    # a backlash is a flexible gear's: without a stiffness there is none
    ({"flexibility.backlash": 0.01}, r"plant.drive.flexibility.stiffness: required"),
    ({"friction.coulomb": 0.5, "friction.static": 0.4},
     r"friction.static: friction static=0.4"),
    ({"friction.side": "gear"}, r"plant.drive.friction.side = 'gear'"),
    ({"friction.coulomb": 0.46, "friction.smoothing": 0.01},
     r"smoothing = None / 0.01 rad/s at the motor, with the URDF's\) is unstable at dt"),
    ({"flexibility.stiffness": 4300.0},
     r"plant.drive.flexibility.stiffness=4300.0 is unstable at dt=0.002"),
    ({"friction.model": "karnopp"}, r"plant.drive.friction.model = 'karnopp': expected one of"),
    ({"friction.presliding": 0.0}, r"friction.presliding: friction presliding=0.0: expected"),
    ({"friction.bristle_damping": -1.0}, r"friction.bristle_damping: friction bristle_damping="
                                         r"-1.0"),
    ({"flexibility.stiffness": 43.0, "flexibility.corner": 1.5},
     r"flexibility.corner: backlash corner=1.5"),
    # the sliding bristle's rate ω0/z_s = (40/0.26)/0.025 = 6154 /s; 2.5/6154 s = 0.406 ms
    ({"friction.coulomb": 0.46, "friction.model": "lugre"},
     r"unstable at dt=0.002 s.*use plant.drive.friction.presliding z_s ≥ 0.1231 rad.*"
     r"dt ≤ 0.000406 s"),
])
def test_bad_drive_is_refused_naming_the_field(changes, message):
    """Each change is a field of plant.drive; the message names it by its dotted name."""
    changes = {f"plant.drive.{name}": value for name, value in changes.items()}
    with pytest.raises(lc.ParameterError, match=message):
        scenarios.build_run(lc.Experiment().replace({"sim.duration": 0.5, **changes}))


def test_lcp_bench_drive_fields_reach_the_experiment_and_are_refused_by_name(tmp_path,
                                                                            capsys):
    from lcp_control.cli import bench

    given = {"plant.drive.friction.coulomb": "0.46", "plant.drive.friction.side": "motor",
             "plant.drive.flexibility.stiffness": "43",
             "plant.drive.flexibility.backlash": "0.05", "sensing.motor_encoder": "true",
             "plant.drive.urdf_dynamics": "false", "plant.drive.friction.model": "lugre",
             "plant.drive.friction.presliding": "0.03",
             "plant.drive.friction.bristle_damping": "0.01",
             "plant.drive.flexibility.corner": "0.2"}
    args = bench.build_parser().parse_args(
        [word for name, value in given.items() for word in ("--set", f"{name}={value}")])
    experiment = bench.experiment_from_args(args, lc.load_robot("scara"))
    assert tuple(experiment.get(name) for name in given) == (
        0.46, "motor", 43.0, 0.05, True, False, "lugre", 0.03, 0.01, 0.2)
    code = bench.main(["--set", "plant.drive.friction.coulomb=-0.1", "--sizes", "11",
                       "--scenarios", "nominal", "--duration", "0.1",
                       "--out", str(tmp_path / "out")])
    assert code == 2
    assert "plant.drive.friction.coulomb: friction coulomb=-0.1" in capsys.readouterr().err
