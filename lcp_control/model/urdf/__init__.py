"""Reading URDF files safely: parse, check, rewrite, check the physics, hand a clean text on.

This package is the only place that reads URDF text. :func:`read_urdf` is a pipeline of
stages, each in its own module:

1. :mod:`.parse` — bytes to an lxml tree with one hardened parser (no entities, DTD, network,
   recovery or huge trees), bounded in size, element count and depth; xacro refused.
2. :mod:`.schema` — every element and attribute the toolkit reads against a declarative table
   (counts, finite numbers, ranges, words).
3. :mod:`.tree` — unique names, references that resolve, one root, a bounded-depth tree.
4. :mod:`.passes` — rewrites, each returning a new tree: unit joint axes, frozen mimic groups,
   absolute mesh paths.
5. :mod:`.physics` — masses and inertias of Pinocchio's own model of the rewritten text.
6. :mod:`.limits` — CAD placeholder limits (all four values 0) found, to be read as none.
7. On request, a second opinion: yourdfpy parses the final text.

It returns a :class:`UrdfDescription` whose ``xml`` is what Pinocchio, yourdfpy and the viewer
are given, or raises :class:`~lcp_control.core.exceptions.RobotDescriptionError` (or its subclass
:class:`~lcp_control.core.exceptions.UnsupportedRobotError`) whose message names the file, the line,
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
* CAD placeholder limits, ``<limit lower="0" upper="0" effort="0" velocity="0"/>``, mean "not
  given" (see :mod:`.limits`): the joint is free, without effort or velocity limit, in the model
  :meth:`UrdfDescription.build_model` builds. They are listed in
  :attr:`UrdfDescription.placeholder_limits`, with one warning per file. A joint with
  lower = upper and a non-zero effort or velocity stays locked.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path

import pinocchio as pin
from lxml import etree

from lcp_control.core.exceptions import RobotDescriptionWarning
from lcp_control.model.urdf import limits, passes, physics, schema, tree
from lcp_control.model.urdf.messages import Source, listing, quote
from lcp_control.model.urdf.parse import (
    MAX_ELEMENTS,
    MAX_URDF_BYTES,
    MAX_XML_DEPTH,
    parse_file,
    xml_parser,
)
from lcp_control.model.urdf.physics import INERTIA_RTOL
from lcp_control.model.urdf.schema import (
    JOINT_TYPES,
    MAX_ANGLE,
    MAX_INERTIA,
    MAX_LENGTH,
    MAX_LINKS,
    MAX_MASS,
    MAX_POSITION_LIMIT,
    MAX_RATE,
    SHAPES,
    UNSUPPORTED_JOINT_TYPES,
)
from lcp_control.model.urdf.tree import MAX_CHAIN_DEPTH

__all__ = [
    "INERTIA_RTOL", "JOINT_TYPES", "MAX_ANGLE", "MAX_CHAIN_DEPTH", "MAX_ELEMENTS", "MAX_INERTIA",
    "MAX_LENGTH", "MAX_LINKS", "MAX_MASS", "MAX_POSITION_LIMIT", "MAX_RATE", "MAX_URDF_BYTES",
    "MAX_XML_DEPTH", "SHAPES", "UNSUPPORTED_JOINT_TYPES", "UrdfDescription", "read_urdf",
    "xml_parser",
]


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
        placeholder_limits: Names of the joints whose ``<limit>`` is the CAD placeholder
            (lower = upper = effort = velocity = 0), read as no limits (:mod:`.limits`).
    """

    path: Path
    xml: str
    name: str
    package_dirs: tuple[Path, ...]
    mesh_files: tuple[Path, ...] = ()
    frozen_joints: tuple[str, ...] = ()
    root_link: str = ""
    placeholder_limits: tuple[str, ...] = ()

    def build_model(self) -> pin.Model:
        """Pinocchio's model of :attr:`xml`, its limits as the toolkit reads them: those of
        :attr:`placeholder_limits` released (±inf position [rad, m], +inf effort and velocity).

        Raises:
            RobotDescriptionError: Pinocchio cannot build a model of the text.
        """
        model = physics.build_model(self.xml, Source(self.path))
        return limits.release(model, self.placeholder_limits)


def read_urdf(
    path: str | Path,
    package_dirs: tuple[Path, ...] = (),
    *,
    mimic: str = "freeze",
    second_opinion: bool = False,
) -> UrdfDescription:
    """Read and check the URDF file at ``path``.

    Checked, in this order:

    * the file: a regular file of at most :data:`MAX_URDF_BYTES`, UTF-8, without DOCTYPE or
      entity declarations (XXE, "billion laughs"), well-formed XML (lxml without entity
      resolution, DTD loading, network or recovery), at most :data:`MAX_ELEMENTS` elements nested
      at most :data:`MAX_XML_DEPTH` deep, no unexpanded xacro;
    * the elements (:data:`lcp_control.model.urdf.schema.ROBOT`): root ``<robot name>``; 1 to
      :data:`MAX_LINKS` links; joints of a supported ``type`` with exactly one ``<parent link>``
      and ``<child link>``; numbers finite, with the right count and within the documented
      bounds, for origins, axes, limits (revolute and prismatic joints need ``lower <= upper``,
      ``effort`` and ``velocity``), dynamics, masses >= 0, inertias, geometry sizes and colours;
      non-zero axes of moving joints;
    * the tree: unique link and joint names, references to existing links, no link with two
      parents, exactly one root link, every link reachable from it, at most
      :data:`MAX_CHAIN_DEPTH` joints deep;
    * mimic joints, frozen or refused (see the module docstring);
    * physics, on Pinocchio's model: each body moved by a joint (its child link and the links
      fixed to it) has mass > 0, or massive bodies below it, and an inertia about its centre of
      mass that is positive definite and satisfies the triangle inequality;
    * CAD placeholder limits, listed in ``placeholder_limits`` with one warning naming the file
      and every such joint (see the module docstring);
    * files: every ``<mesh filename>`` and ``<texture filename>`` resolves to an existing file
      under the URDF's folder, under a package dir, or under the URDF's ancestor folder named
      after the ``package://`` package; no ``..`` or symlink escapes;
    * with ``second_opinion``: yourdfpy parses the cleaned XML too (for tools that read the
      cleaned description with yourdfpy; the toolkit itself does not, and importing yourdfpy
      and trimesh costs about a second).

    Args:
        path: URDF file.
        package_dirs: Folders that resolve ``package://pkg/rest`` as ``D/pkg/rest``.
        mimic: ``"freeze"`` (default) freezes gripper-like mimic groups at q = 0 (see the
            module docstring); ``"refuse"`` raises :class:`UnsupportedRobotError` on any mimic.
        second_opinion: Also have yourdfpy read the cleaned text.

    Raises:
        RobotDescriptionError: The file is missing, malformed, unsafe or describes an invalid
            robot.
        UnsupportedRobotError: A valid description the toolkit does not model (floating or
            planar joints, mimic joints that cannot be frozen).
    """
    if mimic not in ("freeze", "refuse"):
        raise ValueError(f"mimic must be 'freeze' or 'refuse', got {mimic!r}")
    path = Path(path)
    dirs = tuple(Path(p) for p in package_dirs)
    root = parse_file(path)
    source = Source(path.resolve())
    schema.check(root, source)
    links_and_joints = tree.build(root, source)
    root = passes.normalise_axes(root)
    root, frozen = passes.freeze_mimic_groups(root, links_and_joints, source, mimic)
    model = physics.build_model(etree.tostring(root, encoding="unicode"), source)
    physics.check(model, links_and_joints, source)
    root, meshes = passes.resolve_mesh_paths(root, source, dirs)
    if second_opinion:
        _second_opinion(root, source)
    if frozen:
        warnings.warn(
            f"{source.path}: mimic joints {sorted(frozen)} frozen at q = 0 (fixed joints)",
            RobotDescriptionWarning, stacklevel=2,
        )
    placeholders = limits.placeholder_joints(root)
    if placeholders:
        named = listing(placeholders, len(placeholders))
        warnings.warn(
            f"{source.path}: robot {quote(root.get('name'))}: joints {named} have "
            f'the CAD placeholder <limit lower="0" upper="0" effort="0" velocity="0"/>, read as '
            f"no limits (free joints, no effort or velocity limit)",
            RobotDescriptionWarning, stacklevel=2,
        )
    return UrdfDescription(
        source.path,
        etree.tostring(root, encoding="unicode"),
        root.get("name"),
        (source.path.parent, *(p.resolve() for p in dirs)),
        meshes,
        frozen,
        links_and_joints.root,
        placeholders,
    )


def _second_opinion(root: etree._Element, source: Source) -> None:
    """yourdfpy must read the final text too (it is the viewer's parser)."""
    import yourdfpy

    try:
        robot = yourdfpy.URDF._parse_robot(xml_element=etree.fromstring(etree.tostring(root)))
        yourdfpy.URDF(robot=robot, build_scene_graph=False, load_meshes=False)
    except Exception as exc:  # noqa: BLE001 - any failure of the second parser is reported
        raise source.error(
            None, f"yourdfpy could not read the description ({type(exc).__name__}: {quote(exc)})"
        ) from None
