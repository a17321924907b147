"""Reading URDF files safely: parse once, check the tree, hand a clean description on.

This module is the only place that reads URDF text. It returns a :class:`UrdfDescription` whose
``xml`` is what Pinocchio and yourdfpy are given.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from lxml import etree

from .exceptions import RobotDescriptionError

MAX_URDF_BYTES = 16 * 1024 * 1024


@dataclass(frozen=True)
class UrdfDescription:
    """A URDF that passed the toolkit's checks.

    Attributes:
        path: Resolved path of the URDF file.
        xml: Cleaned XML text (no DTD, no entities, no comments) handed to the parsers.
        name: Robot name from ``<robot name=...>``.
        package_dirs: Folders that resolve ``package://`` URIs, in search order.
    """

    path: Path
    xml: str
    name: str
    package_dirs: tuple[Path, ...]


def read_urdf(path: str | Path, package_dirs: tuple[Path, ...] = ()) -> UrdfDescription:
    """Read and check the URDF file at ``path``."""
    path = Path(path)
    if not path.is_file():
        raise RobotDescriptionError(f"{path}: no such URDF file")
    data = path.read_bytes()
    if len(data) > MAX_URDF_BYTES:
        raise RobotDescriptionError(f"{path}: file is larger than {MAX_URDF_BYTES} bytes")
    parser = etree.XMLParser(
        resolve_entities=False, no_network=True, load_dtd=False, huge_tree=False,
        remove_comments=True, recover=False,
    )
    try:
        root = etree.fromstring(data, parser)
    except etree.XMLSyntaxError as exc:
        raise RobotDescriptionError(f"{path}: not well-formed XML ({exc})") from None
    if root.tag != "robot":
        raise RobotDescriptionError(f"{path}: root element is <{root.tag}>, expected <robot>")
    xml = etree.tostring(root, encoding="unicode")
    dirs = (path.resolve().parent, *package_dirs)
    return UrdfDescription(path.resolve(), xml, root.get("name", ""), tuple(dirs))
