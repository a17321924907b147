"""``load_robot``: from a URDF file or an example-robot-data name to a :class:`Robot`.

Sources:

* ``"scara"``: the toolkit's own SCARA (``robots/scara.urdf``);
* a path to a URDF file; ``package://`` URIs resolve from the URDF's own folder, from
  ``package_dirs`` and from example-robot-data's share folder;
* a robot name of example-robot-data (``"ur5"``, ``"panda"``, ...). example-robot-data 6 ships
  data only, so the URDFs are found through the installed distribution's files. A name is the
  file's stem, and also the stem without a ``_robot`` suffix, which wins (``ur5_robot.urdf`` →
  ``"ur5"``).

Tip: the frame given, else the end of the deepest chain
(:func:`lcp_control.model.robot.default_tip`),
moved, with a warning, to another frame of the same body when it lies on its last joint's axis
and so loses a direction of motion that the other frame has
(:func:`lcp_control.model.robot.task_tip`;
a given tip there is refused, naming the frames that would work). ``"<link>_com"`` names the
centre of mass of the body carrying ``link``, a frame added on request
(:func:`lcp_control.model.robot.add_com_frame`).

Limits: those of Pinocchio's model, with CAD placeholder limits (lower = upper = effort =
velocity = 0) read as none (:mod:`lcp_control.model.urdf.limits`); every consumer reads that model.

Chains: only the joints from the root to the tip frame move. Every other joint (the second arm
of a dual-arm robot, a head, a gripper's fingers) is locked by Pinocchio's ``buildReducedModel``
at the configuration given in ``locked`` or, by default, at its neutral value (the middle of its
limits when the neutral value lies outside them).
"""

from __future__ import annotations

import importlib.metadata
from collections.abc import Mapping
from functools import lru_cache
from pathlib import Path

import numpy as np
import pinocchio as pin

from lcp_control.core.exceptions import FrameNotFoundError, ParameterError, RobotNotFoundError
from lcp_control.core.exceptions import RobotDescriptionError as _DescriptionError
from lcp_control.model.robot import (
    Robot,
    add_com_frame,
    com_link,
    default_tip,
    find_frame,
    middle_configuration,
    scara_urdf,
    task_tip,
)
from lcp_control.model.urdf import read_urdf


@lru_cache(maxsize=1)
def example_robot_data_share() -> Path | None:
    """``<prefix>/share`` of the installed example-robot-data, or None when it is missing."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        return None
    share = Path(str(dist.locate_file("cmeel.prefix/share")))
    return share if (share / "example-robot-data" / "robots").is_dir() else None


@lru_cache(maxsize=1)
def example_robots() -> dict[str, Path]:
    """Robot names of example-robot-data mapped to their URDF files."""
    share = example_robot_data_share()
    if share is None:
        return {}
    names: dict[str, Path] = {}
    files = sorted((share / "example-robot-data" / "robots").glob("*/*/*.urdf"))
    # "<name>_robot.urdf" is the complete robot where both exist (ur3.urdf is a bare stub).
    for path in files:
        if path.stem.endswith("_robot"):
            names.setdefault(path.stem[: -len("_robot")], path)
    for path in files:
        names.setdefault(path.stem, path)
    return names


def resolve_source(source: str | Path) -> Path:
    """The URDF file a ``source`` names (see the module docstring)."""
    text = str(source)
    if text == "scara":
        return scara_urdf()
    path = Path(text).expanduser()
    if path.suffix.lower() in (".urdf", ".xml", ".xacro") or path.exists() or "/" in text:
        return path  # a path: read_urdf reports a missing file with its name
    robots = example_robots()
    if text in robots:
        return robots[text]
    raise RobotNotFoundError(text, ["scara", *robots])


def _reference_configuration(model: pin.Model, locked: Mapping[str, float]) -> np.ndarray:
    q = pin.neutral(model)
    lo, hi = model.lowerPositionLimit, model.upperPositionLimit
    outside = (q < lo) | (q > hi)
    q = np.where(outside, middle_configuration(model), q)
    names = list(model.names)
    for name, value in locked.items():
        if name not in names:
            raise ParameterError(
                f"locked joint {name!r} does not exist; joints: {names[1:]}"
            )
        joint = model.joints[names.index(name)]
        if joint.nq != 1:
            raise ParameterError(f"locked joint {name!r} has nq = {joint.nq}: give one value")
        q[joint.idx_q] = float(value)
    return q


def _disambiguate_frames(model: pin.Model) -> None:
    """Rename joint frames that share a link's name to ``<name>_joint``.

    A joint and a link of the same name make Pinocchio's name lookups (and so
    ``buildReducedModel``) raise "Several frames match"; the link keeps its name.
    """
    bodies = {f.name for f in model.frames if f.type == pin.FrameType.BODY}
    for i, frame in enumerate(model.frames):
        if frame.type != pin.FrameType.BODY and frame.name in bodies:
            frame.name = f"{frame.name}_joint"
            model.frames[i] = frame


def _reduce_to_chain(model: pin.Model, tip: str, locked: Mapping[str, float]) -> pin.Model:
    """Lock every joint that is not on the path from the root to ``tip``."""
    chain = set()
    j = model.frames[find_frame(model, tip)].parentJoint
    while j > 0:
        chain.add(j)
        j = model.parents[j]
    to_lock = [j for j in range(1, model.njoints) if j not in chain]
    unknown = set(locked) - {model.names[j] for j in to_lock}
    on_chain = sorted(unknown & {model.names[j] for j in chain})
    if on_chain:
        raise ParameterError(
            f"joints {on_chain} are on the chain to {tip!r} and cannot be locked"
        )
    if not to_lock:
        return model
    reference = _reference_configuration(model, locked)
    reduced = pin.buildReducedModel(model, to_lock, reference)
    reduced.name = model.name
    return reduced


def load_robot(
    source: str | Path = "scara",
    tip: str | None = None,
    *,
    axes: str = "xyz",
    package_dirs: tuple[str | Path, ...] = (),
    locked: Mapping[str, float] | None = None,
) -> Robot:
    """Load a fixed-base arm and keep the chain that moves its tip.

    Args:
        source: ``"scara"``, a URDF path, or an example-robot-data robot name.
        tip: Name of the task frame, or ``"<link>_com"`` for the centre of mass of the body
            carrying ``link``; default: the end of the deepest chain
            (:func:`lcp_control.model.robot.default_tip`), moved off its last joint's axis where it
            loses a direction there, with a warning (:func:`lcp_control.model.robot.task_tip`).
        axes: Controlled task axes, e.g. ``"xyz"``, or ``"xy"`` for a planar arm.
        package_dirs: Extra folders that resolve ``package://`` URIs.
        locked: Values for joints off the tip's chain (joint name → rad or m).

    Raises:
        RobotNotFoundError: ``source`` is neither a file nor a known robot name.
        FrameNotFoundError: ``tip`` is not a frame of the robot (the message lists them).
        TipFrameError: the ``tip`` given lies on its last joint's axis and loses a direction
            there that another frame of its body has (the message lists those frames).
        RobotDescriptionError: the URDF is missing, malformed, unsafe, or unsupported.
    """
    path = resolve_source(source)
    dirs = [Path(p) for p in package_dirs]
    share = example_robot_data_share()
    if share is not None:
        dirs.append(share)
    description = read_urdf(path, tuple(dirs))
    model = description.build_model()
    if model.nv == 0:
        raise _DescriptionError(f"{path}: the robot has no moving joint")
    _disambiguate_frames(model)
    given = tip is not None
    tip = tip or default_tip(model)
    link = com_link(model, tip)
    if link is None and not any(f.name == tip for f in model.frames):
        raise FrameNotFoundError(tip, {f.name for f in model.frames})
    model = _reduce_to_chain(model, link or tip, locked or {})
    if link is not None:
        tip = add_com_frame(model, link)
    tip = task_tip(model, tip, given=given)
    return Robot(model, tip, axes=axes, description=description, source=str(source))
