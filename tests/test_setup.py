"""A Setup is checked against its robot before anything is built: each bad field is refused by
name, before Pinocchio or a controller sees it."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import lcp_control as lc
from lcp_control import scenarios
from lcp_control.scenarios import Setup, build_run, validate_setup

ROBOTS = Path(__file__).parent / "robots"


@pytest.fixture(scope="module")
def scara():
    return lc.load_robot("scara")


def test_the_paper_setup_and_arm_setups_pass(scara):
    validate_setup(Setup(), scara)  # the refusals below are not a check that refuses everything
    planar = lc.load_robot(ROBOTS / "planar2.urdf")
    validate_setup(scenarios.arm_setup(planar, duration=1.0), planar)


def test_scara_guess_on_a_ur5_is_refused_by_name():
    # Setup(robot="ur5") keeps the SCARA's q_guess: it used to reach inverse kinematics and end
    # in a raw Pinocchio error
    with pytest.raises(lc.ParameterError,
                       match=r"Setup\.q_guess=.*expected 6 numbers \(3 given\).*'ur5'"):
        build_run(Setup(robot="ur5"), "nominal")


# (changes to the paper's Setup on the SCARA, the message expected)
REFUSED = [
    ({"tip": "elbow_link"}, r"Setup\.tip='elbow_link'.*tracks frame 'tool'"),
    ({"axes": "xq"}, r"Setup\.axes: axes='xq': expected distinct letters"),
    ({"axes": ("x", "y")}, r"Setup\.axes=\('x', 'y'\): expected letters"),
    ({"plane": "xw"}, r"Setup\.plane='xw': expected one of"),
    ({"axes": "xy", "plane": "xz"}, r"Setup\.plane='xz' moves the tip along \['z'\].*axes='xy'"),
    ({"center": (0.45, 0.15)}, r"Setup\.center=.*expected 3 numbers \(2 given\)"),
    ({"center": (0.45, math.nan, 0.37)}, r"Setup\.center=.*expected finite numbers"),
    ({"center": "middle"}, r"Setup\.center='middle': expected 3 numbers"),
    ({"radius": 0.0}, r"Setup\.radius=0\.0: expected a finite number > 0"),
    ({"radius": -0.1}, r"Setup\.radius=-0\.1: expected a finite number > 0"),
    ({"period": math.inf}, r"Setup\.period=inf: expected a finite number > 0"),
    ({"ramp": -1.0}, r"Setup\.ramp=-1\.0: expected a finite number ≥ 0"),
    ({"ramp": "slow"}, r"Setup\.ramp='slow': expected a finite number ≥ 0"),
    ({"kp": 0.0}, r"Setup\.kp=0\.0: expected a finite number > 0"),
    ({"gamma": -3.0}, r"Setup\.gamma=-3\.0"),
    ({"lam": 0.0}, r"Setup\.lam=0\.0"),
    ({"beta": -1.0}, r"Setup\.beta=-1\.0: expected a finite number ≥ 0"),
    ({"initial_scale": math.nan}, r"Setup\.initial_scale=nan"),
    ({"uncertain_jacobian_scale": 0.0}, r"Setup\.uncertain_jacobian_scale=0\.0"),
    ({"uncertain_k_r_scale": -0.25}, r"Setup\.uncertain_k_r_scale=-0\.25"),
    ({"basis_horizon": 0.0}, r"Setup\.basis_horizon=0\.0"),
    ({"terms": 0}, r"Setup\.terms=0: expected a whole number ≥ 1"),
    ({"terms": 11.5}, r"Setup\.terms=11\.5: expected a whole number"),
    ({"seed": -1}, r"Setup\.seed=-1: expected a whole number ≥ 0"),
    ({"q_guess": (0.3, 1.2)}, r"Setup\.q_guess=.*expected 3 numbers \(2 given\).*'shoulder'"),
    ({"q_guess": (0.3, math.inf, 0.1)}, r"Setup\.q_guess=.*expected finite numbers"),
    ({"q0": (0.0, 0.5)}, r"Setup\.q0=.*expected 3 numbers \(2 given\), the start configuration"),
    ({"q0": (3.0, 0.5, 0.1)}, r"Setup\.q0\[0\] = 3 is outside the limits \[-2\.5, 2\.5\] of "
                              r"joint 'shoulder'"),
    ({"motors": {"wrist": lc.MotorParameters()}},
     r"motor overrides name unknown joints \['wrist'\]; joints of 'scara'"),
    ({"motors": {"elbow": 0.01}}, r"Setup\.motors\['elbow'\] is a float: expected MotorParameters"),
    ({"motors": [lc.MotorParameters()]}, r"Setup\.motors=.*expected a mapping"),
]


@pytest.mark.parametrize(("changes", "message"), REFUSED,
                         ids=[next(iter(c)) + f"-{i}" for i, (c, _) in enumerate(REFUSED)])
def test_each_bad_field_is_refused_by_name(scara, changes, message):
    setup = Setup().replace(**changes)
    with pytest.raises(lc.ParameterError, match=message):
        validate_setup(setup, scara)
    with pytest.raises(lc.ParameterError, match=message):  # build_run checks before building
        build_run(setup, "nominal", robot=scara)


def test_unknown_basis_is_refused_with_the_available_ones(scara):
    with pytest.raises(lc.ParameterError, match=r"basis 'hermite' is not known; available bases: "
                                                r"\['chebyshev', 'fourier', 'legendre'\]"):
        build_run(Setup(basis="hermite"), "nominal", robot=scara)


def test_more_task_axes_than_degrees_of_freedom_is_refused():
    planar = lc.load_robot(ROBOTS / "planar2.urdf")
    setup = scenarios.arm_setup(planar, duration=1.0).replace(axes="xyz")
    with pytest.raises(lc.ParameterError, match=r"Setup\.axes='xyz' asks for 3 task coordinates.*"
                                                r"2 degrees of freedom"):
        build_run(setup, "nominal", robot=planar)


def test_unnormalised_continuous_joint_in_q0_is_refused():
    robot = lc.load_robot(ROBOTS / "continuous3.urdf")
    setup = scenarios.arm_setup(robot, duration=1.0).replace(q0=(0.0, 0.0, 0.3, 1.0))
    with pytest.raises(lc.ParameterError, match=r"Setup\.q0=.*must have unit norm"):
        build_run(setup, "nominal", robot=robot)


def test_setup_axes_are_the_controlled_ones_when_a_robot_is_given():
    """A robot loaded with other axes lends its model; the run controls the setup's axes."""
    planar = lc.load_robot(ROBOTS / "planar2.urdf")  # loaded with the default 'xyz'
    setup = scenarios.arm_setup(planar, duration=0.2)
    assert setup.axes == "xy"
    run = build_run(setup, "nominal", robot=planar)
    assert run.robot.model is planar.model
    np.testing.assert_array_equal(run.robot.task_axes, [0, 1])
    assert run.controller.task_dim == 2


def test_arm_setup_names_the_file_the_robot_came_from(tmp_path):
    """Setup.robot is the source the arm was loaded from, not its model name: a copy of the
    SCARA's URDF under another file name is loaded again from that file (its model name,
    'scara', names the shipped arm instead)."""
    import shutil

    from lcp_control import load_robot
    from lcp_control.robot import scara_urdf
    from lcp_control.scenarios import arm_setup

    path = tmp_path / "my_arm.urdf"
    shutil.copy(scara_urdf(), path)
    robot = load_robot(path)
    setup = arm_setup(robot)
    assert setup.robot == str(path)
    assert load_robot(setup.robot).description.path == path.resolve()
    assert arm_setup(load_robot("scara")).robot == "scara"
