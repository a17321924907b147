"""Rewrites of a checked URDF, each taking a tree and returning a new one (the input is kept).

Run in this order by :func:`lcp_control.model.urdf.read_urdf`:

1. :func:`normalise_axes` — joint axes of moving joints scaled to unit length (urdfdom does
   the same; the rewritten text makes yourdfpy and the viewer agree with Pinocchio).
2. :func:`freeze_mimic_groups` — a gripper's mimic group becomes fixed joints at q = 0.
3. :func:`resolve_mesh_paths` — mesh and texture file names become absolute paths.
"""

from __future__ import annotations

import copy
import math
from pathlib import Path

from lxml import etree

from lcp_control.model.urdf import locations as paths
from lcp_control.model.urdf.messages import Source, listing, quote
from lcp_control.model.urdf.schema import LIMITED_TYPES, numbers
from lcp_control.model.urdf.tree import Tree, child_of, parent_of

#: Children a frozen joint loses: they only mean something for a moving joint.
MOVING_JOINT_CHILDREN = ("mimic", "limit", "axis", "dynamics", "safety_controller", "calibration")
_WHY_MIMIC = (
    "mimic joints are not supported: Pinocchio treats a mimic joint as an independent joint "
    "unless built with mimic=True"
)


def normalise_axes(root: etree._Element) -> etree._Element:
    """A copy of ``root`` whose moving joints' ``<axis xyz>`` have unit length.

    The direction is kept: ``xyz = v / ‖v‖`` (schema refuses ‖v‖ = 0 for moving joints).
    """
    out = copy.deepcopy(root)
    for joint in out.iterfind("joint"):
        axis = joint.find("axis")
        if axis is None or joint.get("type") == "fixed":
            continue
        values = numbers(axis, "xyz", "1 0 0")
        norm = math.sqrt(sum(v * v for v in values))
        if abs(norm - 1.0) > 1e-9:
            axis.set("xyz", " ".join(repr(v / norm) for v in values))
    return out


def freeze_mimic_groups(
    root: etree._Element, tree: Tree, source: Source, mimic: str
) -> tuple[etree._Element, tuple[str, ...]]:
    """A copy of ``root`` with every mimic group frozen at q = 0, and the frozen joint names.

    A mimic group is a joint and the joints that mimic it. It is frozen (each joint made fixed,
    losing :data:`MOVING_JOINT_CHILDREN`) when each of its joints is carried by a moving joint,
    has no moving joint below it other than the group's own, and admits q = 0 within its limits,
    and each follower's ``offset`` is 0 (so q = 0 for all is what the mimic relation
    ``q = multiplier · q_leader + offset`` gives at q_leader = 0);
    groups are decided in document order, earlier frozen groups counting as fixed. A ``<mimic>``
    on a fixed joint is dropped (it cannot move).

    Args:
        root: The document ``tree`` was built from.
        tree: Its kinematic tree.
        source: The file, for messages.
        mimic: ``"freeze"``, or ``"refuse"`` to raise on any mimic of a moving joint.

    Raises:
        UnsupportedRobotError: ``mimic="refuse"``, a mimic of a mimic, or a group that cannot be
            frozen as described.
        RobotDescriptionError: A mimic of a joint that does not exist.
    """
    joints = tree.joints
    followers: dict[str, list[etree._Element]] = {}
    for joint in joints.values():
        mim = joint.find("mimic")
        if mim is None or joint.get("type") == "fixed":
            continue
        if mimic == "refuse":
            raise source.unsupported(mim, _WHY_MIMIC)
        leader = mim.get("joint")
        if leader not in joints:
            raise source.error(
                mim, f"mimics joint {quote(leader)}, which does not exist. Available joint "
                f"names: {listing(joints)}"
            )
        if joints[leader].find("mimic") is not None:
            raise source.unsupported(mim, _WHY_MIMIC + " (a mimic joint that mimics a mimic joint)")
        followers.setdefault(leader, []).append(joint)
    frozen: list[str] = []

    def moves(joint: etree._Element) -> bool:
        return joint.get("type") != "fixed" and joint.get("name") not in frozen

    def carried(link: str) -> bool:
        """Whether a moving joint lies between the root and ``link``."""
        while link in tree.parent_joint:
            joint = tree.parent_joint[link]
            if moves(joint):
                return True
            link = parent_of(joint)
        return False

    for leader, group in followers.items():
        members = (joints[leader], *group)
        names = {j.get("name") for j in members}
        for joint in members:
            if not carried(parent_of(joint)):
                raise source.unsupported(
                    joint, _WHY_MIMIC + "; lcp-control freezes a mimic group only at the end of "
                    "the arm (a gripper), and this one is not carried by any moving joint"
                )
            below = tree.subtree(child_of(joint))[1:]
            if any(moves(tree.parent_joint[b]) and tree.parent_joint[b].get("name") not in names
                   for b in below):
                raise source.unsupported(
                    joint, _WHY_MIMIC + "; lcp-control freezes a mimic group only when no moving "
                    "joint hangs below it (a gripper), and this one carries moving joints"
                )
            mim = joint.find("mimic")
            if mim is not None and numbers(mim, "offset", "0")[0] != 0.0:
                raise source.unsupported(
                    mim, _WHY_MIMIC + f"; lcp-control freezes a mimic group at q = 0, and offset="
                    f"{quote(mim.get('offset'))} puts this joint elsewhere when its leader is at 0"
                )
            limit = joint.find("limit")
            if joint.get("type") in LIMITED_TYPES and limit is not None:
                lower, upper = numbers(limit, "lower")[0], numbers(limit, "upper")[0]
                if not lower <= 0.0 <= upper:
                    raise source.unsupported(
                        joint, _WHY_MIMIC + "; lcp-control freezes a mimic group at q = 0, "
                        f"outside this joint's limits [{lower:g}, {upper:g}]"
                    )
        frozen += [j.get("name") for j in members]
    out = copy.deepcopy(root)
    for joint in out.iterfind("joint"):
        if joint.get("name") in frozen:
            joint.set("type", "fixed")
            for el in [el for tag in MOVING_JOINT_CHILDREN for el in joint.findall(tag)]:
                joint.remove(el)
        elif joint.get("type") == "fixed":
            for el in joint.findall("mimic"):
                joint.remove(el)
    return out, tuple(frozen)


def resolve_mesh_paths(
    root: etree._Element, source: Source, package_dirs: tuple[Path, ...]
) -> tuple[etree._Element, tuple[Path, ...]]:
    """A copy of ``root`` whose mesh and texture file names are absolute paths, and those files
    (each once, in document order); see :mod:`.paths` for what resolves.

    Raises:
        RobotDescriptionError: A file name that does not resolve to an allowed, existing file.
    """
    out = copy.deepcopy(root)
    resolved: list[Path] = []
    for el in out.iter("mesh", "texture"):
        filename = el.get("filename")
        if el.tag == "texture" and not filename:
            continue
        target = paths.resolve(el, filename, source, package_dirs)
        el.set("filename", str(target))
        if target not in resolved:
            resolved.append(target)
    return out, tuple(resolved)
