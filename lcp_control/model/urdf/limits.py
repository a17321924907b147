"""CAD placeholder limits: ``<limit lower="0" upper="0" effort="0" velocity="0"/>`` means none.

CAD exporters (SolidWorks' ``sw_urdf_exporter`` and others) write this element when the user gave
no limits. Read literally it locks the joint (lower = upper) and allows it no effort and no
speed. lcp-control reads it as "not given": no position limit (the joint is free, its limits
are ±inf [rad or m] as for a joint without limits), no effort limit and no velocity limit
(+inf [N·m or N, rad/s or m/s]). Only all four values at 0 count: a joint with lower = upper and
a non-zero effort or velocity is locked on purpose and stays locked (``lcp_control.paths.placement``
refuses a circle when fewer than 2 degrees of freedom can move).

The cleaned XML keeps the element as the file wrote it; :func:`placeholder_joints` finds the
joints and :func:`release` applies the reading to Pinocchio's model. That model is the one
source of every limit the toolkit uses (``Robot.lower_limits``/``upper_limits`` for the start
pose search of ``lcp_control.paths.placement``, inverse kinematics in
``lcp_control.paths.feasibility``,
the start configuration checks of ``lcp_control.model.validation`` and of the engine), so they all
see the same limits.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
import pinocchio as pin
from lxml import etree

from lcp_control.model.urdf.schema import MOVING_TYPES, numbers

#: The attributes of a placeholder ``<limit>``, each 0 (URDF's default for a missing
#: ``lower``/``upper``, which only a continuous joint may omit).
PLACEHOLDER_ATTRIBUTES = ("lower", "upper", "effort", "velocity")


def placeholder_joints(root: etree._Element) -> tuple[str, ...]:
    """Names of the moving joints of a checked ``root`` whose ``<limit>`` is the placeholder
    (lower = upper = effort = velocity = 0), in document order."""
    found = []
    for joint in root.iterfind("joint"):
        limit = joint.find("limit")
        if joint.get("type") not in MOVING_TYPES or limit is None:
            continue
        if all(numbers(limit, attr, "0") == [0.0] for attr in PLACEHOLDER_ATTRIBUTES):
            found.append(joint.get("name"))
    return tuple(found)


def release(model: pin.Model, joints: Iterable[str]) -> pin.Model:
    """``model`` (changed in place) with the placeholder limits of ``joints`` read as none.

    Position limits become ±inf on joints with nq = nv (revolute, prismatic); a continuous
    joint keeps Pinocchio's bounds on its (cos θ, sin θ), which limit nothing. Effort and
    velocity limits become +inf on every degree of freedom of the joints.
    """
    lower, upper = model.lowerPositionLimit.copy(), model.upperPositionLimit.copy()
    effort, velocity = model.effortLimit.copy(), model.velocityLimit.copy()
    for name in joints:
        joint = model.joints[model.getJointId(name)]
        if joint.nq == joint.nv:
            lower[joint.idx_q : joint.idx_q + joint.nq] = -np.inf
            upper[joint.idx_q : joint.idx_q + joint.nq] = np.inf
        effort[joint.idx_v : joint.idx_v + joint.nv] = np.inf
        velocity[joint.idx_v : joint.idx_v + joint.nv] = np.inf
    model.lowerPositionLimit, model.upperPositionLimit = lower, upper
    model.effortLimit, model.velocityLimit = effort, velocity
    return model
