"""A Pinocchio model as plain arrays, the form in which the compiled engine receives it.

The engine rebuilds the same ``pinocchio::Model`` from these arrays (header-only Pinocchio, so
no binary interface to the ``pin`` wheel is involved). A leaf module: it imports only
Pinocchio, the extension (for its table of joint codes) and the exceptions.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from lcp_control import _engine
from lcp_control.core.exceptions import UnsupportedRobotError

#: Pinocchio joint models the engine rebuilds, and their codes (the extension's own table).
JOINT_CODES: dict[str, int] = dict(_engine.JOINT_CODES)

_KINEMATIC_FIELDS = ("joint_types", "parents", "axes", "placements", "tip_parent",
                     "tip_placement")


def model_spec(model: pin.Model, tip_id: int) -> dict:
    """Pinocchio ``model`` and its frame ``tip_id`` as arrays, for the engine to rebuild.

    Joint placements (4×4, in the parent joint's frame), joint-frame inertias (mass [kg], lever
    [m], 3×3 rotational inertia [kg·m²] about the centre of mass), axes of unaligned joints,
    armature [kg·m² or kg], gravity [m/s²] and the tip frame's parent joint and placement: the
    compiled model computes the same ABA, kinematics and Jacobians (tested to 1e-12).
    """
    joints = range(1, model.njoints)
    types, axes = [], np.zeros((len(joints), 3))
    for k, j in enumerate(joints):
        joint = model.joints[j]
        kind = joint.shortname()
        if kind not in JOINT_CODES:
            raise UnsupportedRobotError(
                f"joint {model.names[j]!r} of {model.name!r} is a {kind}; the engine simulates "
                f"{sorted(JOINT_CODES)}"
            )
        types.append(JOINT_CODES[kind])
        if "Unaligned" in kind:
            axes[k] = joint.extract().axis
    inertias = np.array([
        [model.inertias[j].mass, *model.inertias[j].lever, *model.inertias[j].inertia.ravel()]
        for j in joints
    ]).reshape(len(joints), 13)
    frame = model.frames[tip_id]
    return {
        "joint_types": types,
        "parents": [int(model.parents[j]) for j in joints],
        "axes": axes,
        "placements": np.array([model.jointPlacements[j].homogeneous for j in joints]),
        "inertias": inertias,
        "armature": np.asarray(model.armature, dtype=float),
        "gravity": np.asarray(model.gravity.linear, dtype=float),
        "tip_parent": int(frame.parentJoint),
        "tip_placement": frame.placement.homogeneous,
    }


def same_kinematics(a: dict, b: dict) -> bool:
    """Whether two :func:`model_spec` dicts describe the same joints, placements and tip frame
    (their masses and inertias may differ): then they have the same X(q) and J(q)."""
    return all(np.array_equal(np.asarray(a[k]), np.asarray(b[k])) for k in _KINEMATIC_FIELDS)
