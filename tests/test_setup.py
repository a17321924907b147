"""An Experiment is checked before anything is built: each bad field is refused by its dotted
name, when the experiment is made (its own fields), against its robot
(:func:`~lcp_control.experiment.scenarios.check_experiment`) or by its law's factory, before
Pinocchio or a law sees it."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import lcp_control as lc
from lcp_control.experiment import scenarios
from lcp_control.experiment.scenarios import build_run, check_experiment

ROBOTS = Path(__file__).parent / "robots"


def test_the_paper_experiment_and_arm_experiments_pass(planar2, scara):
    # the refusals below are not a check that refuses everything
    check_experiment(lc.Experiment(), scara)
    planar = planar2
    check_experiment(scenarios.arm_experiment(planar, changes={"sim.duration": 1.0}), planar)


def test_scara_guess_on_a_ur5_is_refused_by_name():
    # robot.source="ur5" keeps the SCARA's start.guess: it used to reach inverse kinematics and
    # end in a raw Pinocchio error
    with pytest.raises(lc.ParameterError,
                       match=r"start\.guess=.*expected 6 numbers \(3 given\).*'ur5'"):
        build_run(lc.Experiment().replace({"robot.source": "ur5"}))


# (changes to the paper's experiment, the message expected): fields the experiment refuses as
# soon as it is made, whatever the robot
REFUSED_WHEN_MADE = [
    ({"robot.axes": "xq"}, r"robot\.axes='xq': expected distinct axes of 'xyz'"),
    ({"robot.axes": ("x", "y")}, r"robot\.axes = \('x', 'y'\): expected a text"),
    ({"path.center": (0.45, 0.15)}, r"path\.center = \(0\.45, 0\.15\): expected a list of 3 "
                                    r"numbers"),
    ({"path.center": (0.45, math.nan, 0.37)}, r"path\.center=.*expected finite numbers"),
    ({"path.center": "middle"}, r"path\.center = 'middle': expected a list of 3 numbers"),
    ({"path.radius": 0.0}, r"path\.radius=0\.0: expected a finite number > 0"),
    ({"path.radius": -0.1}, r"path\.radius=-0\.1: expected a finite number > 0"),
    ({"path.period": math.inf}, r"path\.period=inf: expected a finite number > 0"),
    ({"path.ramp": -1.0}, r"path\.ramp=-1\.0: expected a finite number ≥ 0"),
    ({"path.ramp": "slow"}, r"path\.ramp = 'slow': expected a number"),
    ({"law.kp": 0.0}, r"law\.kp=0\.0: expected a finite number > 0"),
    ({"law.nominal.jacobian_scale": 0.0}, r"law\.nominal\.jacobian_scale=0\.0"),
    ({"law.nominal.k_r_scale": -0.25}, r"law\.nominal\.k_r_scale=-0\.25"),
    ({"plant.motors": {"elbow": 0.01}},
     r"plant\.motors\.elbow = 0\.01: expected a table of MotorParameters's fields"),
    ({"plant.motors": [lc.MotorParameters()]}, r"plant\.motors = .*expected a table"),
    ({"gamma": 1e4}, r"gamma: this field is now 'law\.gamma'"),
]


@pytest.mark.parametrize(("changes", "message"), REFUSED_WHEN_MADE,
                         ids=[next(iter(c)) + f"-{i}" for i, (c, _) in
                              enumerate(REFUSED_WHEN_MADE)])
def test_each_bad_field_is_refused_when_the_experiment_is_made(changes, message):
    with pytest.raises(lc.ParameterError, match=message):
        lc.Experiment().replace(changes)


# fields only the robot can tell wrong (the shipped SCARA)
REFUSED_BY_THE_ROBOT = [
    ({"robot.tip": "elbow_link"}, r"robot\.tip='elbow_link'.*tracks frame 'tool'"),
    ({"path.plane": "xw"}, r"path\.plane='xw': expected one of"),
    ({"robot.axes": "xy", "path.plane": "xz"},
     r"path\.plane='xz' moves the tip along \['z'\].*axes='xy'"),
    ({"start.guess": (0.3, 1.2)}, r"start\.guess=.*expected 3 numbers \(2 given\).*'shoulder'"),
    ({"start.guess": (0.3, math.inf, 0.1)}, r"start\.guess=.*expected finite numbers"),
    ({"start.q0": (0.0, 0.5)},
     r"start\.q0=.*expected 3 numbers \(2 given\), the start configuration"),
    ({"start.q0": (3.0, 0.5, 0.1)}, r"start\.q0\[0\] = 3 is outside the limits \[-2\.5, 2\.5\] "
                                    r"of joint 'shoulder'"),
    ({"plant.motors": {"wrist": lc.MotorParameters()}},
     r"motor overrides name unknown joints \['wrist'\]; joints of 'scara'"),
]


@pytest.mark.parametrize(("changes", "message"), REFUSED_BY_THE_ROBOT,
                         ids=[next(iter(c)) + f"-{i}" for i, (c, _) in
                              enumerate(REFUSED_BY_THE_ROBOT)])
def test_each_field_wrong_for_the_robot_is_refused_by_name(scara, changes, message):
    experiment = lc.Experiment().replace(changes)
    with pytest.raises(lc.ParameterError, match=message):
        check_experiment(experiment, scara)
    with pytest.raises(lc.ParameterError, match=message):  # build_run checks before building
        build_run(experiment, robot=scara)


# the law's own parameters, refused by its factory when the run is built
REFUSED_BY_THE_LAW = [
    ({"law.gamma": -3.0}, r"gamma=-3\.0: expected a finite number > 0"),
    ({"law.lam": 0.0}, r"lambda=0\.0: expected a finite number > 0"),
    ({"law.beta": -1.0}, r"beta=-1\.0: expected a finite number ≥ 0"),
    ({"law.initial_scale": math.nan}, r"initial_scale=nan"),
    ({"law.basis_horizon": 0.0}, r"basis_horizon=0\.0"),
    ({"law.terms": 0}, r"terms=0: expected 1 ≤ terms ≤ 1000"),
    ({"law.terms": 11.5}, r"terms=11\.5: expected a whole number"),
    ({"law.seed": -1}, r"seed=-1: expected a whole number ≥ 0"),
]


@pytest.mark.parametrize(("changes", "message"), REFUSED_BY_THE_LAW,
                         ids=[next(iter(c)) + f"-{i}" for i, (c, _) in
                              enumerate(REFUSED_BY_THE_LAW)])
def test_each_bad_law_parameter_is_refused_by_name(scara, changes, message):
    experiment = lc.Experiment().replace({"sim.duration": 0.1, **changes})
    with pytest.raises(lc.ParameterError, match=message):
        build_run(experiment, robot=scara)


def test_unknown_basis_is_refused_with_the_available_ones(scara):
    with pytest.raises(lc.ParameterError, match=r"basis 'hermite' is not known; available bases: "
                                                r"\['chebyshev', 'fourier', 'legendre'\]"):
        build_run(lc.Experiment().replace({"law.basis": "hermite"}), robot=scara)


def test_more_task_axes_than_degrees_of_freedom_is_refused(planar2):
    planar = planar2
    experiment = scenarios.arm_experiment(planar, changes={"sim.duration": 1.0}).replace(
        {"robot.axes": "xyz"})
    with pytest.raises(lc.ParameterError, match=r"robot\.axes='xyz' asks for 3 task coordinates"
                                                r".*2 degrees of freedom"):
        build_run(experiment, robot=planar)


def test_unnormalised_continuous_joint_in_q0_is_refused(continuous3):
    robot = continuous3
    experiment = scenarios.arm_experiment(robot, changes={"sim.duration": 1.0}).replace(
        {"start.q0": (0.0, 0.0, 0.3, 1.0)})
    with pytest.raises(lc.ParameterError, match=r"start\.q0=.*must have unit norm"):
        build_run(experiment, robot=robot)


def test_experiment_axes_are_the_controlled_ones_when_a_robot_is_given(planar2):
    """A robot loaded with other axes lends its model; the run controls the experiment's
    axes."""
    planar = planar2  # loaded with the default 'xyz'
    experiment = scenarios.arm_experiment(planar, changes={"sim.duration": 0.2})
    assert experiment.robot.axes == "xy"
    run = build_run(experiment, robot=planar)
    assert run.robot.model is planar.model
    np.testing.assert_array_equal(run.robot.task_axes, [0, 1])
    assert run.controller.task_dim == 2


def test_arm_experiment_names_the_file_the_robot_came_from(tmp_path):
    """robot.source is the source the arm was loaded from, not its model name: a copy of the
    SCARA's URDF under another file name is loaded again from that file (its model name,
    'scara', names the shipped arm instead)."""
    import shutil

    from lcp_control import load_robot
    from lcp_control.experiment.scenarios import arm_experiment
    from lcp_control.model.robot import scara_urdf

    path = tmp_path / "my_arm.urdf"
    shutil.copy(scara_urdf(), path)
    robot = load_robot(path)
    experiment = arm_experiment(robot)
    assert experiment.robot.source == str(path)
    assert load_robot(experiment.robot.source).description.path == path.resolve()
    assert arm_experiment(load_robot("scara")).robot.source == "scara"
