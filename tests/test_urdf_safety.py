"""Broken and hostile URDFs: each either loads correctly or fails with a message naming the fault.

The small cases live in ``tests/urdf_corpus/`` (table in its README.md); huge, deep and
symlinked cases are generated here in ``tmp_path``.
"""

from __future__ import annotations

import importlib.metadata
import time
import warnings
from pathlib import Path

import pinocchio as pin
import pytest
from lxml import etree

from lcp_control import RobotDescriptionError, UnsupportedRobotError, load_robot
from lcp_control.model.urdf import MAX_CHAIN_DEPTH, MAX_LINKS, MAX_URDF_BYTES, read_urdf, xml_parser

CORPUS = Path(__file__).parent / "urdf_corpus"

# file -> (exception type, fragments that must all appear in the message)
REFUSED = {
    "empty.urdf": (RobotDescriptionError, ["empty"]),
    "not_xml.urdf": (RobotDescriptionError, ["not well-formed XML", "line 1"]),
    "truncated.urdf": (RobotDescriptionError, ["not well-formed XML", "line 10"]),
    "no_robot_root.urdf": (RobotDescriptionError, ["<sdf>", "expected <robot>"]),
    "no_links.urdf": (RobotDescriptionError, ["no <link>"]),
    "no_joints.urdf": (RobotDescriptionError, ["exactly one root link", "'floating_piece'"]),
    "missing_link.urdf": (
        RobotDescriptionError,
        ["<joint name='elbow'> <child>", "'link_that_is_not_there' does not exist",
         "Available link names: ['base_link', 'link1', 'link2']"],
    ),
    "two_parents.urdf": (
        RobotDescriptionError, ["<joint name='second_parent'>", "'link2' already has a parent"]
    ),
    "duplicate_link.urdf": (RobotDescriptionError, ["duplicate link name 'link1'", "line 11"]),
    "duplicate_joint.urdf": (RobotDescriptionError, ["duplicate joint name 'shoulder'"]),
    "negative_mass.urdf": (
        RobotDescriptionError, ["<link name='link2'> <inertial> <mass>", "value='-1.5'", ">= 0"]
    ),
    "zero_mass.urdf": (RobotDescriptionError, ["link 'link2'", "'elbow'", "mass > 0"]),
    "nan_mass.urdf": (RobotDescriptionError, ["<mass>", "value='nan'", "finite"]),
    "non_pd_inertia.urdf": (
        RobotDescriptionError, ["<link name='link2'> <inertial> <inertia>", "positive definite"]
    ),
    "triangle_inequality.urdf": (RobotDescriptionError, ["'link2'", "triangle inequality"]),
    "nan_origin.urdf": (
        RobotDescriptionError, ["<joint name='elbow'> <origin>", "xyz='0 nan 0.2'"]
    ),
    "inf_origin.urdf": (RobotDescriptionError, ["<joint name='elbow'> <origin>", "rpy='0 inf 0'"]),
    "absurd_origin.urdf": (RobotDescriptionError, ["<origin>", "xyz='1e300 0 0.2'", "±1000"]),
    "nan_axis.urdf": (RobotDescriptionError, ["<joint name='elbow'> <axis>", "xyz='0 0 NaN'"]),
    "short_axis.urdf": (RobotDescriptionError, ["<axis>", "xyz='0 1'", "3 finite numbers"]),
    "zero_axis.urdf": (RobotDescriptionError, ["<joint name='elbow'> <axis>", "zero axis"]),
    "nan_limit.urdf": (RobotDescriptionError, ["<joint name='elbow'> <limit>", "lower='nan'"]),
    "absurd_limit.urdf": (RobotDescriptionError, ["<limit>", "lower='-1e16'", "±1000"]),
    "inverted_limit.urdf": (RobotDescriptionError, ["<limit>", "lower <= upper"]),
    "missing_limit.urdf": (RobotDescriptionError, ["<joint name='elbow'>", "missing <limit>"]),
    "limit_without_bounds.urdf": (
        RobotDescriptionError, ["<limit>", "missing attribute 'lower'", "continuous"]
    ),
    "xxe_passwd.urdf": (RobotDescriptionError, ["DOCTYPE", "refused"]),
    "billion_laughs.urdf": (RobotDescriptionError, ["DOCTYPE", "refused"]),
    "mesh_escape.urdf": (
        RobotDescriptionError, ["<mesh>", "'../../outside/secret.stl'", "outside the URDF's folder"]
    ),
    "mesh_absolute_outside.urdf": (
        RobotDescriptionError, ["<link name='link2'> <visual> <geometry> <mesh>", "'/etc/passwd'"]
    ),
    "mesh_package_escape.urdf": (RobotDescriptionError, ["<mesh>", "escapes"]),
    "mesh_missing.urdf": (RobotDescriptionError, ["'meshes/missing.stl'", "not found"]),
    "mesh_unknown_package.urdf": (
        RobotDescriptionError, ["unknown package 'no_such_package'", "package dir"]
    ),
    "xacro.urdf": (RobotDescriptionError, ["xacro file", "expand it first"]),
    "xacro_expression.urdf": (RobotDescriptionError, ["${arm_length}", "run xacro"]),
    "unknown_joint_type.urdf": (RobotDescriptionError, ["type='spherical'", "'revolute'"]),
    "floating_joint.urdf": (
        UnsupportedRobotError, ["'floating'", "floating bases are out of scope"]
    ),
    "planar_joint.urdf": (UnsupportedRobotError, ["'planar'", "out of scope"]),
    "mimic_arm.urdf": (UnsupportedRobotError, ["mimic joints are not supported"]),
    "long_names.urdf": (RobotDescriptionError, ["...'", "does not exist"]),
}


def example_robot_data() -> Path:
    """``<prefix>/share`` of the installed example-robot-data (the package dir of its URDFs)."""
    dist = importlib.metadata.distribution("example-robot-data")
    return Path(dist.locate_file("cmeel.prefix/share"))


def chain(n: int) -> str:
    """A serial chain of ``n`` revolute joints."""
    inertial = (
        '<inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" '
        'izz="0.01"/></inertial>'
    )
    parts = ['<robot name="deep">', '<link name="l0"/>']
    for i in range(1, n + 1):
        parts.append(f'<link name="l{i}">{inertial}</link>')
        parts.append(
            f'<joint name="j{i}" type="revolute"><parent link="l{i - 1}"/><child link="l{i}"/>'
            '<origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>'
            '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
        )
    parts.append("</robot>")
    return "\n".join(parts)


def test_corpus_table_covers_every_file() -> None:
    files = {p.name for p in CORPUS.glob("*.urdf")}
    loads = {"valid_arm.urdf", "valid_nonunit_axis.urdf", "valid_mesh_relative.urdf",
             "valid_mesh_package.urdf", "mimic_gripper.urdf"}
    assert files == set(REFUSED) | loads


@pytest.mark.parametrize("name", sorted(REFUSED))
def test_corpus_file_is_refused_with_a_message_naming_the_fault(name: str) -> None:
    kind, fragments = REFUSED[name]
    path = CORPUS / name
    with pytest.raises(kind) as info:
        load_robot(path)
    message = str(info.value)
    assert name in message
    for fragment in fragments:
        assert fragment in message
    assert len(message) < 1000
    assert "Traceback" not in message


def test_valid_arm_loads() -> None:
    robot = load_robot(CORPUS / "valid_arm.urdf")
    assert robot.nq == 2
    assert robot.model.inertias[2].mass == pytest.approx(1.5)
    assert robot.description.name == "arm2"
    assert robot.description.root_link == "base_link"


def test_non_unit_axis_is_normalised() -> None:
    robot = load_robot(CORPUS / "valid_nonunit_axis.urdf")
    assert 'xyz="0.0 0.0 1.0"' in robot.description.xml
    assert robot.nq == 2


@pytest.mark.parametrize("name", ["valid_mesh_relative.urdf", "valid_mesh_package.urdf"])
def test_mesh_filenames_are_rewritten_to_resolved_files(name: str) -> None:
    robot = load_robot(CORPUS / name)
    cube = (CORPUS / "meshes" / "cube.stl").resolve()
    assert robot.description.mesh_files == (cube,)
    assert f'filename="{cube}"' in robot.description.xml
    assert "package://" not in robot.description.xml


def test_gripper_mimic_group_is_frozen_with_a_warning() -> None:
    with pytest.warns(UserWarning, match="frozen"):
        robot = load_robot(CORPUS / "mimic_gripper.urdf")
    assert robot.nq == 2
    assert robot.description.frozen_joints == ("finger_left_joint", "finger_right_joint")
    with pytest.raises(UnsupportedRobotError, match="mimic joints are not supported"):
        read_urdf(CORPUS / "mimic_gripper.urdf", mimic="refuse")


def test_xxe_never_leaks_passwd() -> None:
    with pytest.raises(RobotDescriptionError) as info:
        load_robot(CORPUS / "xxe_passwd.urdf")
    passwd = Path("/etc/passwd")
    lines = [ln for ln in passwd.read_text().splitlines() if ln] if passwd.exists() else []
    assert not any(line in str(info.value) for line in lines)
    assert "root:" not in str(info.value)


def test_billion_laughs_finishes_quickly() -> None:
    start = time.perf_counter()
    with pytest.raises(RobotDescriptionError):
        load_robot(CORPUS / "billion_laughs.urdf")
    assert time.perf_counter() - start < 1.0


def test_doctype_hidden_after_a_bom_or_in_utf16_is_refused(tmp_path: Path) -> None:
    text = (CORPUS / "xxe_passwd.urdf").read_text()
    bom = tmp_path / "bom.urdf"
    bom.write_bytes(b"\xef\xbb\xbf" + text.encode())
    with pytest.raises(RobotDescriptionError, match="DOCTYPE"):
        load_robot(bom)
    utf16 = tmp_path / "utf16.urdf"
    utf16.write_bytes(text.replace("1.0\"?>", "1.0\" encoding=\"UTF-16\"?>").encode("utf-16"))
    with pytest.raises(RobotDescriptionError, match="UTF-8"):
        load_robot(utf16)


def test_missing_file_and_directory(tmp_path: Path) -> None:
    with pytest.raises(RobotDescriptionError, match="no such URDF file"):
        load_robot(tmp_path / "nothing.urdf")
    with pytest.raises(RobotDescriptionError, match="no such URDF file"):
        load_robot(tmp_path)


def test_huge_file_is_refused_before_parsing(tmp_path: Path) -> None:
    path = tmp_path / "huge.urdf"
    valid = (CORPUS / "valid_arm.urdf").read_text()
    path.write_text(valid.replace("</robot>", " " * (MAX_URDF_BYTES + 10) + "</robot>"))
    with pytest.raises(RobotDescriptionError, match=f"larger than {MAX_URDF_BYTES} bytes"):
        load_robot(path)


def test_too_many_elements_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "wide.urdf"
    path.write_text('<robot name="w"><link name="l"/>' + "<x/>" * 60_000 + "</robot>")
    with pytest.raises(RobotDescriptionError, match="XML elements"):
        load_robot(path)


def test_deep_xml_nesting_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "nested.urdf"
    path.write_text('<robot name="n"><link name="l"/>' + "<g>" * 200 + "</g>" * 200 + "</robot>")
    with pytest.raises(RobotDescriptionError, match="nested more than"):
        load_robot(path)


def test_deep_chain_is_refused_before_pinocchio_sees_it(tmp_path: Path) -> None:
    # Pinocchio 4.1 segfaults on a chain about 3,770 deep (8 MiB stack), ~450 deep (1 MiB).
    path = tmp_path / "deep.urdf"
    path.write_text(chain(5000))
    with pytest.raises(RobotDescriptionError, match="more than 50000 XML elements"):
        load_robot(path)
    path.write_text(chain(1500))
    with pytest.raises(RobotDescriptionError, match=f"1501 links, more than the {MAX_LINKS}"):
        load_robot(path)
    path.write_text(chain(MAX_CHAIN_DEPTH + 1))
    with pytest.raises(RobotDescriptionError, match=f"more than {MAX_CHAIN_DEPTH} joints deep"):
        load_robot(path)


def test_chain_at_the_depth_bound_loads(tmp_path: Path) -> None:
    path = tmp_path / "deep_ok.urdf"
    path.write_text(chain(MAX_CHAIN_DEPTH))
    assert load_robot(path).nq == MAX_CHAIN_DEPTH


def test_symlink_escaping_the_urdf_folder_is_refused(tmp_path: Path) -> None:
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "secret.stl").write_text("solid x\nendsolid x\n")
    robot_dir = tmp_path / "robot"
    (robot_dir / "meshes").mkdir(parents=True)
    (robot_dir / "meshes" / "link.stl").symlink_to(outside / "secret.stl")
    text = (CORPUS / "valid_mesh_relative.urdf").read_text().replace("cube.stl", "link.stl")
    path = robot_dir / "robot.urdf"
    path.write_text(text)
    with pytest.raises(RobotDescriptionError, match="outside the URDF's folder"):
        load_robot(path)


def test_mesh_in_a_declared_package_dir_resolves(tmp_path: Path) -> None:
    share = tmp_path / "share"
    (share / "my_pkg" / "meshes").mkdir(parents=True)
    (share / "my_pkg" / "meshes" / "m.stl").write_text("solid x\nendsolid x\n")
    robot_dir = tmp_path / "elsewhere"
    robot_dir.mkdir()
    path = robot_dir / "robot.urdf"
    text = (CORPUS / "valid_mesh_relative.urdf").read_text()
    path.write_text(text.replace("meshes/cube.stl", "package://my_pkg/meshes/m.stl"))
    with pytest.raises(RobotDescriptionError, match="unknown package 'my_pkg'"):
        load_robot(path)
    robot = load_robot(path, package_dirs=(share,))
    assert robot.description.mesh_files == ((share / "my_pkg" / "meshes" / "m.stl").resolve(),)
    abs_text = text.replace("meshes/cube.stl", f"file://{share}/my_pkg/meshes/m.stl")
    path.write_text(abs_text)
    assert load_robot(path, package_dirs=(share,)).description.mesh_files
    with pytest.raises(RobotDescriptionError, match="outside the URDF's folder"):
        load_robot(path)


def test_shipped_scara_loads() -> None:
    robot = load_robot("scara")
    assert robot.nq == 3
    assert robot.model.inertias[3].mass == pytest.approx(1.2429397)


@pytest.mark.parametrize(
    ("relative", "nq"),
    [
        ("ur_description/urdf/ur5_robot.urdf", 6),
        ("panda_description/urdf/panda.urdf", 7),
        ("z1_description/urdf/z1.urdf", 7),
        ("xarm_description/urdf/xarm7.urdf", 7),
        ("kinova_description/robots/kinova.urdf", 9),
        ("so_arm_description/urdf/so101.urdf", 6),
    ],
)
def test_example_robot_data_arms_load(relative: str, nq: int) -> None:
    share = example_robot_data()
    path = share / "example-robot-data" / "robots" / relative
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        robot = load_robot(path, package_dirs=(share,))
    assert robot.nq == nq
    assert robot.description.mesh_files
    assert all(f.is_file() for f in robot.description.mesh_files)
    assert "package://" not in robot.description.xml
    geometry = pin.buildGeomFromUrdfString(
        robot.model, robot.description.xml, pin.GeometryType.VISUAL
    )
    assert geometry.ngeoms > 0


def test_example_robot_data_resolves_without_package_dir() -> None:
    # The URDF's ancestor folder named after the package resolves package://example-robot-data.
    share = example_robot_data()
    path = share / "example-robot-data" / "robots" / "ur_description" / "urdf" / "ur5_robot.urdf"
    assert load_robot(path).nq == 6


def test_hardened_parser_refuses_entities_and_keeps_libxml2_limits() -> None:
    # The one parser configuration, also used for the viewer's Collada files (read_urdf refuses
    # a DOCTYPE before parsing; the parser alone refuses these too).
    for name in ("billion_laughs.urdf", "xxe_passwd.urdf"):
        with pytest.raises(etree.XMLSyntaxError, match="entit"):
            etree.fromstring((CORPUS / name).read_bytes(), xml_parser())
    # huge_tree stays off: a text node over 10 MB and nesting over 256 are refused (libxml2
    # ≥ 2.12, lxml ≥ 5, says "huge text node" or "Text node too long"; 2.9 and 2.10 accept it).
    with pytest.raises(etree.XMLSyntaxError, match="[Hh]uge text node|Text node too long"):
        etree.fromstring(b"<a>" + b"1 " * 6_000_000 + b"</a>", xml_parser())
    with pytest.raises(etree.XMLSyntaxError, match="[Dd]epth|nest"):
        etree.fromstring(b"<a>" + b"<b>" * 300 + b"</b>" * 300 + b"</a>", xml_parser())
