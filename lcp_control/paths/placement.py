"""Where a circle fits an arm: start pose, controlled axes, plane and radius.

An arm of example-robot-data (or any URDF) comes without a path. :func:`fit_circle` picks a
circle about the tip's start position, grown from zero radius, that the arm can follow: every
point reachable within the joint limits (:func:`lcp_control.paths.feasibility.reach`, the core of
``check_reachable``) and no motor asked for more than its voltage limit by perfect tracking
(:func:`lcp_control.paths.feasibility.required_voltage`, the core of ``check_feasible``). Candidates
are tried in this order and the first that passes wins:

* radius: the one given, else 5 cm, then 2 cm and 1 cm (a circle keeps its size as long as
  possible);
* start pose: the one given, else the arm's ready pose (:data:`READY_POSES`), else the
  best-conditioned of a few poses about the middle of the joint limits (the pose
  ``arm_setup`` has always used), then up to five more poses, inside the limits by 5 % of each
  joint's range, in decreasing order of σ_k(J), the k-th singular value of the task Jacobian;
* plane: the one given, else ``xy``, ``xz``, ``yz`` (with two controlled axes: their plane).

Controlled axes: the ones given, else the robot's own when J(q₀) has full rank on them, else
(fewer degrees of freedom than task axes, or a planar arm) the k = rank J(q₀) axes whose rows
of J(q₀) span the motion best: the subset with the largest smallest singular value.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from lcp_control.core.exceptions import TrajectoryError
from lcp_control.model.motors import MotorSet
from lcp_control.model.plant import ElectricPlant
from lcp_control.model.robot import AXES, RANK_TOLERANCE, Robot, frames_moving_in, jacobian_rank
from lcp_control.model.validation import check_axes, check_configuration, check_number, check_plane
from lcp_control.paths.curves import Circle
from lcp_control.paths.feasibility import reach, required_voltage

#: Start poses of example-robot-data arms: away from singularities and joint limits.
READY_POSES: dict[str, tuple[float, ...]] = {
    "ur3": (0.0, -1.0, 1.5, -0.5, 1.57, 0.0),
    "ur5": (0.0, -1.0, 1.5, -0.5, 1.57, 0.0),
    "ur10": (0.0, -1.0, 1.5, -0.5, 1.57, 0.0),
    "panda": (0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785),
}
#: Radii [m] tried when none is given, largest first.
RADII = (0.05, 0.02, 0.01)
#: Planes tried for a three-axis task when none is given.
TASK_PLANES = ("xy", "xz", "yz")
#: Offsets [rad; ×0.1 m on prismatic joints] from the middle of the limits, and how many poses
#: beyond the default one are tried.
_OFFSETS = (0.3, 0.6, 0.9, 1.2)
_EXTRA_POSES = 5
#: Largest distance [m] from the path to the arm's reach that still counts as on the path.
REACH_TOLERANCE = 1e-4


@dataclass(frozen=True)
class Attempt:
    """One candidate circle and why it failed (``failure`` is None for the one chosen)."""

    pose: str
    q0: tuple[float, ...]
    axes: str
    plane: str
    radius: float
    failure: str | None

    def describe(self) -> str:
        outcome = self.failure or "fits"
        return (f"{self.pose}, axes {self.axes}, {self.plane} plane, r = {self.radius * 1e3:g} mm: "
                f"{outcome}")


@dataclass(frozen=True)
class Placement:
    """The circle chosen for an arm.

    Attributes:
        robot: The robot with the controlled axes (same model as the one given).
        q0: Start configuration (nq,); the circle grows about the tip's position there.
        pose: How ``q0`` was chosen ("given", "ready pose", "middle of the limits + 0.6", ...).
        axes: Controlled task axes, e.g. ``"xyz"`` or ``"xz"``.
        plane: Plane of the circle.
        radius: Radius [m].
        attempts: Every candidate tried, in order; the last one is the chosen one.
    """

    robot: Robot
    q0: np.ndarray
    pose: str
    axes: str
    plane: str
    radius: float
    attempts: tuple[Attempt, ...]

    @property
    def searched(self) -> bool:
        """True when the first candidate did not fit and another one was chosen."""
        return len(self.attempts) > 1

    def describe(self) -> dict:
        """A JSON-ready record of the choice and of every candidate that failed."""
        return {
            "pose": self.pose, "q0": self.q0.tolist(), "axes": self.axes, "plane": self.plane,
            "radius": self.radius, "searched": self.searched,
            "rejected": [a.describe() for a in self.attempts[:-1]],
        }

    def __str__(self) -> str:
        text = (f"start pose: {self.pose}, q0 = {np.round(self.q0, 3).tolist()}; controlled axes "
                f"{self.axes}; circle of {self.radius * 1e3:g} mm in the {self.plane} plane")
        if self.searched:
            text += f" (candidate {len(self.attempts)}; the first did not fit: " \
                    f"{self.attempts[0].failure})"
        return text


def fit_circle(
    robot: Robot,
    motors: MotorSet,
    *,
    period: float,
    ramp: float,
    duration: float,
    dt: float,
    q0: np.ndarray | None = None,
    axes: str | None = None,
    plane: str | None = None,
    radius: float | None = None,
) -> Placement:
    """The first candidate circle that ``robot`` can follow with ``motors`` (module docstring).

    Args:
        robot: The arm; its model and tip are kept, its task axes only when they are usable.
        motors: One motor per degree of freedom (the feasibility check's voltage limits).
        period, ramp, duration, dt: The circle's period, speed/radius ramp, the run's length
            and the step of the voltage check [s].
        q0, axes, plane, radius: Explicit choices, honoured and checked; None searches.

    Raises:
        ParameterError: an explicit value is malformed or does not suit the robot.
        TrajectoryError: no candidate fits; the message lists each one and why it failed.
    """
    if robot.nv < 2:
        raise TrajectoryError(
            f"{robot.name!r} has {robot.nv} degree of freedom: a circle needs at least 2"
        )
    frozen, frozen_dofs = _frozen_joints(robot)
    if robot.nv - frozen_dofs < 2:
        raise TrajectoryError(
            f"joints {frozen} of {robot.name!r} have equal lower and upper limits: fewer than "
            f"2 degrees of freedom can move, and a circle needs 2"
        )
    if axes is not None:
        axes = check_axes("axes", axes, robot)
    if radius is not None:
        radius = check_number("radius", radius)
    poses = ([("given", check_configuration("q0", q0, robot))] if q0 is not None
             else _candidate_poses(_with_axes(robot, axes) if axes else robot))
    if plane is not None:
        check_plane("plane", plane, axes or "xyz")
    if axes is None and all(len(_usable_axes(robot, q)) < 2 for _, q in poses):
        working = frames_moving_in(robot.model, 2)
        hint = (f"tips that do: {working} (tip=...)" if working else
                "no link or operational frame of its chain does, nor any body's centre of mass "
                "(they lie on the joints' axes): add a link fixed off them to the URDF")
        raise TrajectoryError(
            f"the tip frame {robot.tip!r} of {robot.name!r} moves in fewer than 2 directions "
            f"at every candidate start pose (rank J(q) ≤ 1): a circle needs 2; {hint}"
        )
    robots: dict[str, Robot] = {}
    attempts: list[Attempt] = []
    for r in (RADII if radius is None else (radius,)):
        for label, q in poses:
            chosen_axes = axes or _usable_axes(robot, q)
            if chosen_axes not in robots:
                robots[chosen_axes] = _with_axes(robot, chosen_axes)
            task_robot = robots[chosen_axes]
            for p in _planes(chosen_axes, plane):
                if set(p) <= set(chosen_axes):
                    failure = _failure(task_robot, motors, q, p, r, period, ramp, duration, dt)
                else:
                    failure = f"the arm moves its tip only along {chosen_axes} from here"
                attempts.append(Attempt(label, tuple(q.tolist()), chosen_axes, p, r, failure))
                if failure is None:
                    return Placement(task_robot, q, label, chosen_axes, p, r, tuple(attempts))
    lines = "\n  ".join(a.describe() for a in attempts)
    count = f"{len(attempts)} candidate" + ("s" if len(attempts) != 1 else "")
    raise TrajectoryError(
        f"no circle fits {robot.name!r}: {count} tried (start pose, axes, "
        f"plane, radius: what failed):\n  {lines}\n"
        f"give a start pose (q0), a smaller radius or another plane"
    )


def _frozen_joints(robot: Robot) -> tuple[list[str], int]:
    """Joints whose lower and upper limits are equal (they cannot move within them), and how
    many degrees of freedom they hold. The limits are the model's: a URDF's CAD placeholder
    (lower = upper = effort = velocity = 0) is already read there as no limit
    (:mod:`lcp_control.model.urdf.limits`), so only joints locked on purpose count."""
    lo, hi = robot.model.lowerPositionLimit, robot.model.upperPositionLimit
    names, dofs = [], 0
    for j in range(1, robot.model.njoints):
        joint = robot.model.joints[j]
        rows = slice(joint.idx_q, joint.idx_q + joint.nq)
        if joint.nq == joint.nv and np.all(lo[rows] == hi[rows]):
            names.append(robot.model.names[j])
            dofs += joint.nv
    return names, dofs


def _failure(robot: Robot, motors: MotorSet, q0: np.ndarray, plane: str, radius: float,
             period: float, ramp: float, duration: float, dt: float) -> str | None:
    """Why the circle cannot be followed from ``q0`` (briefly), or None when it can."""
    circle = Circle(robot.tip_position(q0), radius, period, plane, ramp, grow=True)
    worst, when = reach(robot, circle, q0, duration, stop_above=REACH_TOLERANCE)
    if worst > REACH_TOLERANCE:
        return f"out of reach from t = {when:.2f} s ({worst * 1e3:.1f} mm there)"
    needed = required_voltage(ElectricPlant(robot, motors), circle, q0, duration, dt)
    if needed.path_error > 10 * REACH_TOLERANCE:
        return (f"the joints cannot keep up: {needed.path_error * 1e3:.1f} mm behind the path "
                f"(near a singularity)")
    excess = needed.first_excess()
    if excess is not None:
        k, j = excess
        peak = float(np.max(np.abs(needed.voltage[:, j])))
        return (f"joint {robot.dof_names[j]!r} would need up to {peak:.1f} V (limit "
                f"±{needed.v_max[j]:g} V), first beyond it at t = {needed.t[k]:.2f} s")
    return None


def _planes(axes: str, plane: str | None) -> tuple[str, ...]:
    if plane is not None:
        return (plane,)
    if len(axes) == 2:
        return (axes,)
    return TASK_PLANES


def _with_axes(robot: Robot, axes: str) -> Robot:
    if "".join(AXES[i] for i in robot.task_axes) == axes:
        return robot
    return Robot(robot.model, robot.tip, axes=axes, description=robot.description,
                 source=robot.source)


def _sigma(robot: Robot, q: np.ndarray) -> float:
    """σ_k of the task Jacobian at q, k = min(nv, task axes): how well the arm moves there."""
    jac = robot.task_jacobian(q)[robot.task_axes]
    values = np.linalg.svd(jac, compute_uv=False)
    return float(values[min(robot.nv, robot.task_dim) - 1])


def _usable_axes(robot: Robot, q: np.ndarray) -> str:
    """The robot's task axes when J(q) has full rank on them, else the best-spanned subset."""
    own = "".join(AXES[i] for i in robot.task_axes)
    full = robot.task_jacobian(q)
    values = np.linalg.svd(full, compute_uv=False)
    scale = max(float(values[0]), 1e-12)
    own_values = np.linalg.svd(full[robot.task_axes], compute_uv=False)
    if robot.task_dim <= robot.nv and own_values[robot.task_dim - 1] > RANK_TOLERANCE * scale:
        return own
    rank = max(jacobian_rank(full), 1)
    best, best_sigma = own, -1.0
    for subset in itertools.combinations(range(3), rank):
        sigma = float(np.linalg.svd(full[list(subset)], compute_uv=False)[-1])
        if sigma > best_sigma + 1e-12:
            best, best_sigma = "".join(AXES[i] for i in subset), sigma
    return best


def _offset_pose(robot: Robot, middle: np.ndarray, step: np.ndarray, lo: np.ndarray,
                 hi: np.ndarray) -> np.ndarray:
    step = step * np.where(robot.prismatic, 0.1, 1.0)
    return np.clip(pin.integrate(robot.model, middle, step), lo, hi)


def _default_pose(robot: Robot) -> tuple[str, np.ndarray]:
    """The middle of the joint limits, or that pose with every joint turned by 0.3, 0.6, 0.9
    or 1.2 rad (or 0.1× that in m) within its limits, whichever has the largest σ_k (the middle
    of the limits is often the stretched-out, singular pose)."""
    lo, hi = robot.lower_limits, robot.upper_limits
    middle = robot.middle()
    best, best_sigma, label = middle, -1.0, "middle of the limits"
    for offset in (0.0, *_OFFSETS):
        q = _offset_pose(robot, middle, np.full(robot.nv, offset), lo, hi)
        sigma = _sigma(robot, q)
        if sigma > best_sigma + 1e-3:
            best, best_sigma = q, sigma
            label = "middle of the limits" + (f" + {offset:g} rad" if offset else "")
    return label, best


def _scalar_coordinates(robot: Robot) -> np.ndarray:
    """Mask over q: True for coordinates of joints with nq = nv (an angle or a length)."""
    mask = np.zeros(robot.nq, dtype=bool)
    for j in range(1, robot.model.njoints):
        joint = robot.model.joints[j]
        if joint.nq == joint.nv:
            mask[joint.idx_q : joint.idx_q + joint.nq] = True
    return mask


def _candidate_poses(robot: Robot) -> list[tuple[str, np.ndarray]]:
    """The default start pose, then up to :data:`_EXTRA_POSES` others inside the limits."""
    ready = READY_POSES.get(robot.name)
    if ready is not None and len(ready) == robot.nq:
        first = ("ready pose", np.asarray(ready, dtype=float))
    else:
        first = _default_pose(robot)
    lo, hi = robot.lower_limits, robot.upper_limits
    # 5 % inside each finite range; a continuous joint's (cos θ, sin θ) is left unclipped
    span = np.where(np.isfinite(hi - lo) & _scalar_coordinates(robot), hi - lo, 0.0)
    inner_lo = np.where(span > 0, lo + 0.05 * span, lo)
    inner_hi = np.where(span > 0, hi - 0.05 * span, hi)
    middle = robot.middle()
    alternating = np.where(np.arange(robot.nv) % 2 == 0, 1.0, -1.0)
    others = []
    for offset in _OFFSETS:
        for signs, name in ((1.0, "+"), (-1.0, "−"), (alternating, "±")):
            q = _offset_pose(robot, middle, offset * signs * np.ones(robot.nv), inner_lo, inner_hi)
            others.append((f"middle of the limits {name} {offset:g} rad", q))
    others.sort(key=lambda item: -_sigma(robot, item[1]))
    poses = [first]
    for label, q in others:
        if len(poses) > _EXTRA_POSES:
            break
        if all(np.linalg.norm(pin.difference(robot.model, p, q)) > 0.05 for _, p in poses):
            poses.append((label, q))
    return poses
