"""Checks of given values, each raising :class:`ParameterError` naming the field, the value
and what was expected.

One definition per kind of value, shared by :mod:`lcp_control.choices` (a whole
:class:`~lcp_control.experiment.definition.Experiment`), :mod:`lcp_control.paths.placement` (the
explicit start pose, axes, plane and radius of an arm's circle), :mod:`lcp_control.sim.sensing`
(sensor models,
sampling) and the controllers (gains, λ, β, bounds): a number in a range, a whole number, a
vector of joint values, a configuration inside the joint limits, task axes the arm can serve, a
circle's plane.
"""

from __future__ import annotations

import math
from numbers import Integral, Real

import numpy as np
import pinocchio as pin

from lcp_control.core.exceptions import ParameterError
from lcp_control.core.numbers import parse_number  # noqa: F401 (re-exported)
from lcp_control.model.robot import AXES, PLANES, Robot, parse_axes


def check_number(field: str, value: object, *, low: float | None = 0.0, strict: bool = True,
                 allow_inf: bool = False) -> float:
    """``value`` as a float: a real number (not a bool) above ``low``, or at least ``low`` when
    ``strict`` is False, or of any sign when ``low`` is None; finite, unless ``allow_inf`` (then
    ±∞ pass when they satisfy the bound, e.g. ∞ > 0). NaN never passes.

    Units are the field's own; the message names the field, the value given and the range
    expected, e.g. ``gamma=0.0: expected a finite number > 0``.
    """
    ok = (isinstance(value, Real) and not isinstance(value, bool) and not math.isnan(value)
          and (allow_inf or math.isfinite(value)))
    if ok and low is not None:
        ok = value > low if strict else value >= low
    if not ok:
        bound = "" if low is None else f" > {low:g}" if strict else f" ≥ {low:g}"
        expected = f"a number{bound} (∞ allowed)" if allow_inf else f"a finite number{bound}"
        raise ParameterError(f"{field}={value!r}: expected {expected}")
    return float(value)


def check_whole(field: str, value: object, *, low: int = 0) -> int:
    """``value`` as an int: a whole number ≥ ``low`` (not a bool)."""
    if isinstance(value, bool) or not isinstance(value, Integral) or value < low:
        raise ParameterError(f"{field}={value!r}: expected a whole number ≥ {low}")
    return int(value)


def check_vector(field: str, value: object, size: int, what: str) -> np.ndarray:
    """``value`` as a vector of ``size`` finite numbers; ``what`` says what it stands for."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        arr = None
    if arr is None or arr.shape != (size,):
        count = "" if arr is None else f" ({arr.size} given)"
        raise ParameterError(f"{field}={value!r}: expected {size} numbers{count}, {what}")
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"{field}={arr.tolist()}: expected finite numbers, {what}")
    return arr


def check_joint_vector(field: str, value: object, robot: Robot, what: str) -> np.ndarray:
    """``value`` as a finite vector of size nq (configuration coordinates of ``robot``)."""
    return check_vector(
        field, value, robot.nq,
        f"{what}: nq = {robot.nq} for {robot.name!r} (joints {robot.joint_names})",
    )


def check_configuration(field: str, value: object, robot: Robot) -> np.ndarray:
    """A start configuration: nq finite entries, unit-norm continuous joints, inside the limits."""
    q = check_joint_vector(field, value, robot, "the start configuration")
    if not pin.isNormalized(robot.model, q, 1e-9):
        raise ParameterError(
            f"{field}={q.tolist()}: a continuous joint's (cos θ, sin θ) pair must have unit norm"
        )
    lo, hi = robot.lower_limits, robot.upper_limits
    outside = np.flatnonzero((q < lo - 1e-9) | (q > hi + 1e-9))
    if outside.size:
        i = int(outside[0])
        raise ParameterError(
            f"{field}[{i}] = {q[i]:g} is outside the limits [{lo[i]:g}, {hi[i]:g}] of joint "
            f"{_joint_of_coordinate(robot, i)!r}"
        )
    return q


def check_axes(field: str, axes: object, robot: Robot) -> str:
    """Task axes the arm can serve: valid letters, no more of them than degrees of freedom."""
    if not isinstance(axes, str):
        raise ParameterError(f"{field}={axes!r}: expected letters among 'x', 'y', 'z'")
    try:
        indices = parse_axes(axes)
    except ParameterError as exc:
        raise ParameterError(f"{field}: {exc}") from None
    if len(indices) > robot.nv:
        raise ParameterError(
            f"{field}={axes!r} asks for {len(indices)} task coordinates, but {robot.name!r} has "
            f"{robot.nv} degrees of freedom: control at most {robot.nv} axes"
        )
    return "".join(AXES[i] for i in indices)


def check_plane(field: str, plane: object, axes: str) -> str:
    """A circle's plane: one of :data:`lcp_control.model.robot.PLANES` (the planes the paths
    are drawn in), spanned by two of the controlled ``axes``."""
    if not isinstance(plane, str) or plane not in PLANES:
        raise ParameterError(f"{field}={plane!r}: expected one of {list(PLANES)}")
    loose = sorted(set(plane) - set(axes))
    if loose:
        raise ParameterError(
            f"{field}={plane!r} moves the tip along {loose}, which the controller does not "
            f"control (axes={axes!r}): put the circle in a plane of the controlled axes"
        )
    return plane


def _joint_of_coordinate(robot: Robot, index: int) -> str:
    model = robot.model
    for j in range(1, model.njoints):
        joint = model.joints[j]
        if joint.idx_q <= index < joint.idx_q + joint.nq:
            return model.names[j]
    return str(index)
