"""The same law on other arms: example-robot-data by name, small URDFs of every joint kind."""

from __future__ import annotations

import json
import re
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import lcp_control as lc
from lcp_control.core.exceptions import RobotDescriptionWarning, TipFrameError
from lcp_control.experiment import scenarios
from lcp_control.model.validation import check_configuration
from lcp_control.paths.feasibility import check_feasible, required_voltage
from lcp_control.paths.placement import READY_POSES, Placement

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


def _track(robot, q0, duration=4.0):
    experiment = scenarios.arm_experiment(robot, q0, changes={"sim.duration": duration})
    run = scenarios.build_run(experiment, robot=robot)
    return run, run.simulate()


def _commanded_within_limits(res) -> None:
    """What the law asked for, before the drive clips it to ±v_max, stays inside the limits."""
    assert np.all(np.abs(res.voltage_command) <= res.v_max), np.abs(res.voltage_command).max()
    assert not np.any(res.saturation)


def test_planar_two_link_arm_tracks_its_reachable_axes():
    robot = lc.load_robot(ROBOTS / "planar2.urdf", axes="xy")
    run, res = _track(robot, np.array([0.4, 1.2]))
    m = res.metrics()
    assert res.x.shape[1] == 3 and robot.task_dim == 2
    assert m["final_error_mm"] < 1.0
    _commanded_within_limits(res)


def test_continuous_joint_arm_keeps_nq_and_nv_apart(continuous3):
    robot = continuous3
    assert (robot.nq, robot.nv) == (4, 3)
    q0 = pin.integrate(robot.model, robot.neutral(), np.array([0.3, 0.4, 1.0]))
    run, res = _track(robot, q0)
    assert res.q.shape == (len(res.t), 4) and res.q_dot.shape == (len(res.t), 3)
    # the continuous joint's (cos, sin) stays on the unit circle: configurations are integrated
    # on the manifold, not as q + v dt
    np.testing.assert_allclose(np.hypot(res.q[:, 0], res.q[:, 1]), 1.0, atol=1e-12)
    assert res.metrics()["final_error_mm"] < 1.0


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_six_and_seven_dof_arms_track_a_5cm_circle(request, name):
    robot = request.getfixturevalue(name)  # the shared ur5 or panda
    run, res = _track(robot, None, duration=6.0)
    m = res.metrics()
    assert m["final_error_mm"] < 1.0
    _commanded_within_limits(res)
    assert np.max(np.abs(res.coefficients)) < 100.0


def test_redundant_arm_posture_term_keeps_task_and_pulls_posture(panda):
    robot = panda
    experiment = scenarios.arm_experiment(robot, changes={"sim.duration": 3.0})
    run = scenarios.build_run(experiment.with_scenario("no-robust"), robot=robot)
    rest = np.asarray(experiment.start.q0) + 0.3
    ctrl = lc.TaskSpaceLaw(run.controller.nominal, experiment.law.kp, posture_gain=2.0,
                                  posture=rest)
    res = lc.Simulator(run.plant, ctrl, run.trajectory).simulate(3.0, experiment.sim.dt, run.q0)
    plain = run.simulate()
    assert res.metrics()["final_error_mm"] < 2 * plain.metrics()["final_error_mm"] + 0.1
    assert np.linalg.norm(res.q[-1] - rest) < np.linalg.norm(plain.q[-1] - rest)


def test_needed_voltage_matches_the_closed_loop_voltage():
    """Inverse dynamics of the motor model (feasibility) vs the simulated nominal law."""
    run = scenarios.build_run(lc.Experiment().replace({"sim.duration": 4.0}))
    needed = required_voltage(run.plant, run.trajectory, run.q0, 4.0, dt=1e-3)
    res = run.simulate()
    k = res.t.searchsorted([1.0, 2.0, 3.0])
    np.testing.assert_allclose(needed.voltage[[1000, 2000, 3000]], res.voltage[k], atol=0.05)
    assert needed.feasible and needed.path_error < 1e-5


def test_infeasible_path_names_joint_and_time():
    run = scenarios.build_run(lc.Experiment().replace({"sim.duration": 1.0}))
    fast = lc.Circle((0.45, 0.15, 0.37), 0.1, 0.5, ramp=0.2)
    with pytest.raises(lc.TrajectoryError, match=r"joint '\w+' would need -?\d+\.\d V at t = "):
        check_feasible(run.plant, fast, run.q0, 1.0)
    far = lc.Circle((0.6, 0.15, 0.37), 0.3, 5.0)
    with pytest.raises(lc.TrajectoryError, match="leaves the workspace"):
        check_feasible(run.plant, far, run.q0, 5.0)


def test_default_configuration_of_continuous_joints_is_a_configuration(continuous3):
    robot = continuous3
    middle = robot.middle()
    assert pin.isNormalized(robot.model, middle)  # (cos, sin) = (1, 0), not the limits' (0, 0)
    np.testing.assert_allclose(middle, [1.0, 0.0, 0.0, 0.0])
    experiment = scenarios.arm_experiment(robot)
    assert pin.isNormalized(robot.model, np.asarray(experiment.start.q0))


def test_unnormalised_initial_configuration_is_refused(continuous3):
    robot = continuous3
    plant = lc.ElectricPlant(robot, lc.MotorSet.for_robot(robot))
    ctrl = lc.TaskSpaceLaw(lc.NominalModel(robot, plant.motors), 20.0)
    traj = lc.Circle((0.5, 0.0, 0.3), 0.05, 5.0)
    with pytest.raises(lc.ParameterError, match="continuous joint's .* must have unit norm"):
        lc.Simulator(plant, ctrl, traj).simulate(0.1, 1e-3, np.array([0.0, 0.0, 0.3, 1.0]))


# --- where the circle goes: start pose, axes, plane, radius (lcp_control.paths.placement) ---
def _planar_urdf(path: Path, axis: str, lengths=(0.3, 0.25)) -> Path:
    """A planar arm of boxes whose revolute joints all turn about ``axis`` ("1 0 0", ...)."""
    links, joints, parent = ['<link name="base"/>'], [], "base"
    offset = "0 0 0"
    for i, length in enumerate(lengths, start=1):
        mass = 1.0 / i
        inertia = mass * length**2 / 12.0
        joints.append(
            f'<joint name="j{i}" type="revolute"><parent link="{parent}"/><child link="l{i}"/>'
            f'<origin xyz="{offset}"/><axis xyz="{axis}"/>'
            f'<limit lower="-3" upper="3" effort="50" velocity="3"/></joint>'
        )
        # links lie along the one axis orthogonal to both the joint axis and, for x, z
        along = {"0 0 1": "x", "0 1 0": "x", "1 0 0": "y"}[axis]
        vec = {"x": f"{length} 0 0", "y": f"0 {length} 0"}[along]
        half = {"x": f"{length / 2} 0 0", "y": f"0 {length / 2} 0"}[along]
        links.append(
            f'<link name="l{i}"><inertial><origin xyz="{half}"/><mass value="{mass}"/>'
            f'<inertia ixx="{inertia}" ixy="0" ixz="0" iyy="{inertia}" iyz="0" izz="{inertia}"/>'
            f'</inertial></link>'
        )
        parent, offset = f"l{i}", vec
    joints.append(f'<joint name="tip_joint" type="fixed"><parent link="{parent}"/>'
                  f'<child link="tip"/><origin xyz="{offset}"/></joint>')
    links.append('<link name="tip"/>')
    path.write_text(f'<?xml version="1.0"?><robot name="planar">{"".join(links + joints)}</robot>')
    return path


@pytest.mark.parametrize(("axis", "plane"), [("0 0 1", "xy"), ("0 1 0", "xz"), ("1 0 0", "yz")])
def test_arm_with_fewer_dof_than_task_axes_gets_axes_and_plane_from_its_jacobian(
    tmp_path, axis, plane
):
    # joints turning about one axis a move the tip orthogonally to a: the controlled axes must
    # be the other two, and the circle lies in their plane
    robot = lc.load_robot(_planar_urdf(tmp_path / "planar.urdf", axis))  # default axes 'xyz'
    experiment, placement = scenarios.arm_placement(robot, changes={"sim.duration": 3.0})
    assert (placement.axes, placement.plane, experiment.robot.axes,
            experiment.path.plane) == (plane,) * 4
    assert placement.robot.task_dim == 2 and placement.robot.model is robot.model
    run = scenarios.build_run(experiment, robot=robot)
    res = run.simulate()
    assert res.metrics()["final_error_mm"] < 1.0
    _commanded_within_limits(res)
    free = "xyz".index(next(a for a in "xyz" if a not in plane))
    np.testing.assert_allclose(res.x[:, free], res.x[0, free], atol=1e-9)  # never leaves the plane


def test_planar_arm_with_three_joints_controls_the_two_axes_it_moves_in(tmp_path):
    # nv = 3 = task axes, but J has rank 2 everywhere: its z row is zero
    robot = lc.load_robot(_planar_urdf(tmp_path / "planar3.urdf", "0 0 1", (0.3, 0.25, 0.1)))
    assert robot.nv == 3
    _, placement = scenarios.arm_placement(robot, changes={"sim.duration": 1.0})
    assert placement.axes == "xy" and placement.plane == "xy"
    np.testing.assert_allclose(robot.task_jacobian(placement.q0)[2], 0.0, atol=1e-12)


def test_search_moves_on_when_the_default_circle_leaves_the_workspace():
    """finger_edu: the default pose cannot hold a 5 cm xy circle; another candidate can."""
    robot = lc.load_robot("finger_edu")
    experiment, placement = scenarios.arm_placement(robot)
    first, chosen = placement.attempts[0], placement.attempts[-1]
    assert placement.searched and "out of reach" in first.failure
    assert chosen.failure is None and placement.describe()["rejected"][0].startswith(first.pose)
    # the rejected candidate, asked for explicitly, is refused for the same reason
    with pytest.raises(lc.TrajectoryError, match=r"1 candidate tried") as info:
        scenarios.arm_placement(robot, np.array(first.q0), changes={
            "path.radius": first.radius, "path.plane": first.plane})
    assert first.failure in str(info.value)
    # the chosen one is tracked: the closed loop follows it within the voltage limits
    res = scenarios.build_run(experiment, robot=placement.robot).simulate()
    assert res.metrics()["final_error_mm"] < 1.0
    _commanded_within_limits(res)


def test_explicit_start_pose_radius_and_plane_are_honoured(ur5):
    robot = ur5
    q0 = np.array(READY_POSES["ur5"]) + 0.1
    experiment, placement = scenarios.arm_placement(robot, q0, changes={"path.radius": 0.03,
                                                                        "path.plane": "xz"})
    assert (placement.pose, placement.radius, placement.plane) == ("given", 0.03, "xz")
    assert not placement.searched
    np.testing.assert_array_equal(experiment.start.q0, q0)
    assert (experiment.path.radius, experiment.path.plane, experiment.robot.axes) == (
        0.03, "xz", "xyz")


@pytest.mark.parametrize(("q0", "changes", "message"), [
    (np.array([0.1]), {}, r"q0=.*expected 2 numbers \(1 given\)"),
    (np.array([0.1, 2.9]), {}, r"q0\[1\] = 2\.9 is outside the limits \[-2\.8, 2\.8\] of "
                               r"joint 'j2'"),
    (None, {"path.radius": -0.01}, r"radius=-0\.01: expected a finite number > 0"),
    (None, {"robot.axes": "xyz"}, r"axes='xyz' asks for 3 task coordinates.*2 degrees of "
                                  r"freedom"),
    (None, {"robot.axes": "xy", "path.plane": "yz"}, r"plane='yz' moves the tip along \['z'\]"),
])
def test_explicit_values_that_do_not_suit_the_arm_are_refused(planar2, q0, changes, message):
    robot = planar2
    with pytest.raises(lc.ParameterError, match=message):
        scenarios.arm_placement(robot, q0, changes={"sim.duration": 1.0, **changes})


def test_when_nothing_fits_the_message_lists_each_candidate_and_its_failure(planar2):
    robot = planar2  # reach 0.55 m: a 1 m circle cannot fit
    with pytest.raises(lc.TrajectoryError) as info:
        scenarios.arm_placement(robot, changes={"path.radius": 1.0, "sim.duration": 2.0})
    lines = str(info.value).splitlines()
    assert lines[0].startswith("no circle fits 'planar2': ")
    tried = [line for line in lines if line.startswith("  ")]
    assert len(tried) == int(lines[0].split(": ")[1].split()[0]) >= 2
    assert all(re.search(r"axes xy, xy plane, r = 1000 mm: out of reach from t = \d\.\d\d s "
                         r"\(\d+\.\d mm there\)", t)
               for t in tried)
    # too fast for the motors: every candidate names the joint and the voltage it would need
    with pytest.raises(lc.TrajectoryError) as info:
        scenarios.arm_placement(robot, changes={"path.period": 0.3, "path.radius": 0.05,
                                                "sim.duration": 2.0})
    tried = [line for line in str(info.value).splitlines() if line.startswith("  ")]
    peaks = [float(re.search(r"would need up to (\d+\.\d) V \(limit ±40 V\)", t).group(1))
             for t in tried]
    assert min(peaks) > 40.0


def _example(*args: str) -> subprocess.CompletedProcess:
    script = Path(__file__).parent.parent / "examples" / "arm_tracking.py"
    return subprocess.run([sys.executable, str(script), *args], capture_output=True, text=True,
                          timeout=300)


@pytest.mark.examples
def test_arm_example_runs_a_planar_arm_with_no_option_and_records_its_placement(tmp_path):
    done = _example("--robot", str(ROBOTS / "planar2.urdf"), "--out", str(tmp_path))
    assert done.returncode == 0, done.stderr
    assert "controlled axes xy; circle of 50 mm in the xy plane" in done.stdout
    summary = json.loads((tmp_path / "summary.json").read_text())
    placement = summary["placement"]
    assert (placement["axes"], placement["plane"], placement["radius"]) == ("xy", "xy", 0.05)
    assert summary["experiment"]["start"]["q0"] == placement["q0"] and not placement["searched"]
    nominal = next(r for r in summary["runs"] if r["scenario"] == "nominal")
    assert nominal["max_abs_voltage_command_V"] <= 40.0 and nominal["final_error_mm"] < 1.0


@pytest.mark.examples
def test_arm_example_refuses_a_start_pose_of_the_wrong_size():
    done = _example("--robot", "ur5", "--q0", "0.1", "0.2")
    assert done.returncode != 0 and "Traceback" not in done.stderr
    assert "error: q0=[0.1, 0.2]: expected 6 numbers (2 given)" in done.stderr


def test_candidate_start_poses_are_configurations_inside_the_limits(continuous3):
    from lcp_control.paths.placement import _candidate_poses

    robot = continuous3  # (cos θ, sin θ) of a continuous joint
    poses = _candidate_poses(robot)
    assert len(poses) > 1
    for _, q in poses:  # clipping (cos θ, sin θ) coordinate-wise would leave the unit circle
        assert pin.isNormalized(robot.model, q, 1e-12)
        assert np.all(q >= robot.lower_limits) and np.all(q <= robot.upper_limits)


# --- CAD placeholder limits and tips on a joint axis (lcp_control.model.urdf.limits, task_tip) ---
PLACEHOLDER = ("0", "0", "0", "0")  # lower, upper, effort, velocity: "not given"


def _pendulum_urdf(path: Path, limits, *, links: str = "", com2: str = "0 0 0.1") -> Path:
    """Revolute joints about x, each 0.1 m above the last (one per entry of ``limits``: lower,
    upper, effort, velocity), and ``links``: extra URDF text (fixed links on the last one)."""
    parts, parent = ['<link name="base"/>'], "base"
    for i, (lower, upper, effort, velocity) in enumerate(limits, start=1):
        com = com2 if i == len(limits) else "0 0 0.05"
        parts.append(
            f'<link name="l{i}"><inertial><origin xyz="{com}"/><mass value="0.3"/>'
            f'<inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-4"/></inertial></link>'
            f'<joint name="j{i}" type="revolute"><parent link="{parent}"/><child link="l{i}"/>'
            f'<origin xyz="0 0 {0.1 if i > 1 else 0}"/><axis xyz="1 0 0"/>'
            f'<limit lower="{lower}" upper="{upper}" effort="{effort}" velocity="{velocity}"/>'
            f"</joint>"
        )
        parent = f"l{i}"
    path.write_text(f'<?xml version="1.0"?><robot name="cad_arm">{"".join(parts)}{links}</robot>')
    return path


def _fixed_link(name: str, parent: str, xyz: str) -> str:
    return (f'<link name="{name}"/><joint name="{name}_joint" type="fixed"><parent link='
            f'"{parent}"/><child link="{name}"/><origin xyz="{xyz}"/></joint>')


def _load_recording(*args, **kwargs) -> tuple[lc.Robot, list[str]]:
    """The robot, and the messages of every RobotDescriptionWarning its loading issued."""
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        robot = lc.load_robot(*args, **kwargs)
    return robot, [str(w.message) for w in seen if issubclass(w.category, RobotDescriptionWarning)]


def _task_rank_at_start(robot: lc.Robot, duration: float = 2.0) -> tuple[int, Placement]:
    """Rank of the tip's Jacobian on the controlled axes at the chosen start pose, and the
    placement (its circle)."""
    _, placement = scenarios.arm_placement(robot, changes={"sim.duration": duration})
    jac = placement.robot.task_jacobian(placement.q0)[placement.robot.task_axes]
    values = np.linalg.svd(jac, compute_uv=False)
    return int(np.sum(values > 1e-3 * values[0])), placement


def test_cad_placeholder_limits_are_read_as_none_with_one_warning(tmp_path):
    limits = [PLACEHOLDER, ("-2", "2", "5", "3"), PLACEHOLDER]
    path = _pendulum_urdf(tmp_path / "cad.urdf", limits, links=_fixed_link("tip", "l3", "0 0 0.1"))
    robot, messages = _load_recording(path)
    assert len(messages) == 1, messages  # one warning for the file, naming every such joint
    assert str(path.resolve()) in messages[0] and "'cad_arm'" in messages[0]
    assert "joints ['j1', 'j3'] have the CAD placeholder" in messages[0]
    assert robot.description.placeholder_limits == ("j1", "j3") and robot.tip == "tip"
    np.testing.assert_array_equal(robot.lower_limits, [-np.inf, -2.0, -np.inf])
    np.testing.assert_array_equal(robot.upper_limits, [np.inf, 2.0, np.inf])
    np.testing.assert_array_equal(robot.model.effortLimit, [np.inf, 5.0, np.inf])
    np.testing.assert_array_equal(robot.model.velocityLimit, [np.inf, 3.0, np.inf])
    # validation reads the same limits: free joints take any angle, j2 keeps its own
    check_configuration("q0", np.array([4.0, 1.0, -7.0]), robot)
    with pytest.raises(lc.ParameterError, match=r"q0\[1\] = 2\.5 is outside the limits "
                                                r"\[-2, 2\] of joint 'j2'"):
        check_configuration("q0", np.array([0.0, 2.5, 0.0]), robot)
    rank, placement = _task_rank_at_start(robot)
    assert rank == len(placement.axes) == 2 and placement.axes == "yz"


@pytest.mark.parametrize("limit", [("0", "0", "5", "0"), ("0", "0", "0", "3"),
                                   ("0.5", "0.5", "0", "0")])
def test_a_joint_locked_on_purpose_is_not_a_placeholder_and_is_still_refused(tmp_path, limit):
    # lower = upper with an effort or a velocity, or away from 0: a real lock, no warning
    path = _pendulum_urdf(tmp_path / "locked.urdf", [limit, limit],
                          links=_fixed_link("tip", "l2", "0 0 0.1"))
    robot, messages = _load_recording(path)
    assert messages == [] and robot.description.placeholder_limits == ()
    np.testing.assert_array_equal(robot.lower_limits, robot.upper_limits)
    with pytest.raises(lc.TrajectoryError, match=r"joints \['j1', 'j2'\].*equal lower and upper "
                                                 r"limits"):
        scenarios.arm_placement(robot)


def test_double_pendulum_placeholders_are_read_as_none_and_its_tip_moves_off_the_axis():
    robot, messages = _load_recording("double_pendulum")  # a SolidWorks export
    placeholders = [m for m in messages if "placeholder" in m]
    assert len(placeholders) == 1 and "double_pendulum.urdf: robot '2dof_planar'" in placeholders[0]
    assert "joints ['joint1', 'joint2'] have" in placeholders[0]
    assert np.all(np.isinf(robot.lower_limits)) and np.all(np.isinf(robot.upper_limits))
    assert robot.tip == "link2_com"  # link2 lies on joint2's axis
    rank, placement = _task_rank_at_start(robot)
    assert rank == 2 and placement.axes == "yz"


def test_default_tip_on_the_last_joints_axis_moves_to_a_frame_of_its_body(tmp_path):
    # 'tool' (Pinocchio's last frame: the default tip) lies on j2's x axis, 'marker' 0.2 m off it
    links = _fixed_link("marker", "l2", "0 0 0.2") + _fixed_link("tool", "l2", "0.05 0 0")
    path = _pendulum_urdf(tmp_path / "tool.urdf", [("-3", "3", "5", "3")] * 2, links=links)
    robot, messages = _load_recording(path)
    assert robot.tip == "marker"
    assert messages == [
        "the tip frame 'tool' of 'cad_arm' lies on the axis of joint 'j2': its position does "
        "not see that joint and moves in 1 direction, a point off the axis in 2; tracking "
        "'marker' instead; frames that would work: ['marker', 'l2_com'] ('l2_com': the centre "
        "of mass of the body of link 'l2', a frame the toolkit adds) (tip=...)"
    ]
    tool = robot.model.getFrameId("tool")
    jac = pin.computeFrameJacobian(robot.model, robot.data, robot.middle() + 0.4, tool,
                                   pin.LOCAL_WORLD_ALIGNED)[:3]
    np.testing.assert_allclose(jac[:, 1], 0.0, atol=1e-15)  # the tool frame does not see j2
    rank, placement = _task_rank_at_start(robot)
    assert rank == 2 and placement.axes == "yz"
    # named explicitly, the same frame is refused with the frames that would work
    with pytest.raises(TipFrameError, match=r"tip frame 'tool' .* axis of joint 'j2'.*frames "
                                            r"that would work: \['marker', 'l2_com'\] \('l2_com': "
                                            r"the centre of mass"):
        lc.load_robot(path, tip="tool")
    # a robot built by hand on that frame: no circle, and the message names the tips that work
    with pytest.raises(lc.TrajectoryError, match=r"tip frame 'tool' .* fewer than 2 directions.*"
                                                 r"tips that do: \['marker', 'l2_com'\]"):
        scenarios.arm_placement(lc.Robot(robot.model, "tool"), changes={"sim.duration": 1.0})


def test_double_pendulum_continuous_tracks_the_centre_of_mass_of_its_last_link():
    robot, messages = _load_recording("double_pendulum_continuous")
    tip = [m for m in messages if "tip frame" in m]
    assert len(tip) == 1 and "tip frame 'link2'" in tip[0] and "joint 'joint2'" in tip[0]
    assert "tracking 'link2_com' instead; frames that would work: ['link2_com'] ('link2_com': " \
           "the centre of mass of the body of link 'link2'" in tip[0]
    assert robot.tip == "link2_com" and robot.nq == 4
    frame = robot.model.frames[robot.tip_id]
    np.testing.assert_allclose(frame.placement.translation, robot.model.inertias[2].lever)
    assert np.hypot(*frame.placement.translation[1:]) > 0.1  # 0.1 m off joint2's x axis
    rank, placement = _task_rank_at_start(robot)
    assert rank == 2 and placement.axes == "yz"
    # the name loads again (a study reloads its robot by name and tip), without a tip warning
    again, messages = _load_recording("double_pendulum_continuous", tip="link2_com")
    assert not [m for m in messages if "tip frame" in m]
    np.testing.assert_array_equal(again.tip_position(placement.q0),
                                  robot.tip_position(placement.q0))


def test_a_tip_named_on_the_axis_is_refused_with_the_frames_that_would_work():
    with pytest.raises(TipFrameError, match=r"tip frame 'link2' of '2dof_planar' lies on the axis "
                                            r"of joint 'joint2'.*moves in 1 direction, a point off "
                                            r"the axis in 2; frames that would work: "
                                            r"\['link2_com'\]"), \
            pytest.warns(RobotDescriptionWarning, match="CAD placeholder"):
        lc.load_robot("double_pendulum_continuous", tip="link2")


def test_a_tip_on_the_axis_with_no_frame_off_it_is_kept_and_its_circle_refused(tmp_path):
    # l2's only frame and its centre of mass both lie on j2's x axis: nothing better to track
    path = _pendulum_urdf(tmp_path / "bare.urdf", [("-3", "3", "5", "3")] * 2, com2="0.05 0 0")
    robot, messages = _load_recording(path)
    assert robot.tip == "l2" and messages == []  # it loads (dynamics, viewer) as it is
    with pytest.raises(lc.TrajectoryError, match=r"tip frame 'l2' of 'cad_arm' moves in fewer "
                                                 r"than 2 directions.*no link or operational "
                                                 r"frame of its chain does, nor any body's centre "
                                                 r"of mass"):
        scenarios.arm_placement(robot, changes={"sim.duration": 1.0})


def test_a_tip_on_the_last_axis_that_loses_no_direction_is_kept():
    # UR5's tool0 lies on wrist_3's axis, but the other five joints move it in 3 directions
    robot, messages = _load_recording("ur5")
    assert robot.tip == "tool0" and messages == []
    jac = robot.task_jacobian(np.array(READY_POSES["ur5"]))
    np.testing.assert_allclose(jac[:, 5], 0.0, atol=1e-12)
    assert np.linalg.matrix_rank(jac) == 3
