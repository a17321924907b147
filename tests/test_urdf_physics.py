"""Rewritten URDFs keep their physics.

``read_urdf`` hands Pinocchio a rewritten text: mimic groups frozen into fixed joints (whose
bodies Pinocchio then lumps into the link that carries them), axes normalised, mesh paths made
absolute. The reference is Pinocchio's own model of the ORIGINAL file built with ``mimic=True``
(followers slaved to their leader by Pinocchio's mimic joints), with every frozen leader at
q = 0. At the same arm configuration both models must have the same total mass, the same joint-
space inertia matrix (CRBA) on the arm's joints, the same composite inertia of every subtree in
the world frame, and every link at the same place.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from lcp_control import RobotDescriptionError, UnsupportedRobotError, load_robot
from lcp_control.model.urdf import read_urdf

CORPUS = Path(__file__).parent / "urdf_corpus"
SAMPLES = 5


def _original_configuration(original: pin.Model, model: pin.Model, q: np.ndarray) -> np.ndarray:
    """``q`` of ``model`` placed in ``original``: joints by name, every other joint at 0."""
    q_original = pin.neutral(original)
    for j in range(1, model.njoints):
        k = original.getJointId(model.names[j])
        q_original[original.idx_qs[k] : original.idx_qs[k] + original.nqs[k]] = (
            q[model.idx_qs[j] : model.idx_qs[j] + model.nqs[j]]
        )
    return q_original


def _load(source: str | Path) -> tuple[pin.Model, pin.Model, tuple[str, ...]]:
    """(toolkit model, Pinocchio's mimic model of the original file, frozen joint names)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        robot = load_robot(source)
    original = pin.buildModelFromXML(robot.description.path.read_text(), mimic=True)
    return robot.model, original, robot.description.frozen_joints


@pytest.mark.parametrize(
    ("source", "frozen"),
    [
        (CORPUS / "mimic_gripper.urdf", ("finger_left_joint", "finger_right_joint")),
        ("panda", ("panda_finger_joint1", "panda_finger_joint2")),
        (CORPUS / "valid_nonunit_axis.urdf", ()),
    ],
)
def test_rewritten_robot_has_the_physics_of_the_original(source: str | Path, frozen) -> None:
    model, original, frozen_joints = _load(source)
    assert frozen_joints == frozen
    assert original.nv == model.nv + (1 if frozen else 0)  # the frozen leader moves there
    assert pin.computeTotalMass(model) == pytest.approx(pin.computeTotalMass(original), rel=1e-12)
    rows = [original.idx_vs[original.getJointId(model.names[j])] for j in range(1, model.njoints)]
    links = [f.name for f in original.frames if f.type == pin.FrameType.BODY]
    assert all(model.existFrame(name, pin.FrameType.BODY) for name in links)
    data, data_original = model.createData(), original.createData()
    pin.seed(7)
    for _ in range(SAMPLES):
        q = pin.randomConfiguration(model)
        q_original = _original_configuration(original, model, q)
        mass_matrix = pin.crba(model, data, q)
        mass_matrix_original = pin.crba(original, data_original, q_original)
        np.testing.assert_allclose(
            mass_matrix, mass_matrix_original[np.ix_(rows, rows)], rtol=0, atol=1e-12
        )
        for j in range(model.njoints):  # after crba, oYcrb[j]: subtree of j, world frame
            k = original.getJointId(model.names[j]) if j else 0
            np.testing.assert_allclose(
                data.oYcrb[j].matrix(), data_original.oYcrb[k].matrix(), rtol=0, atol=1e-12
            )
        pin.framesForwardKinematics(model, data, q)
        pin.framesForwardKinematics(original, data_original, q_original)
        for name in links:
            placement = data.oMf[model.getFrameId(name, pin.FrameType.BODY)]
            reference = data_original.oMf[original.getFrameId(name, pin.FrameType.BODY)]
            np.testing.assert_allclose(
                placement.homogeneous, reference.homogeneous, rtol=0, atol=1e-12
            )


def test_frozen_fingers_are_lumped_into_the_link_that_carries_them() -> None:
    # The body of the elbow is link2 plus both fingers: its spatial inertia in the elbow frame is
    # link2's inertial plus the fingers' inertials moved by their (fixed) joint origins.
    model, original, _ = _load(CORPUS / "mimic_gripper.urdf")
    elbow = model.inertias[model.getJointId("elbow")]
    lumped = original.inertias[original.getJointId("elbow")]
    for finger in ("finger_left_joint", "finger_right_joint"):
        k = original.getJointId(finger)
        lumped = lumped + original.jointPlacements[k].act(original.inertias[k])
    assert elbow.mass == pytest.approx(1.5 + 2 * 0.05, rel=1e-12)
    np.testing.assert_allclose(elbow.matrix(), lumped.matrix(), rtol=0, atol=1e-12)


def test_mimic_offset_is_refused_rather_than_frozen_at_zero(tmp_path: Path) -> None:
    # At leader q = 0 a follower with offset 0.01 sits at q = 0.01, not at the frozen q = 0.
    text = (CORPUS / "mimic_gripper.urdf").read_text()
    path = tmp_path / "offset.urdf"
    path.write_text(text.replace('<mimic joint="finger_left_joint"/>',
                                 '<mimic joint="finger_left_joint" offset="0.01"/>'))
    original = pin.buildModelFromXML(path.read_text(), mimic=True)
    data = original.createData()
    pin.framesForwardKinematics(original, data, pin.neutral(original))
    right = data.oMf[original.getFrameId("finger_right", pin.FrameType.BODY)].translation
    assert right[1] == pytest.approx(-0.01)  # axis 0 -1 0, q = offset
    with pytest.raises(UnsupportedRobotError, match="offset='0.01'") as info:
        read_urdf(path)
    assert "finger_right_joint" in str(info.value) and path.name in str(info.value)


POINT_MASSES = """<?xml version="1.0"?>
<robot name="points">
  <link name="base_link"/>
  <joint name="shoulder" type="revolute">
    <parent link="base_link"/><child link="arm"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <link name="arm">
    <inertial><origin xyz="0 0 0.1"/><mass value="1"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
  </link>
{fixed}
</robot>
"""
FIXED_POINT = """  <joint name="{name}_joint" type="fixed">
    <parent link="arm"/><child link="{name}"/><origin xyz="{xyz}" rpy="0.3 -0.2 0.9"/>
  </joint>
  <link name="{name}">
    <inertial><origin xyz="0.01 0 0"/><mass value="0.5"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
  </link>
"""


def test_inertia_is_checked_on_the_lumped_body(tmp_path: Path) -> None:
    # A point mass alone has no rotational inertia; three non-collinear point masses rigidly
    # joined do. The check must judge the lumped body the dynamics use, not each link.
    alone = tmp_path / "alone.urdf"
    alone.write_text(POINT_MASSES.format(fixed=""))
    with pytest.raises(RobotDescriptionError, match="not positive definite"):
        read_urdf(alone)
    fixed = "".join(FIXED_POINT.format(name=n, xyz=xyz)
                    for n, xyz in (("a", "0.2 0 0"), ("b", "0 0.3 0.1")))
    lumped = tmp_path / "lumped.urdf"
    lumped.write_text(POINT_MASSES.format(fixed=fixed))
    model = pin.buildModelFromXML(read_urdf(lumped).xml)
    body = model.inertias[model.getJointId("shoulder")]
    # Closed form: Σ m_i (|r_i|² 1 − r_i r_iᵀ), r_i about the centre of mass, in the arm frame;
    # each fixed point sits at its joint origin plus R(rpy)·(0.01, 0, 0).
    rotation = pin.rpy.rpyToMatrix(0.3, -0.2, 0.9)
    points = [np.array([0, 0, 0.1])]
    offset = rotation @ np.array([0.01, 0, 0])
    points += [np.array(p) + offset for p in ([0.2, 0, 0], [0, 0.3, 0.1])]
    masses = np.array([1.0, 0.5, 0.5])
    com = masses @ np.array(points) / masses.sum()
    expected = sum(m * ((r - com) @ (r - com) * np.eye(3) - np.outer(r - com, r - com))
                   for m, r in zip(masses, points, strict=True))
    assert body.mass == pytest.approx(2.0)
    np.testing.assert_allclose(body.lever, com, rtol=0, atol=1e-12)
    np.testing.assert_allclose(body.inertia, expected, rtol=0, atol=1e-12)
    assert np.linalg.eigvalsh(expected)[0] > 1e-4


@pytest.mark.parametrize("name", ["valid_mesh_relative.urdf", "mimic_gripper.urdf"])
def test_yourdfpy_reads_the_cleaned_text_on_request(name):
    """The second opinion (yourdfpy on the cleaned XML) accepts the toolkit's output and leaves
    it as the first reading made it."""
    path = CORPUS / name
    plain = read_urdf(path)
    checked = read_urdf(path, second_opinion=True)
    assert checked.xml == plain.xml and checked.frozen_joints == plain.frozen_joints
