"""The kinematic tree of a URDF: unique names, resolved references, one root, bounded depth."""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

from lxml import etree

from lcp_control.model.urdf.messages import Source, listing, quote

#: Most joints between the root link and any link. Pinocchio crashes near 3,770 with an 8 MiB
#: stack and near 450 with 1 MiB; 128 keeps a margin for 512 KiB thread stacks (macOS threads).
#: Example-robot-data robots are at most 21 deep.
MAX_CHAIN_DEPTH = 128


@dataclass(frozen=True)
class Tree:
    """Links and joints of a checked URDF, by name, and how they connect.

    Attributes:
        links: Link name → ``<link>`` element, in document order.
        joints: Joint name → ``<joint>`` element, in document order.
        parent_joint: Link name → the joint whose child it is (every link but the root).
        children: Link name → names of the links one joint below it.
        root: Name of the root link.
    """

    links: dict[str, etree._Element]
    joints: dict[str, etree._Element]
    parent_joint: dict[str, etree._Element]
    children: dict[str, list[str]]
    root: str

    def subtree(self, link: str) -> list[str]:
        """``link`` and every link below it."""
        found, stack = [], [link]
        while stack:
            name = stack.pop()
            found.append(name)
            stack.extend(self.children[name])
        return found


def parent_of(joint: etree._Element) -> str:
    """Name of a checked joint's parent link."""
    return joint.find("parent").get("link")


def child_of(joint: etree._Element) -> str:
    """Name of a checked joint's child link."""
    return joint.find("child").get("link")


def build(root: etree._Element, source: Source) -> Tree:
    """The tree of a document :func:`lcp_control.model.urdf.schema.check` has accepted.

    Raises:
        RobotDescriptionError: A duplicate name, a reference to a missing link, a link with two
            parents or that is its own parent, not exactly one root link, a loop, or a chain
            more than :data:`MAX_CHAIN_DEPTH` joints deep.
    """
    links = _register(root.findall("link"), source)
    joints = _register(root.findall("joint"), source)
    parent_joint: dict[str, etree._Element] = {}
    children: dict[str, list[str]] = {name: [] for name in links}
    for joint in joints.values():
        for tag in ("parent", "child"):
            ref = joint.find(tag)
            if ref.get("link") not in links:
                raise source.error(
                    ref, f"{tag} link {quote(ref.get('link'))} does not exist. Available link "
                    f"names: {listing(links)}"
                )
    for joint in joints.values():
        parent, child = parent_of(joint), child_of(joint)
        if child in parent_joint:
            other = parent_joint[child].get("name")
            raise source.error(
                joint, f"link {quote(child)} already has a parent (joint {quote(other)}); "
                "a link with two parents makes a kinematic loop, expected a tree"
            )
        if child == parent:
            raise source.error(joint, f"link {quote(child)} is its own parent")
        parent_joint[child] = joint
        children[parent].append(child)
    roots = [name for name in links if name not in parent_joint]
    if len(roots) != 1:
        detail = f"found {len(roots)}: {listing(roots)}" if roots else "every link has a parent"
        raise source.error(
            root, f"expected exactly one root link (a link that is no joint's child), {detail}"
        )
    depth = {roots[0]: 0}
    queue = deque(roots)
    while queue:
        link = queue.popleft()
        for child in children[link]:
            depth[child] = depth[link] + 1
            if depth[child] > MAX_CHAIN_DEPTH:
                raise source.error(
                    links[child], f"kinematic chain more than {MAX_CHAIN_DEPTH} joints deep; "
                    "refused (Pinocchio's parser can crash on very deep chains)"
                )
            queue.append(child)
    unreachable = [name for name in links if name not in depth]
    if unreachable:
        raise source.error(
            links[unreachable[0]], f"links {listing(unreachable)} are not reachable from the "
            f"root link {quote(roots[0])}; their joints form a loop"
        )
    return Tree(links, joints, parent_joint, children, roots[0])


def _register(elements: list[etree._Element], source: Source) -> dict[str, etree._Element]:
    """Name → element; names are unique."""
    seen: dict[str, etree._Element] = {}
    for element in elements:
        name = element.get("name")
        if name in seen:
            kind = element.tag
            raise source.error(
                element, f"duplicate {kind} name {quote(name)} (first at line "
                f"{seen[name].sourceline}); {kind} names must be unique"
            )
        seen[name] = element
    return seen
