"""Reading URDF files safely: parse once, check the tree, hand a clean description on.

This module is the only place that reads URDF text. It returns a :class:`UrdfDescription` whose
``xml`` is what Pinocchio, yourdfpy and the viewer are given. For every input :func:`read_urdf`
either returns a description of a robot the toolkit can model, or raises
:class:`~lcp_control.exceptions.RobotDescriptionError` (or its subclass
:class:`~lcp_control.exceptions.UnsupportedRobotError`) whose message names the file, the line,
the element and attribute at fault and what was expected.

Why the checks exist (measured with pin 4.1, yourdfpy 0.0.60, lxml 6.2):

* Pinocchio's URDF parser recurses once per link of a chain and crashes the interpreter
  (SIGSEGV) on a chain about 3,770 links deep with an 8 MiB stack, and about 450 deep with a 1 MiB
  stack. Chains deeper than :data:`MAX_CHAIN_DEPTH` are refused.
* A NaN or unparsable mass makes urdfdom drop the whole ``<inertial>`` (mass 0, inertia 0) with a
  line on stderr only; negative masses, non positive-definite inertias, ``lower > upper`` limits,
  a zero joint axis (q ↦ cos(q)·I "rotations") and absurd offsets are accepted silently.
* yourdfpy parses with lxml's defaults and, on a syntax error, re-parses with ``recover=True``.

Choices documented here:

* Non-unit joint axes are normalised in the cleaned XML (urdfdom normalises them too; the
  cleaned XML makes yourdfpy and the viewer agree). A zero axis is refused.
* Mimic joints: a *mimic group* (a joint and the joints that mimic it) whose joints carry no
  moving joint beneath them, e.g. the two fingers of a gripper, is frozen at q = 0 (turned into
  fixed joints, listed in :attr:`UrdfDescription.frozen_joints`, with a warning). Pinocchio would
  otherwise treat every follower as an independent joint. Any other mimic joint, or
  ``mimic="refuse"``, raises :class:`UnsupportedRobotError`.
* Mesh files are resolved once; the cleaned XML carries absolute paths, so nothing downstream
  resolves a ``package://`` URI itself.
"""

from __future__ import annotations

import math
import os
import re
import warnings
from collections import deque
from dataclasses import dataclass
from pathlib import Path
from urllib.parse import unquote, urlparse

import numpy as np
from lxml import etree

from .exceptions import RobotDescriptionError, UnsupportedRobotError

#: Largest URDF file read, in bytes (the largest example-robot-data URDF is ~210 kB).
MAX_URDF_BYTES = 4 * 1024 * 1024
#: Most XML elements in one file (example-robot-data: at most ~4,100).
MAX_ELEMENTS = 50_000
#: Deepest XML element nesting (URDF needs 5 or 6 levels).
MAX_XML_DEPTH = 32
#: Most links in one robot (example-robot-data: at most 130).
MAX_LINKS = 1000
#: Most joints between the root link and any link. Pinocchio crashes near 3,770 with an 8 MiB
#: stack and near 450 with 1 MiB; 128 keeps a margin for 512 KiB thread stacks (macOS threads).
#: Example-robot-data robots are at most 21 deep.
MAX_CHAIN_DEPTH = 128
#: Largest |coordinate| of an origin, and largest geometry size, in metres.
MAX_LENGTH = 1e3
#: Largest |angle| of an origin's rpy, in radians.
MAX_ANGLE = 1e3
#: Largest |lower|, |upper| of a joint limit (rad or m).
MAX_POSITION_LIMIT = 1e3
#: Largest effort (N·m or N), velocity (rad/s or m/s), damping and friction.
MAX_RATE = 1e9
#: Largest link mass [kg] and inertia component [kg·m²].
MAX_MASS = 1e6
MAX_INERTIA = 1e6
#: Relative tolerance on the triangle inequality of principal moments (rounding in URDFs).
INERTIA_RTOL = 1e-3
#: Longest name or value quoted in a message.
MAX_QUOTE = 80

JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed")
UNSUPPORTED_JOINT_TYPES = ("floating", "planar")
SHAPES = ("box", "cylinder", "sphere", "mesh")
XACRO_NAMESPACE = "http://www.ros.org/wiki/xacro"

_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")


@dataclass(frozen=True)
class UrdfDescription:
    """A URDF that passed the toolkit's checks.

    Attributes:
        path: Resolved path of the URDF file.
        xml: Cleaned XML text (no DTD, no entities, no comments, mesh filenames replaced by
            absolute paths, axes normalised, mimic groups frozen) handed to the parsers.
        name: Robot name from ``<robot name=...>``.
        package_dirs: Folders that resolve ``package://`` URIs, in search order (the URDF's own
            folder first).
        mesh_files: Resolved mesh and texture files, each once, in document order.
        frozen_joints: Names of mimic-group joints turned into fixed joints at q = 0.
        root_link: Name of the root link.
    """

    path: Path
    xml: str
    name: str
    package_dirs: tuple[Path, ...]
    mesh_files: tuple[Path, ...] = ()
    frozen_joints: tuple[str, ...] = ()
    root_link: str = ""


def read_urdf(
    path: str | Path,
    package_dirs: tuple[Path, ...] = (),
    *,
    mimic: str = "freeze",
) -> UrdfDescription:
    """Read and check the URDF file at ``path``.

    Checked, in this order:

    * the file: a regular file of at most :data:`MAX_URDF_BYTES`, UTF-8, without DOCTYPE or
      entity declarations (XXE, "billion laughs"), well-formed XML (lxml without entity
      resolution, DTD loading, network or recovery), at most :data:`MAX_ELEMENTS` elements nested
      at most :data:`MAX_XML_DEPTH` deep, no unexpanded xacro;
    * the tree: root ``<robot name>``; 1 to :data:`MAX_LINKS` links with unique names; joints
      with unique names, a supported ``type``, exactly one ``<parent link>`` and ``<child link>``
      naming existing links; no link with two parents; exactly one root link, every link
      reachable from it, at most :data:`MAX_CHAIN_DEPTH` joints deep;
    * numbers: finite, with the right count and within the documented bounds, for origins,
      axes, limits (revolute and prismatic joints need ``lower <= upper``, ``effort`` and
      ``velocity``), dynamics, masses, inertias, geometry sizes and colours; non-zero axes;
    * physics: masses >= 0; each body moved by a joint (its child link and the links fixed to
      it) has mass > 0; a moving link with mass > 0 has a positive-definite inertia whose
      principal moments satisfy the triangle inequality;
    * files: every ``<mesh filename>`` and ``<texture filename>`` resolves to an existing file
      under the URDF's folder, under a package dir, or under the URDF's ancestor folder named
      after the ``package://`` package; no ``..`` or symlink escapes;
    * a second opinion: yourdfpy parses the cleaned XML.

    Args:
        path: URDF file.
        package_dirs: Folders that resolve ``package://pkg/rest`` as ``D/pkg/rest``.
        mimic: ``"freeze"`` (default) freezes gripper-like mimic groups at q = 0 (see the
            module docstring); ``"refuse"`` raises :class:`UnsupportedRobotError` on any mimic.

    Raises:
        RobotDescriptionError: The file is missing, malformed, unsafe or describes an invalid
            robot.
        UnsupportedRobotError: A valid description the toolkit does not model (floating or
            planar joints, mimic joints that cannot be frozen).
    """
    if mimic not in ("freeze", "refuse"):
        raise ValueError(f"mimic must be 'freeze' or 'refuse', got {mimic!r}")
    path = Path(path)
    data = _read_bytes(path)
    root = _parse(path, data)
    checker = _Checker(path.resolve(), root, tuple(Path(p) for p in package_dirs), mimic)
    return checker.run()


# --- messages -------------------------------------------------------------------------------


def _quote(text: object) -> str:
    """``repr`` of untrusted text, cut to :data:`MAX_QUOTE` characters."""
    text = str(text)
    if len(text) > MAX_QUOTE:
        text = text[: MAX_QUOTE - 3] + "..."
    return repr(text)


def _describe(el: etree._Element) -> str:
    """``line 12: <joint name='elbow'> <limit>`` for an element, naming its link or joint."""
    if el.tag == "robot":
        return f"line {el.sourceline}: <robot>"
    parts = []
    node: etree._Element | None = el
    while node is not None and node.tag != "robot":
        if node.tag in ("link", "joint", "material") and node.get("name") is not None:
            parts.append(f"<{node.tag} name={_quote(node.get('name'))}>")
            break
        parts.append(f"<{node.tag}>")
        node = node.getparent()
    return f"line {el.sourceline}: " + " ".join(reversed(parts))


# --- reading and parsing --------------------------------------------------------------------


def _read_bytes(path: Path) -> bytes:
    try:
        if not path.is_file():
            raise RobotDescriptionError(f"{path}: no such URDF file (or not a regular file)")
        with path.open("rb") as handle:
            data = handle.read(MAX_URDF_BYTES + 1)
    except OSError as exc:
        raise RobotDescriptionError(f"{path}: cannot read the URDF file ({exc.strerror})") from None
    if len(data) > MAX_URDF_BYTES:
        raise RobotDescriptionError(
            f"{path}: file is larger than {MAX_URDF_BYTES} bytes; a URDF this large is refused"
        )
    if not data.strip():
        raise RobotDescriptionError(f"{path}: file is empty, expected a <robot> XML document")
    return data


def _parse(path: Path, data: bytes) -> etree._Element:
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise RobotDescriptionError(
            f"{path}: not UTF-8 text (invalid byte at offset {exc.start}); URDF files must be UTF-8"
        ) from None
    for marker in ("<!DOCTYPE", "<!ENTITY"):
        if marker in text:
            raise RobotDescriptionError(
                f"{path}: contains a {marker} declaration; DTDs and entities are refused "
                "(they can read local files or expand exponentially)"
            )
    parser = etree.XMLParser(
        resolve_entities=False, no_network=True, load_dtd=False, dtd_validation=False,
        huge_tree=False, remove_comments=True, remove_pis=True, recover=False,
    )
    try:
        root = etree.fromstring(data, parser)
    except etree.XMLSyntaxError as exc:
        if "xacro" in text:
            raise _xacro_error(path) from None
        raise RobotDescriptionError(
            f"{path}: not well-formed XML (line {exc.lineno}: {_quote(exc.msg)})"
        ) from None
    if root is None:
        raise RobotDescriptionError(f"{path}: no XML element found, expected <robot>")
    docinfo = root.getroottree().docinfo
    if docinfo.doctype or docinfo.internalDTD is not None or docinfo.externalDTD is not None:
        raise RobotDescriptionError(f"{path}: contains a DOCTYPE; DTDs and entities are refused")
    count = 0
    stack = [(root, 1)]
    while stack:
        el, depth = stack.pop()
        count += 1
        if count > MAX_ELEMENTS:
            raise RobotDescriptionError(
                f"{path}: more than {MAX_ELEMENTS} XML elements; a URDF this large is refused"
            )
        if depth > MAX_XML_DEPTH:
            raise RobotDescriptionError(
                f"{path}: line {el.sourceline}: XML elements nested more than {MAX_XML_DEPTH} deep"
            )
        if isinstance(el, etree._Entity):
            raise RobotDescriptionError(
                f"{path}: line {el.sourceline}: entity reference {_quote(el.text)}; "
                "entities are refused"
            )
        stack.extend((child, depth + 1) for child in el)
    return root


def _xacro_error(path: Path) -> RobotDescriptionError:
    return RobotDescriptionError(
        f"{path}: this is a xacro file, not a URDF; expand it first with xacro, e.g. "
        "`xacro robot.urdf.xacro > robot.urdf`, and load the result"
    )


def _is_xacro_tag(tag: object) -> bool:
    return isinstance(tag, str) and tag.startswith("{") and "xacro" in tag[1 : tag.find("}")]


# --- checking -------------------------------------------------------------------------------


class _Checker:
    """One pass over a parsed URDF; raises on the first problem, with the file in the message."""

    def __init__(
        self, path: Path, root: etree._Element, package_dirs: tuple[Path, ...], mimic: str
    ) -> None:
        self.path = path
        self.root = root
        self.folder = path.parent
        self.package_dirs = package_dirs
        self.mimic = mimic

    # helpers
    def error(self, el: etree._Element | None, message: str) -> RobotDescriptionError:
        where = f"{_describe(el)}: " if el is not None else ""
        return RobotDescriptionError(f"{self.path}: {where}{message}")

    def unsupported(self, el: etree._Element, message: str) -> UnsupportedRobotError:
        return UnsupportedRobotError(f"{self.path}: {_describe(el)}: {message}")

    def one(self, parent: etree._Element, tag: str, required: bool = True) -> etree._Element | None:
        found = parent.findall(tag)
        if len(found) > 1:
            raise self.error(found[1], f"more than one <{tag}>, expected exactly one")
        if not found:
            if required:
                raise self.error(parent, f"missing <{tag}> element")
            return None
        return found[0]

    def numbers(
        self,
        el: etree._Element,
        attr: str,
        count: int,
        bound: float,
        default: str | None = None,
        minimum: float | None = None,
        positive: bool = False,
    ) -> list[float]:
        raw = el.get(attr, default)
        what = f"{count} finite numbers" if count > 1 else "a finite number"
        if raw is None:
            raise self.error(el, f"missing attribute {attr!r}, expected {what}")
        tokens = raw.split()
        if len(tokens) != count or not all(_NUMBER.fullmatch(t) for t in tokens):
            raise self.error(el, f"attribute {attr}={_quote(raw)}: expected {what}")
        values = [float(t) for t in tokens]
        for v in values:
            if not math.isfinite(v) or abs(v) > bound:
                raise self.error(
                    el, f"attribute {attr}={_quote(raw)}: expected values within ±{bound:g}"
                )
            if minimum is not None and v < minimum:
                raise self.error(
                    el, f"attribute {attr}={_quote(raw)}: expected values >= {minimum:g}"
                )
            if positive and v <= 0:
                raise self.error(el, f"attribute {attr}={_quote(raw)}: expected values > 0")
        return values

    def number(self, el: etree._Element, attr: str, bound: float, **kwargs) -> float:
        return self.numbers(el, attr, 1, bound, **kwargs)[0]

    def origin(self, parent: etree._Element) -> None:
        origin = self.one(parent, "origin", required=False)
        if origin is not None:
            self.numbers(origin, "xyz", 3, MAX_LENGTH, default="0 0 0")
            self.numbers(origin, "rpy", 3, MAX_ANGLE, default="0 0 0")

    # the pass
    def run(self) -> UrdfDescription:
        root = self.root
        if root.tag != "robot":
            if _is_xacro_tag(root.tag):
                raise _xacro_error(self.path)
            raise self.error(None, f"root element is <{_quote(root.tag)[1:-1]}>, expected <robot>")
        self.check_xacro()
        name = root.get("name")
        if not name:
            raise self.error(root, "<robot> has no 'name' attribute")
        links = self.check_links()
        joints = self.check_joints(links)
        root_link, parent_joint = self.check_tree(links, joints)
        frozen = self.check_mimic(joints, parent_joint)
        self.check_masses(links, joints, parent_joint)
        self.check_materials()
        meshes = self.resolve_files(root_link)
        xml = etree.tostring(root, encoding="unicode")
        self.second_opinion(root)
        if frozen:
            warnings.warn(
                f"{self.path}: mimic joints {sorted(frozen)} frozen at q = 0 (fixed joints)",
                stacklevel=3,
            )
        dirs = (self.folder, *(p.resolve() for p in self.package_dirs))
        return UrdfDescription(
            self.path, xml, name, tuple(dirs), tuple(meshes), tuple(frozen), root_link
        )

    def check_xacro(self) -> None:
        for el in self.root.iter():
            if _is_xacro_tag(el.tag):
                raise _xacro_error(self.path)
            for key, value in el.attrib.items():
                if "$(" in value or "${" in value or _is_xacro_tag(key):
                    raise RobotDescriptionError(
                        f"{self.path}: {_describe(el)}: attribute {key}={_quote(value)} holds an "
                        "unexpanded xacro expression; run xacro on the file first"
                    )

    def check_links(self) -> dict[str, etree._Element]:
        elements = self.root.findall("link")
        if not elements:
            raise self.error(self.root, "no <link> element; a robot needs at least one link")
        if len(elements) > MAX_LINKS:
            raise self.error(
                self.root, f"{len(elements)} links, more than the {MAX_LINKS} this toolkit accepts"
            )
        links: dict[str, etree._Element] = {}
        for link in elements:
            self.register(link, links)
            inertial = self.one(link, "inertial", required=False)
            if inertial is not None:
                self.origin(inertial)
                mass = self.one(inertial, "mass")
                self.number(mass, "value", MAX_MASS, minimum=0.0)
                inertia = self.one(inertial, "inertia")
                for attr in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
                    self.number(inertia, attr, MAX_INERTIA)
            for kind in ("visual", "collision"):
                for part in link.findall(kind):
                    self.origin(part)
                    self.check_geometry(part)
        return links

    def register(self, element: etree._Element, seen: dict[str, etree._Element]) -> str:
        """Add ``element`` to ``seen`` under its name; its name must exist and be unique."""
        kind, name = element.tag, element.get("name")
        if not name:
            raise self.error(element, f"<{kind}> without a 'name' attribute")
        if name in seen:
            raise self.error(
                element, f"duplicate {kind} name {_quote(name)} (first at line "
                f"{seen[name].sourceline}); {kind} names must be unique"
            )
        seen[name] = element
        return name

    def check_geometry(self, part: etree._Element) -> None:
        geometry = self.one(part, "geometry")
        shapes = [child for child in geometry if isinstance(child.tag, str)]
        if len(shapes) != 1 or shapes[0].tag not in SHAPES:
            found = [str(s.tag) for s in shapes]
            raise self.error(
                geometry, f"expected exactly one shape among {list(SHAPES)}, found {found[:5]}"
            )
        shape = shapes[0]
        if shape.tag == "box":
            self.numbers(shape, "size", 3, MAX_LENGTH, positive=True)
        elif shape.tag == "cylinder":
            self.number(shape, "radius", MAX_LENGTH, positive=True)
            self.number(shape, "length", MAX_LENGTH, positive=True)
        elif shape.tag == "sphere":
            self.number(shape, "radius", MAX_LENGTH, positive=True)
        else:
            if not shape.get("filename"):
                raise self.error(shape, "<mesh> without a 'filename' attribute")
            if shape.get("scale") is not None:
                values = self.numbers(shape, "scale", 3, MAX_LENGTH)
                if any(v == 0 for v in values):
                    raise self.error(
                        shape, f"attribute scale={_quote(shape.get('scale'))}: expected non-zero"
                    )

    def check_materials(self) -> None:
        for color in self.root.iter("color"):
            self.numbers(color, "rgba", 4, 1e3, minimum=0.0)

    def check_joints(self, links: dict[str, etree._Element]) -> dict[str, etree._Element]:
        joints: dict[str, etree._Element] = {}
        for joint in self.root.findall("joint"):
            self.register(joint, joints)
            kind = joint.get("type")
            if kind in UNSUPPORTED_JOINT_TYPES:
                raise self.unsupported(
                    joint, f"joint type {kind!r} is not supported: lcp-control models fixed-base "
                    f"arms, floating bases are out of scope; supported types: {list(JOINT_TYPES)}"
                )
            if kind not in JOINT_TYPES:
                raise self.error(
                    joint, f"attribute type={_quote(kind)}: expected one of {list(JOINT_TYPES)}"
                )
            for tag in ("parent", "child"):
                ref = self.one(joint, tag)
                target = ref.get("link")
                if not target:
                    raise self.error(ref, f"<{tag}> without a 'link' attribute")
                if target not in links:
                    raise self.error(
                        ref, f"{tag} link {_quote(target)} does not exist. Available link names: "
                        f"{_listing(links)}"
                    )
            self.origin(joint)
            axis = self.one(joint, "axis", required=False)
            if axis is not None:
                values = self.numbers(axis, "xyz", 3, 1e6, default="1 0 0")
                norm = math.sqrt(sum(v * v for v in values))
                if kind != "fixed":
                    if norm < 1e-9:
                        raise self.error(axis, f"attribute xyz={_quote(axis.get('xyz'))}: "
                                         "a zero axis; expected a non-zero direction")
                    if abs(norm - 1.0) > 1e-9:
                        axis.set("xyz", " ".join(repr(v / norm) for v in values))
            limit = self.one(joint, "limit", required=False)
            if limit is None and kind in ("revolute", "prismatic"):
                raise self.error(
                    joint, f"a {kind} joint needs <limit lower= upper= effort= velocity=>; "
                    "missing <limit> element"
                )
            if limit is not None:
                for attr in ("effort", "velocity"):
                    self.number(limit, attr, MAX_RATE, minimum=0.0)
                if kind in ("revolute", "prismatic"):
                    for attr in ("lower", "upper"):
                        if limit.get(attr) is None:
                            raise self.error(
                                limit, f"missing attribute {attr!r}: a {kind} joint needs lower "
                                "and upper (URDF defaults both to 0, which locks the joint); use "
                                "type='continuous' for an unlimited revolute joint"
                            )
                    lower = self.number(limit, "lower", MAX_POSITION_LIMIT)
                    upper = self.number(limit, "upper", MAX_POSITION_LIMIT)
                    if lower > upper:
                        raise self.error(
                            limit, f"lower={_quote(limit.get('lower'))} > upper="
                            f"{_quote(limit.get('upper'))}; expected lower <= upper"
                        )
                else:
                    for attr in ("lower", "upper"):
                        if limit.get(attr) is not None:
                            self.number(limit, attr, MAX_POSITION_LIMIT)
            dynamics = self.one(joint, "dynamics", required=False)
            if dynamics is not None:
                for attr in ("damping", "friction"):
                    self.number(dynamics, attr, MAX_RATE, default="0", minimum=0.0)
            for tag in ("safety_controller", "calibration"):
                for el in joint.findall(tag):
                    for attr in el.attrib:
                        self.number(el, attr, MAX_RATE)
            mim = self.one(joint, "mimic", required=False)
            if mim is not None:
                for attr in ("multiplier", "offset"):
                    if mim.get(attr) is not None:
                        self.number(mim, attr, 1e6)
        return joints

    def check_tree(
        self, links: dict[str, etree._Element], joints: dict[str, etree._Element]
    ) -> tuple[str, dict[str, etree._Element]]:
        parent_joint: dict[str, etree._Element] = {}
        children: dict[str, list[str]] = {name: [] for name in links}
        for joint in joints.values():
            parent = joint.find("parent").get("link")
            child = joint.find("child").get("link")
            if child in parent_joint:
                other = parent_joint[child].get("name")
                raise self.error(
                    joint, f"link {_quote(child)} already has a parent (joint {_quote(other)}); "
                    "a link with two parents makes a kinematic loop, expected a tree"
                )
            if child == parent:
                raise self.error(joint, f"link {_quote(child)} is its own parent")
            parent_joint[child] = joint
            children[parent].append(child)
        roots = [name for name in links if name not in parent_joint]
        if len(roots) != 1:
            detail = (
                f"found {len(roots)}: {_listing(roots)}" if roots else "every link has a parent"
            )
            raise self.error(
                self.root, f"expected exactly one root link (a link that is no joint's child), "
                f"{detail}"
            )
        depth = {roots[0]: 0}
        queue = deque(roots)
        while queue:
            link = queue.popleft()
            for child in children[link]:
                depth[child] = depth[link] + 1
                if depth[child] > MAX_CHAIN_DEPTH:
                    raise self.error(
                        links[child], f"kinematic chain more than {MAX_CHAIN_DEPTH} joints deep; "
                        "refused (Pinocchio's parser can crash on very deep chains)"
                    )
                queue.append(child)
        unreachable = [name for name in links if name not in depth]
        if unreachable:
            raise self.error(
                links[unreachable[0]], f"links {_listing(unreachable)} are not reachable from the "
                f"root link {_quote(roots[0])}; their joints form a loop"
            )
        self.children = children
        return roots[0], parent_joint

    def subtree(self, link: str) -> list[str]:
        """``link`` and every link below it."""
        found, stack = [], [link]
        while stack:
            name = stack.pop()
            found.append(name)
            stack.extend(self.children[name])
        return found

    def check_mimic(
        self, joints: dict[str, etree._Element], parent_joint: dict[str, etree._Element]
    ) -> list[str]:
        followers: dict[str, list[etree._Element]] = {}
        for joint in joints.values():
            mim = joint.find("mimic")
            if mim is None:
                continue
            if joint.get("type") == "fixed":
                joint.remove(mim)  # a fixed joint cannot move; its <mimic> has no effect
                continue
            why = (
                "mimic joints are not supported: Pinocchio treats a mimic joint as an independent "
                "joint unless built with mimic=True"
            )
            if self.mimic == "refuse":
                raise self.unsupported(mim, why)
            leader = mim.get("joint")
            if leader not in joints:
                raise self.error(
                    mim, f"mimics joint {_quote(leader)}, which does not exist. Available joint "
                    f"names: {_listing(joints)}"
                )
            if joints[leader].find("mimic") is not None:
                raise self.unsupported(mim, why + " (a mimic joint that mimics a mimic joint)")
            followers.setdefault(leader, []).append(joint)
        frozen: list[str] = []
        for leader, group in followers.items():
            for joint in (joints[leader], *group):
                parent = joint.find("parent").get("link")
                if not self.is_moving(parent, parent_joint):
                    raise self.unsupported(
                        joint, why + "; lcp-control freezes a mimic group only at the end of the "
                        "arm (a gripper), and this one is not carried by any moving joint"
                    )
                child = joint.find("child").get("link")
                below = self.subtree(child)[1:]
                members = {leader, *(g.get("name") for g in group)}
                if any(
                    parent_joint[b].get("type") != "fixed"
                    and parent_joint[b].get("name") not in members
                    for b in below
                ):
                    raise self.unsupported(
                        joint, why + "; lcp-control freezes a mimic group only when no moving "
                        "joint hangs below it (a gripper), and this one carries moving joints"
                    )
                limit = joint.find("limit")
                if joint.get("type") != "continuous" and limit is not None:
                    lower, upper = float(limit.get("lower")), float(limit.get("upper"))
                    if not lower <= 0.0 <= upper:
                        raise self.unsupported(
                            joint, why + "; lcp-control freezes a mimic group at q = 0, outside "
                            f"this joint's limits [{lower:g}, {upper:g}]"
                        )
            for joint in (joints[leader], *group):
                joint.set("type", "fixed")
                for tag in ("mimic", "limit", "axis", "dynamics", "safety_controller",
                            "calibration"):
                    for el in joint.findall(tag):
                        joint.remove(el)
                frozen.append(joint.get("name"))
        return frozen

    def is_moving(self, link: str, parent_joint: dict[str, etree._Element]) -> bool:
        """Whether a non-fixed joint lies between the root and ``link``."""
        while link in parent_joint:
            joint = parent_joint[link]
            if joint.get("type") != "fixed":
                return True
            link = joint.find("parent").get("link")
        return False

    def check_masses(
        self,
        links: dict[str, etree._Element],
        joints: dict[str, etree._Element],
        parent_joint: dict[str, etree._Element],
    ) -> None:
        """Each body moved by a joint (its child link plus the links fixed to it, lumped as
        Pinocchio lumps them) has mass > 0 and a physical inertia about its centre of mass.

        A massless body is accepted only when moving bodies below it carry mass (the virtual
        links of a multi-axis joint built from revolute joints, as in human.urdf).
        """
        link_mass = {name: self.link_mass(link) for name, link in links.items()}
        for joint in joints.values():
            if joint.get("type") == "fixed":
                continue
            child = joint.find("child").get("link")
            body = self.body(child, parent_joint)
            total = sum(link_mass[name] for name, _ in body)
            described = (
                f"link {_quote(child)} (moved by {joint.get('type')} joint "
                f"{_quote(joint.get('name'))}"
                + (f", with the links fixed to it {_listing(n for n, _ in body[1:])})"
                   if len(body) > 1 else ")")
            )
            if total <= 0.0:
                if sum(link_mass[name] for name in self.subtree(child)) > 0.0:
                    continue
                raise self.error(
                    links[child], f"{described} has no mass (no <inertial>, or mass 0) and "
                    "nothing below it has any; a moving body needs mass > 0"
                )
            inertia = self.body_inertia(body, links)
            moments = np.linalg.eigvalsh(inertia)
            trace = float(moments.sum())
            el = links[child].find("inertial/inertia")
            el = links[child] if el is None else el
            if moments[0] <= 1e-10 * trace:
                raise self.error(
                    el, f"{described}: inertia about the centre of mass is not positive definite "
                    f"(principal moments {_moments(moments)} kg·m²)"
                )
            if moments[2] > moments[0] + moments[1] + INERTIA_RTOL * trace:
                raise self.error(
                    el, f"{described}: principal moments {_moments(moments)} kg·m² violate the "
                    "triangle inequality (I1 + I2 >= I3); no rigid body has this inertia"
                )

    def link_mass(self, link: etree._Element) -> float:
        mass = link.find("inertial/mass")
        return 0.0 if mass is None else float(mass.get("value"))

    def body(
        self, child: str, parent_joint: dict[str, etree._Element]
    ) -> list[tuple[str, tuple[np.ndarray, np.ndarray]]]:
        """Links rigidly fixed to ``child`` with their placement (R, p) in its frame."""
        found = []
        stack = [(child, (np.eye(3), np.zeros(3)))]
        while stack:
            name, (rot, pos) = stack.pop()
            found.append((name, (rot, pos)))
            for below in self.children[name]:
                joint = parent_joint[below]
                if joint.get("type") != "fixed":
                    continue
                r, p = _placement(joint.find("origin"))
                stack.append((below, (rot @ r, rot @ p + pos)))
        return found

    def body_inertia(
        self,
        body: list[tuple[str, tuple[np.ndarray, np.ndarray]]],
        links: dict[str, etree._Element],
    ) -> np.ndarray:
        """Inertia of the lumped body about its centre of mass, in the child link's frame."""
        total, first, second = 0.0, np.zeros(3), np.zeros((3, 3))
        for name, (rot, pos) in body:
            inertial = links[name].find("inertial")
            if inertial is None:
                continue
            mass = float(inertial.find("mass").get("value"))
            r, c = _placement(inertial.find("origin"))
            el = inertial.find("inertia")
            v = {a: float(el.get(a)) for a in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
            local = np.array([
                [v["ixx"], v["ixy"], v["ixz"]],
                [v["ixy"], v["iyy"], v["iyz"]],
                [v["ixz"], v["iyz"], v["izz"]],
            ])
            rot_c = rot @ r
            com = rot @ c + pos
            second += rot_c @ local @ rot_c.T + mass * (com @ com * np.eye(3) - np.outer(com, com))
            first += mass * com
            total += mass
        com = first / total
        return second - total * (com @ com * np.eye(3) - np.outer(com, com))

    # --- files --------------------------------------------------------------------------------
    def resolve_files(self, root_link: str) -> list[Path]:
        resolved: list[Path] = []
        for el in self.root.iter("mesh", "texture"):
            filename = el.get("filename")
            if el.tag == "texture" and not filename:
                continue
            target = self.resolve(el, filename)
            el.set("filename", str(target))
            if target not in resolved:
                resolved.append(target)
        return resolved

    def resolve(self, el: etree._Element, filename: str) -> Path:
        quoted = _quote(filename)
        if "\x00" in filename:
            raise self.error(el, f"attribute filename={quoted}: contains a NUL character")
        if filename.startswith("package://"):
            rest = filename[len("package://") :]
            package, _, inner = rest.partition("/")
            if not package or not inner:
                raise self.error(el, f"filename={quoted}: expected package://<package>/<path>")
            candidates = [self.folder / package]
            candidates += [d / package for d in self.package_dirs]
            candidates += [a for a in self.folder.parents if a.name == package]
            candidates += [self.folder] if self.folder.name == package else []
            roots = [c for c in candidates if c.is_dir()]
            if not roots:
                searched = [str(self.folder), *(str(d) for d in self.package_dirs)]
                raise self.error(
                    el, f"filename={quoted}: unknown package {_quote(package)}; no folder of that "
                    f"name in the URDF's folder, its ancestors or the package dirs {searched}; "
                    "pass the folder that contains the package as a package dir"
                )
            for base in roots:
                target = self.inside(el, filename, base, base / inner)
                if target is not None and target.is_file():
                    return target
            raise self.error(
                el, f"filename={quoted}: mesh file not found in package {_quote(package)} "
                f"(searched {[str(r) for r in roots]})"
            )
        if filename.startswith("file://"):
            parsed = urlparse(filename)
            if parsed.netloc not in ("", "localhost"):
                raise self.error(el, f"filename={quoted}: file:// URI with a host is refused")
            local = Path(unquote(parsed.path))
        elif "://" in filename:
            raise self.error(
                el, f"filename={quoted}: unsupported URI scheme; expected package://, file:// "
                "or a path relative to the URDF"
            )
        else:
            local = Path(filename)
        allowed = [self.folder, *self.package_dirs]
        candidate = local if local.is_absolute() else self.folder / local
        for base in allowed:
            target = self.inside(el, filename, base, candidate, strict=False)
            if target is not None:
                if not target.is_file():
                    raise self.error(el, f"filename={quoted}: mesh file not found")
                return target
        raise self.error(
            el, f"filename={quoted}: outside the URDF's folder and the package dirs; mesh files "
            f"must live under {[str(a) for a in allowed]}"
        )

    def inside(
        self, el: etree._Element, filename: str, base: Path, candidate: Path, strict: bool = True
    ) -> Path | None:
        """``candidate`` with symlinks resolved, if it stays under ``base``; else raise/None."""
        try:
            real_base = Path(os.path.realpath(base))
            real = Path(os.path.realpath(candidate))
        except (OSError, ValueError):
            raise self.error(el, f"filename={_quote(filename)}: cannot resolve the path") from None
        if real == real_base or real_base in real.parents:
            return real
        if strict:
            raise self.error(
                el, f"filename={_quote(filename)}: resolves outside its package folder "
                f"{str(base)!r} ('..' or a symlink escapes it); refused"
            )
        return None

    # --- second opinion -----------------------------------------------------------------------
    def second_opinion(self, root: etree._Element) -> None:
        import yourdfpy

        try:
            robot = yourdfpy.URDF._parse_robot(xml_element=etree.fromstring(etree.tostring(root)))
            yourdfpy.URDF(robot=robot, build_scene_graph=False, load_meshes=False)
        except Exception as exc:  # noqa: BLE001 - any failure of the second parser is reported
            raise self.error(
                None, f"yourdfpy could not read the description ({type(exc).__name__}: "
                f"{_quote(exc)})"
            ) from None


def _moments(moments: np.ndarray) -> str:
    return "[" + ", ".join(f"{m:.4g}" for m in moments) + "]"


def _rotation(rpy: list[float]) -> np.ndarray:
    """URDF's fixed-axis roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    (cr, sr), (cp, sp), (cy, sy) = ((math.cos(a), math.sin(a)) for a in rpy)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def _placement(origin: etree._Element | None) -> tuple[np.ndarray, np.ndarray]:
    """(R, p) of an already checked ``<origin>``; identity when absent."""
    if origin is None:
        return np.eye(3), np.zeros(3)
    xyz = [float(t) for t in origin.get("xyz", "0 0 0").split()]
    rpy = [float(t) for t in origin.get("rpy", "0 0 0").split()]
    return _rotation(rpy), np.array(xyz)


def _listing(names, limit: int = 20) -> str:
    names = sorted(str(n) for n in names)
    shown = ", ".join(_quote(n) for n in names[:limit])
    if len(names) > limit:
        shown += f", ... ({len(names) - limit} more)"
    return f"[{shown}]"
