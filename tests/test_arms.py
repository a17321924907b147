"""The same law on other arms: example-robot-data by name, small URDFs of every joint kind."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import lcp_control as lc
from lcp_control import scenarios
from lcp_control.feasibility import check_feasible, required_voltage

ROBOTS = Path(__file__).parent / "robots"


def test_load_example_robot_data_arms_by_name():
    ur5 = lc.load_robot("ur5")
    assert (ur5.nq, ur5.nv, ur5.tip) == (6, 6, "tool0")
    panda = lc.load_robot("panda")  # its finger mimic group is frozen: 7 arm joints remain
    assert (panda.nq, panda.nv, panda.tip) == (7, 7, "panda_hand_tcp")


def test_unknown_robot_name_lists_available_names():
    with pytest.raises(lc.RobotNotFoundError, match=r"'ur55'.*Available robot names:.*'panda'"):
        lc.load_robot("ur55")


def test_unknown_frame_lists_frames():
    with pytest.raises(lc.FrameNotFoundError, match=r"Frame 'hand' does not exist.*'tool0'"):
        lc.load_robot("ur5", tip="hand")


def test_branch_is_reduced_to_the_tip_chain_and_others_locked():
    path = ROBOTS / "branched.urdf"
    robot = lc.load_robot(path, tip="right_tip", locked={"l1": 0.5})
    assert robot.dof_names == ["r1", "r2", "r3"]
    left = lc.load_robot(path, tip="left_tip")
    assert left.dof_names == ["l1", "l2"]
    # the locked left arm sits at l1 = 0.5 in the reduced model
    full = pin.buildModelFromUrdf(str(path))
    data = full.createData()
    q = np.zeros(full.nq)
    q[full.joints[full.getJointId("l1")].idx_q] = 0.5
    pin.framesForwardKinematics(full, data, q)
    pin.framesForwardKinematics(robot.model, robot.data, robot.neutral())
    fid_full = [i for i, f in enumerate(full.frames) if f.name == "left_tip"][-1]
    fid_red = [i for i, f in enumerate(robot.model.frames) if f.name == "left_tip"][-1]
    np.testing.assert_allclose(robot.data.oMf[fid_red].translation,
                               data.oMf[fid_full].translation, atol=1e-12)
    with pytest.raises(lc.ParameterError, match=r"\['r2'\] are on the chain"):
        lc.load_robot(path, tip="right_tip", locked={"r2": 0.1})


def _track(robot, q0, duration=4.0, **changes):
    setup = scenarios.arm_setup(robot, q0=q0, duration=duration, **changes)
    run = scenarios.build_run(setup, "nominal", robot=robot)
    return run, run.simulate()


def test_planar_two_link_arm_tracks_its_reachable_axes():
    robot = lc.load_robot(ROBOTS / "planar2.urdf", axes="xy")
    run, res = _track(robot, np.array([0.4, 1.2]))
    m = res.metrics()
    assert res.x.shape[1] == 3 and robot.task_dim == 2
    assert m["final_error"] < 1e-3 and m["max_abs_voltage"] <= 40.0


def test_continuous_joint_arm_keeps_nq_and_nv_apart():
    robot = lc.load_robot(ROBOTS / "continuous3.urdf")
    assert (robot.nq, robot.nv) == (4, 3)
    q0 = pin.integrate(robot.model, robot.neutral(), np.array([0.3, 0.4, 1.0]))
    run, res = _track(robot, q0)
    assert res.q.shape == (len(res.t), 4) and res.q_dot.shape == (len(res.t), 3)
    # the continuous joint's (cos, sin) stays on the unit circle: configurations are integrated
    # on the manifold, not as q + v dt
    np.testing.assert_allclose(np.hypot(res.q[:, 0], res.q[:, 1]), 1.0, atol=1e-12)
    assert res.metrics()["final_error"] < 1e-3


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_six_and_seven_dof_arms_track_a_5cm_circle(name):
    robot = lc.load_robot(name)
    run, res = _track(robot, None, duration=6.0)
    m = res.metrics()
    assert m["final_error"] < 1e-3
    assert m["max_abs_voltage"] <= 40.0
    assert np.max(np.abs(res.coefficients)) < 100.0


def test_redundant_arm_posture_term_keeps_task_and_pulls_posture():
    robot = lc.load_robot("panda")
    setup = scenarios.arm_setup(robot, duration=3.0)
    run = scenarios.build_run(setup, "no-robust", robot=robot)
    rest = np.asarray(setup.q0) + 0.3
    ctrl = lc.TaskSpaceController(run.controller.nominal, setup.kp, posture_gain=2.0, posture=rest)
    res = lc.Simulator(run.plant, ctrl, run.trajectory).run(3.0, setup.dt, run.q0)
    plain = run.simulate()
    assert res.metrics()["final_error"] < 2 * plain.metrics()["final_error"] + 1e-4
    assert np.linalg.norm(res.q[-1] - rest) < np.linalg.norm(plain.q[-1] - rest)


def test_needed_voltage_matches_the_closed_loop_voltage():
    """Inverse dynamics of the motor model (feasibility) vs the simulated nominal law."""
    run = scenarios.build_run(scenarios.Setup(duration=4.0), "nominal")
    needed = required_voltage(run.plant, run.trajectory, run.q0, 4.0, dt=1e-3)
    res = run.simulate()
    k = res.t.searchsorted([1.0, 2.0, 3.0])
    np.testing.assert_allclose(needed.voltage[[1000, 2000, 3000]], res.voltage[k], atol=0.05)
    assert needed.feasible and needed.path_error < 1e-5


def test_infeasible_path_names_joint_and_time():
    run = scenarios.build_run(scenarios.Setup(duration=1.0), "nominal")
    fast = lc.Circle((0.45, 0.15, 0.37), 0.1, 0.5, ramp=0.2)
    with pytest.raises(lc.TrajectoryError, match=r"joint '\w+' would need -?\d+\.\d V at t = "):
        check_feasible(run.plant, fast, run.q0, 1.0)
    far = lc.Circle((0.6, 0.15, 0.37), 0.3, 5.0)
    with pytest.raises(lc.TrajectoryError, match="leaves the workspace"):
        check_feasible(run.plant, far, run.q0, 5.0)


def test_default_configuration_of_continuous_joints_is_a_configuration():
    robot = lc.load_robot(ROBOTS / "continuous3.urdf")
    middle = robot.middle()
    assert pin.isNormalized(robot.model, middle)  # (cos, sin) = (1, 0), not the limits' (0, 0)
    np.testing.assert_allclose(middle, [1.0, 0.0, 0.0, 0.0])
    setup = scenarios.arm_setup(robot)
    assert pin.isNormalized(robot.model, np.asarray(setup.q0))


def test_unnormalised_initial_configuration_is_refused():
    robot = lc.load_robot(ROBOTS / "continuous3.urdf")
    plant = lc.ElectricPlant(robot, lc.MotorSet.for_robot(robot))
    ctrl = lc.TaskSpaceController(lc.NominalModel(robot, plant.motors), 20.0)
    traj = lc.Circle((0.5, 0.0, 0.3), 0.05, 5.0)
    with pytest.raises(lc.ParameterError, match="continuous joint's .* must have unit norm"):
        lc.Simulator(plant, ctrl, traj).run(0.1, 1e-3, np.array([0.0, 0.0, 0.3, 1.0]))
