"""Physical plausibility of the bodies, checked on Pinocchio's own model of the rewritten URDF.

Pinocchio lumps every link fixed to a moving joint's child link into that joint's body
(``model.inertias[j]``, about the joint frame) with its own roll-pitch-yaw convention, so the
bodies checked here are exactly the bodies the dynamics use. Pinocchio accepts, silently, what
no rigid body can be; :func:`check` refuses, for the body of each moving joint ``j``:

* mass 0, unless a body below it carries mass (the massless virtual links that chain revolute
  joints into a multi-axis joint, as in example-robot-data's ``human.urdf``);
* a rotational inertia about the centre of mass ``I_c`` that is not positive definite;
* a mass distribution whose second moment about the centre of mass,
  ``Σ = ∫ r rᵀ dm = ½ tr(I_c) 1 − I_c`` (the top-left block of Pinocchio's pseudo-inertia), is
  not positive semi-definite, i.e. principal moments breaking the triangle inequality
  ``I1 + I2 >= I3`` (within :data:`INERTIA_RTOL` · tr(I_c) for rounding in URDFs).

Negative masses never reach Pinocchio: :mod:`.schema` refuses them.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from lcp_control.model.urdf.messages import Source, listing, quote
from lcp_control.model.urdf.tree import Tree, child_of

#: Relative tolerance on the triangle inequality of principal moments (rounding in URDFs).
INERTIA_RTOL = 1e-3


def build_model(xml: str, source: Source) -> pin.Model:
    """Pinocchio's model of ``xml``; a failure becomes a :class:`RobotDescriptionError`."""
    try:
        return pin.buildModelFromXML(xml)
    except (RuntimeError, ValueError) as exc:
        raise source.error(None, f"Pinocchio could not build a model ({exc})") from None


def check(model: pin.Model, tree: Tree, source: Source) -> None:
    """Refuse bodies of ``model`` no rigid body can have (see the module docstring).

    Args:
        model: Pinocchio's model of the URDF ``tree`` describes (after its rewrites).
        tree: The checked tree, to name links and lines in messages.
        source: The file, for messages.

    Raises:
        RobotDescriptionError: A massless body with nothing massive below it, or a body whose
            inertia is not positive definite or breaks the triangle inequality.
    """
    for name, joint in tree.joints.items():  # document order: the first fault is reported
        if not model.existJointName(name):
            continue  # a fixed joint, or a frozen mimic joint
        j = model.getJointId(name)
        child = child_of(joint)
        fixed = [f.name for f in model.frames
                 if f.type == pin.FrameType.BODY and f.parentJoint == j and f.name != child]
        described = (
            f"link {quote(child)} (moved by {joint.get('type')} joint {quote(name)}"
            + (f", with the links fixed to it {listing(fixed)})" if fixed else ")")
        )
        body = model.inertias[j]
        if body.mass <= 0.0:
            if sum(model.inertias[k].mass for k in model.subtrees[j]) > 0.0:
                continue
            raise source.error(
                tree.links[child], f"{described} has no mass (no <inertial>, or mass 0) and "
                "nothing below it has any; a moving body needs mass > 0"
            )
        inertia = tree.links[child].find("inertial/inertia")
        el = tree.links[child] if inertia is None else inertia
        moments = np.linalg.eigvalsh(body.inertia)
        trace = float(moments.sum())
        if moments[0] <= 1e-10 * trace:
            raise source.error(
                el, f"{described}: inertia about the centre of mass is not positive definite "
                f"(principal moments {_moments(moments)} kg·m²)"
            )
        about_com = pin.Inertia(body.mass, np.zeros(3), body.inertia)
        spread = np.linalg.eigvalsh(about_com.toPseudoInertia().sigma)
        if spread[0] < -0.5 * INERTIA_RTOL * trace:
            raise source.error(
                el, f"{described}: principal moments {_moments(moments)} kg·m² violate the "
                "triangle inequality (I1 + I2 >= I3); no rigid body has this inertia"
            )


def _moments(moments: np.ndarray) -> str:
    return "[" + ", ".join(f"{m:.4g}" for m in moments) + "]"
