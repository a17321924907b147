"""``load_robot``: from a URDF file or an example-robot-data name to a :class:`Robot`."""

from __future__ import annotations

from pathlib import Path

import pinocchio as pin

from .exceptions import RobotDescriptionError
from .robot import Robot, default_tip, scara_urdf
from .urdf import read_urdf


def load_robot(
    source: str | Path = "scara",
    tip: str | None = None,
    *,
    axes: str = "xyz",
    package_dirs: tuple[str | Path, ...] = (),
) -> Robot:
    """Load a fixed-base arm.

    Args:
        source: Path of a URDF file, or ``"scara"`` for the toolkit's own SCARA.
        tip: Name of the task frame; default: the end of the deepest chain
            (:func:`lcp_control.robot.default_tip`).
        axes: Controlled task axes, e.g. ``"xyz"`` or ``"xy"``.
        package_dirs: Extra folders that resolve ``package://`` URIs.
    """
    path = scara_urdf() if str(source) == "scara" else Path(source)
    description = read_urdf(path, tuple(Path(p) for p in package_dirs))
    try:
        model = pin.buildModelFromXML(description.xml)
    except (RuntimeError, ValueError) as exc:
        raise RobotDescriptionError(f"{path}: Pinocchio could not build a model ({exc})") from None
    return Robot(model, tip or default_tip(model), axes=axes, description=description)
