"""A serial arm: a Pinocchio model plus the task frame whose position the controller tracks.

The robot knows rigid-body kinematics and dynamics only. Motors are added by
:class:`lcp_control.model.plant.ElectricPlant`; controllers never see this class's dynamics.

Frames: positions and Jacobians are expressed in the world frame of the URDF root
(``LOCAL_WORLD_ALIGNED`` in Pinocchio's terms), in metres.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pinocchio as pin

from lcp_control.core.exceptions import (
    FrameNotFoundError,
    ParameterError,
    RobotDescriptionWarning,
    TipFrameError,
)
from lcp_control.core.linalg import damped_solve
from lcp_control.model.urdf import UrdfDescription

AXES = "xyz"
#: Planes of a planar curve, by the letters of its two world axes, and those axes' indices
#: (0 = x, 1 = y, 2 = z): the curve's first direction e₁ along the first letter, e₂ along the
#: second. The one list of planes:
#: :func:`~lcp_control.model.validation.check_plane` checks against it.
PLANES: dict[str, tuple[int, int]] = {
    "xy": (0, 1), "yz": (1, 2), "xz": (0, 2), "yx": (1, 0), "zy": (2, 1), "zx": (2, 0),
}
#: Singular values of a Jacobian below this fraction of its largest one count as zero (rank).
RANK_TOLERANCE = 1e-6
#: Suffix of the frame the toolkit adds at a body's centre of mass on request: ``"<link>_com"``.
COM_SUFFIX = "_com"
#: Configurations about the middle of the limits (seeded) at which a point's directions of
#: motion are counted (the rank of its Jacobian almost everywhere), and the probe points'
#: distance [m] from a joint's origin along each axis of its frame.
_RANK_SAMPLES = 3
_PROBE = 0.1
_PRISMATIC_JOINTS = ("JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned")


class Robot:
    """Rigid-body model of a fixed-base arm and its task (tip) frame.

    Attributes:
        model: Pinocchio model (rigid bodies only; armature is zero here).
        data: Pinocchio data owned by this robot (kinematics queries write into it).
        tip: Name of the task frame.
        tip_id: Pinocchio index of the task frame.
        task_axes: Indices (0=x, 1=y, 2=z) of the controlled task coordinates.
        description: The checked URDF the model was built from, or ``None``.
        source: What it was loaded from, as :func:`~lcp_control.model.loading.load_robot` was given
            it (``"scara"``, an example-robot-data name or a URDF path), or ``None``.
    """

    def __init__(
        self,
        model: pin.Model,
        tip: str,
        *,
        axes: str = AXES,
        description: UrdfDescription | None = None,
        source: str | None = None,
    ) -> None:
        self.model = model
        self.data = model.createData()
        self.description = description
        self.source = source
        self.tip = tip
        self.tip_id = find_frame(model, tip)
        self.task_axes = parse_axes(axes)

    # --- sizes and names -------------------------------------------------------------------
    @property
    def name(self) -> str:
        return self.model.name

    @property
    def nq(self) -> int:
        """Size of the configuration vector q."""
        return self.model.nq

    @property
    def nv(self) -> int:
        """Number of degrees of freedom (size of q̇, of the torques and of the motor currents)."""
        return self.model.nv

    @property
    def task_index(self) -> slice | np.ndarray:
        """Rows of the task axes in a 3-vector: a slice when contiguous ("xyz", "xy", "yz")."""
        axes = self.task_axes
        if np.all(np.diff(axes) == 1):
            return slice(int(axes[0]), int(axes[-1]) + 1)
        return axes

    @property
    def task_dim(self) -> int:
        """Number of controlled task coordinates (3 for a full position task)."""
        return len(self.task_axes)

    @property
    def joint_names(self) -> list[str]:
        """Names of the moving joints, in the order of q̇."""
        return [self.model.names[j] for j in range(1, self.model.njoints)]

    @property
    def dof_names(self) -> list[str]:
        """One name per degree of freedom (joint name, suffixed when a joint has several)."""
        names = []
        for j in range(1, self.model.njoints):
            nv = self.model.joints[j].nv
            base = self.model.names[j]
            names += [base] if nv == 1 else [f"{base}[{k}]" for k in range(nv)]
        return names

    @property
    def prismatic(self) -> np.ndarray:
        """Boolean mask over the degrees of freedom: True where the joint is prismatic."""
        mask = np.zeros(self.nv, dtype=bool)
        for j in range(1, self.model.njoints):
            joint = self.model.joints[j]
            if joint.shortname() in _PRISMATIC_JOINTS:
                mask[joint.idx_v : joint.idx_v + joint.nv] = True
        return mask

    def neutral(self) -> np.ndarray:
        """Neutral configuration (zeros for revolute/prismatic joints, cos=1 for continuous)."""
        return pin.neutral(self.model)

    def middle(self) -> np.ndarray:
        """Middle of the joint limits (see :func:`middle_configuration`)."""
        return middle_configuration(self.model)

    # --- kinematics ------------------------------------------------------------------------
    def tip_position(self, q: np.ndarray) -> np.ndarray:
        """Task position X(q) ∈ R³ of the tip frame in the world frame [m]."""
        pin.framesForwardKinematics(self.model, self.data, q)
        return self.data.oMf[self.tip_id].translation.copy()

    def task_jacobian(self, q: np.ndarray) -> np.ndarray:
        """Position Jacobian J(q) ∈ R^{3×nv} of the tip, world-aligned: Ẋ = J(q) q̇ (eq. 3)."""
        jac = pin.computeFrameJacobian(
            self.model, self.data, q, self.tip_id, pin.LOCAL_WORLD_ALIGNED
        )
        return jac[:3].copy()

    def kinematics(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(X(q), J(q)) computed with one forward-kinematics pass."""
        jac = pin.computeFrameJacobian(
            self.model, self.data, q, self.tip_id, pin.LOCAL_WORLD_ALIGNED
        )
        pin.updateFramePlacement(self.model, self.data, self.tip_id)
        return self.data.oMf[self.tip_id].translation.copy(), jac[:3].copy()

    def inverse_kinematics(
        self,
        target: np.ndarray,
        q_guess: np.ndarray | None = None,
        *,
        iterations: int = 200,
        tolerance: float = 1e-10,
        damping: float = 1e-6,
    ) -> tuple[np.ndarray, float]:
        """Configuration placing the tip's task axes at ``target``, by damped Gauss–Newton.

        Joint limits are respected by clamping each iterate, and a step is halved until it
        reduces the distance (so the iteration never walks away from the closest point).
        ``damping`` is δ² of the damped step Jᵀ(JJᵀ + δ²I)⁻¹ e [m²].
        Returns (q, residual) with residual the remaining distance [m] on the task axes: a
        reachable point gives ≈ 0, an unreachable one the distance from the closest point
        found.
        """
        target = np.asarray(target, dtype=float)
        q = self.neutral() if q_guess is None else np.asarray(q_guess, dtype=float).copy()
        lo, hi = self.lower_limits, self.upper_limits
        rows = self.task_axes
        residual = np.inf
        goal = target[rows] if target.size == 3 else target

        def distance(q: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
            x, jac = self.kinematics(q)
            err = goal - x[rows]
            return float(np.linalg.norm(err)), err, jac[rows]

        residual, err, j = distance(q)
        for _ in range(iterations):
            if residual < tolerance:
                break
            step, _ = damped_solve(j, err, math.sqrt(damping))  # Jᵀ(JJᵀ + δ²I)⁻¹ err
            for _ in range(30):  # backtracking: accept the first step that gets closer
                trial = np.clip(pin.integrate(self.model, q, step), lo, hi)
                trial_residual, trial_err, trial_j = distance(trial)
                if trial_residual < residual:
                    break
                step *= 0.5
            else:
                break  # no step gets closer: q is the closest point found
            q, residual, err, j = trial, trial_residual, trial_err, trial_j
        return q, residual

    # --- dynamics --------------------------------------------------------------------------
    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Joint-space inertia D(q) [kg·m², kg] by CRBA (full symmetric matrix)."""
        return joint_mass_matrix(self.model, self.data, q)

    def bias_forces(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """C(q, q̇) q̇ + G(q) [N·m, N] by RNEA with zero acceleration."""
        return pin.nonLinearEffects(self.model, self.data, q, v).copy()

    def with_payload(self, mass: float) -> Robot:
        """A copy carrying a point mass ``mass`` [kg] at the tip frame's origin: the inertia of
        the tip frame's parent body gains m at that point (no rotational inertia of its own)."""
        if isinstance(mass, bool) or not np.isfinite(mass) or mass < 0:
            raise ParameterError(f"payload={mass!r}: expected a finite mass ≥ 0 [kg]")
        model = pin.Model(self.model)
        frame = model.frames[self.tip_id]
        point = pin.Inertia(float(mass), frame.placement.translation, np.zeros((3, 3)))
        model.inertias[frame.parentJoint] = model.inertias[frame.parentJoint] + point
        axes = "".join(AXES[a] for a in self.task_axes)
        return Robot(model, self.tip, axes=axes, description=self.description,
                     source=self.source)

    def with_link_errors(self, error: float) -> Robot:
        """A copy whose link lengths are off by ±``error`` (relative), alternating in sign from
        link to link: the translations of the joint placements after the first, then the tip
        frame's placement, scaled by 1 + error, 1 − error, 1 + error, ... This rotates J, not
        only scales it (a nominal model with wrong kinematics)."""
        if isinstance(error, bool) or not np.isfinite(error) or not -1.0 < error < 1.0:
            raise ParameterError(f"link error={error!r}: expected a relative error in (−1, 1)")
        model = pin.Model(self.model)
        sign = 1.0
        for j in range(2, model.njoints):
            placement = model.jointPlacements[j]
            model.jointPlacements[j] = pin.SE3(placement.rotation,
                                               placement.translation * (1.0 + sign * error))
            sign = -sign
        frame = model.frames[self.tip_id]
        frame.placement = pin.SE3(frame.placement.rotation,
                                  frame.placement.translation * (1.0 + sign * error))
        model.frames[self.tip_id] = frame
        axes = "".join(AXES[a] for a in self.task_axes)
        return Robot(model, self.tip, axes=axes, description=self.description,
                     source=self.source)

    # --- limits ----------------------------------------------------------------------------
    @property
    def lower_limits(self) -> np.ndarray:
        """Lower position limits (size nq); -inf where a joint has none."""
        return np.asarray(self.model.lowerPositionLimit, dtype=float).copy()

    @property
    def upper_limits(self) -> np.ndarray:
        """Upper position limits (size nq); +inf where a joint has none."""
        return np.asarray(self.model.upperPositionLimit, dtype=float).copy()

    def __repr__(self) -> str:
        return (
            f"Robot({self.name!r}, nq={self.nq}, nv={self.nv}, tip={self.tip!r}, "
            f"axes={''.join(AXES[i] for i in self.task_axes)!r})"
        )


def joint_mass_matrix(model: pin.Model, data: pin.Data, q: np.ndarray) -> np.ndarray:
    """D(q) (+ the model's armature) by CRBA, as a full symmetric matrix.

    ``pin.crba`` fills only the upper triangle.
    """
    mass = pin.crba(model, data, q)
    return np.triu(mass) + np.triu(mass, 1).T


def middle_configuration(model: pin.Model) -> np.ndarray:
    """The middle of each joint's limits where that is a configuration, neutral elsewhere.

    Joints with nq = nv and finite limits (revolute, prismatic) take the midpoint. A continuous
    joint stores (cos θ, sin θ) with limits ±1.01 whose midpoint (0, 0) is no configuration: it
    keeps its neutral value (θ = 0), as do joints without finite limits.
    """
    q = pin.neutral(model)
    lo, hi = model.lowerPositionLimit, model.upperPositionLimit
    for j in range(1, model.njoints):
        joint = model.joints[j]
        if joint.nq != joint.nv:
            continue
        rows = slice(joint.idx_q, joint.idx_q + joint.nq)
        finite = np.isfinite(lo[rows]) & np.isfinite(hi[rows])
        low, high = np.where(finite, lo[rows], 0.0), np.where(finite, hi[rows], 0.0)
        q[rows] = np.where(finite, 0.5 * (low + high), q[rows])
    return q


def parse_axes(axes: str | Sequence[int]) -> np.ndarray:
    """Task axes as indices: ``"xy"`` → [0, 1]. Raises ParameterError on anything else."""
    if isinstance(axes, str):
        if not axes or any(a not in AXES for a in axes) or len(set(axes)) != len(axes):
            raise ParameterError(
                f"axes={axes!r}: expected distinct letters among 'x', 'y', 'z' (e.g. 'xyz', 'xy')"
            )
        return np.array(sorted(AXES.index(a) for a in axes), dtype=int)
    idx = sorted(int(a) for a in axes)
    if not idx or len(set(idx)) != len(idx) or idx[0] < 0 or idx[-1] > 2:
        raise ParameterError(f"axes={axes!r}: expected distinct indices among 0, 1, 2")
    return np.array(idx, dtype=int)


def find_frame(model: pin.Model, name: str) -> int:
    """Index of the frame called ``name``; a body frame wins when a joint shares its name.

    Pinocchio's ``getFrameId`` returns ``model.nframes`` for an unknown name and raises on a
    name shared by a joint and a link; this function does neither.
    """
    matches = [i for i, f in enumerate(model.frames) if f.name == name]
    if not matches:
        raise FrameNotFoundError(name, {f.name for f in model.frames})
    bodies = [i for i in matches if model.frames[i].type == pin.FrameType.BODY]
    return (bodies or matches)[-1]


def default_tip(model: pin.Model) -> str:
    """The natural end-effector: the last frame of the deepest kinematic chain.

    Depth counts moving joints from the root to the frame's parent joint; among the frames
    attached at the deepest level, the one defined last in the URDF (the outermost link) wins.
    """
    depth = [0] * model.njoints
    for j in range(1, model.njoints):
        depth[j] = depth[model.parents[j]] + 1
    best, best_key = None, (-1, -1)
    for i, frame in enumerate(model.frames):
        if frame.type not in (pin.FrameType.BODY, pin.FrameType.FIXED_JOINT):
            continue
        key = (depth[frame.parentJoint], i)
        if key > best_key:
            best, best_key = frame.name, key
    if best is None:
        raise FrameNotFoundError("<end-effector>", {f.name for f in model.frames})
    return best


def point_jacobian(
    model: pin.Model, data: pin.Data, q: np.ndarray, joint: int, point: np.ndarray
) -> np.ndarray:
    """Position Jacobian (3×nv, world-aligned) at ``q`` of a point moving with ``joint``, given
    by its coordinates ``point`` [m] in the joint's frame: J_p = J_v − [R p]× J_ω, in m/rad
    (revolute) or m/m (prismatic) per column."""
    pin.computeJointJacobians(model, data, q)
    # (6, nv) also for nv = 1, which Pinocchio's binding hands back as a vector of 6
    jac = np.reshape(pin.getJointJacobian(model, data, joint, pin.LOCAL_WORLD_ALIGNED),
                     (6, model.nv))
    return jac[:3] - pin.skew(data.oMi[joint].rotation @ point) @ jac[3:]


def jacobian_rank(jac: np.ndarray) -> int:
    """Rank of ``jac``: singular values above :data:`RANK_TOLERANCE` times the largest one."""
    values = np.linalg.svd(jac, compute_uv=False)
    scale = max(float(values[0]), 1e-12) if values.size else 1.0
    return int(np.sum(values > RANK_TOLERANCE * scale))


def com_link(model: pin.Model, name: str) -> str | None:
    """``link`` when ``name`` is ``"<link>_com"`` (:data:`COM_SUFFIX`), no frame of ``model`` is
    called ``name`` and ``link`` is a link moved by a joint; else None."""
    link = name[: -len(COM_SUFFIX)]
    if not name.endswith(COM_SUFFIX) or any(f.name == name for f in model.frames):
        return None
    bodies = [f for f in model.frames if f.name == link and f.type == pin.FrameType.BODY]
    return link if bodies and bodies[-1].parentJoint > 0 else None


def add_com_frame(model: pin.Model, link: str) -> str:
    """Add to ``model`` (unless present) the frame ``"<link>_com"`` at the centre of mass of the
    rigid body that carries ``link``: the body of its parent joint, with every link fixed to it
    (and locked beneath it), as ``model.inertias`` holds it. Returns the frame's name."""
    name = link + COM_SUFFIX
    if not any(f.name == name for f in model.frames):
        link_id = find_frame(model, link)
        joint = model.frames[link_id].parentJoint
        centre = pin.SE3(np.eye(3), model.inertias[joint].lever)
        model.addFrame(pin.Frame(name, joint, link_id, centre, pin.FrameType.OP_FRAME))
    return name


def task_tip(model: pin.Model, tip: str, *, given: bool) -> str:
    """The task frame for ``tip``: ``tip`` itself unless it lies on its last joint's axis and
    loses a direction of motion there while another frame of that joint's body does not.

    A point on the axis of the joint j carrying it does not move with j: the column of j in its
    Jacobian is zero. That costs nothing when the other joints give it as many directions of
    motion (the rank of its Jacobian almost everywhere) as a point off the axis has:
    UR5's ``tool0`` lies on its wrist's axis and moves in 3 directions either way, so it stays.
    When it loses one (a double pendulum's ``link2``, on its second joint's axis, moves in 1
    direction, a point off the axis in 2), the frames that would work are those moving with j
    in as many directions as a point off the axis: the link and operational frames of j's body
    defined after ``tip`` in the model, those defined before it (nearest first), and the
    body's centre of mass ``"<link>_com"`` (:func:`add_com_frame`). A default tip (``given``
    False) becomes the first of them, with one
    :class:`~lcp_control.core.exceptions.RobotDescriptionWarning` naming it; with none, ``tip``
    stays (and :func:`lcp_control.paths.placement.fit_circle` says why it cannot trace a circle).

    Raises:
        TipFrameError: ``tip`` was given and loses a direction that other frames of its body
            keep; the message names the joint and lists those frames.
    """
    tip_id = find_frame(model, tip)
    joint = model.frames[tip_id].parentJoint
    if joint == 0:
        return tip  # fixed to the root: nothing moves it (placement says so)
    counter = _DirectionCounter(model)
    point = model.frames[tip_id].placement.translation
    jac = point_jacobian(model, counter.data, counter.samples[0], joint, point)
    own = jac[:, model.joints[joint].idx_v : model.joints[joint].idx_v + model.joints[joint].nv]
    if np.linalg.norm(own) > RANK_TOLERANCE * max(float(np.linalg.norm(jac)), 1e-12):
        return tip  # off the axis: every joint of the chain moves it
    have = counter(joint, point)
    possible = max(counter(joint, probe) for probe in _PROBE * np.eye(3))
    if have >= possible:
        return tip
    body = next(f.name for f in model.frames
                if f.parentJoint == joint and f.type == pin.FrameType.BODY)
    candidates = _body_points(model, tip_id)
    com = body + COM_SUFFIX
    new_com = not any(f.name == com for f in model.frames)
    if new_com:
        candidates[com] = model.inertias[joint].lever
    working = [name for name, p in candidates.items() if counter(joint, p) >= possible]
    if not working:
        return tip
    lost = (f"the tip frame {tip!r} of {model.name!r} lies on the axis of joint "
            f"{model.names[joint]!r}: its position does not see that joint and moves in {have} "
            f"direction{'s' if have != 1 else ''}, a point off the axis in {possible}")
    added = (f" ({com!r}: the centre of mass of the body of link {body!r}, a frame the "
             f"toolkit adds)" if new_com and com in working else "")
    if given:
        raise TipFrameError(f"{lost}; frames that would work: {working}{added} (tip=...)")
    chosen = add_com_frame(model, body) if new_com and working[0] == com else working[0]
    warnings.warn(f"{lost}; tracking {chosen!r} instead; frames that would work: {working}"
                  f"{added} (tip=...)", RobotDescriptionWarning, stacklevel=3)
    return chosen


def frames_moving_in(model: pin.Model, count: int) -> list[str]:
    """Tips that move in at least ``count`` directions (the rank of their position Jacobian
    almost everywhere): link and operational frames of ``model``, in its order, then each moving
    body's centre of mass ``"<link>_com"`` (:func:`add_com_frame`; named after the body's first
    link) where no frame has that name."""
    counter = _DirectionCounter(model)
    names: list[str] = []
    for frame in model.frames:
        if (frame.type in (pin.FrameType.BODY, pin.FrameType.OP_FRAME) and frame.parentJoint > 0
                and frame.name not in names
                and counter(frame.parentJoint, frame.placement.translation) >= count):
            names.append(frame.name)
    existing = {f.name for f in model.frames}
    for joint in range(1, model.njoints):
        body = next((f.name for f in model.frames
                     if f.parentJoint == joint and f.type == pin.FrameType.BODY), None)
        if (body is not None and body + COM_SUFFIX not in existing
                and counter(joint, model.inertias[joint].lever) >= count):
            names.append(body + COM_SUFFIX)
    return names


class _DirectionCounter:
    """In how many directions a point moving with a joint moves, for many points of one model:
    the largest rank of its Jacobian (:func:`point_jacobian`, :func:`jacobian_rank`) at
    :data:`_RANK_SAMPLES` configurations about the middle of the joint limits (seeded, within
    the limits), i.e. its rank almost everywhere."""

    def __init__(self, model: pin.Model) -> None:
        self.model, self.data = model, model.createData()
        rng = np.random.default_rng(0)
        middle = middle_configuration(model)
        self.samples = [np.clip(pin.integrate(model, middle, rng.uniform(-1.0, 1.0, model.nv)),
                                model.lowerPositionLimit, model.upperPositionLimit)
                        for _ in range(_RANK_SAMPLES)]

    def __call__(self, joint: int, point: np.ndarray) -> int:
        return max(jacobian_rank(point_jacobian(self.model, self.data, q, joint, point))
                   for q in self.samples)


def _body_points(model: pin.Model, tip_id: int) -> dict[str, np.ndarray]:
    """Link and operational frames moving with the tip's joint, by name, with their positions
    [m] in that joint's frame: those defined after the tip, then those before it, nearest
    first. Joint frames are left out (on their axis), as are fixed-joint frames (each on its
    child link's frame)."""
    joint = model.frames[tip_id].parentJoint
    skipped = (pin.FrameType.JOINT, pin.FrameType.FIXED_JOINT)
    order = [*range(tip_id + 1, model.nframes), *range(tip_id - 1, -1, -1)]
    points: dict[str, np.ndarray] = {}
    for i in order:
        frame = model.frames[i]
        if frame.parentJoint == joint and frame.type not in skipped:
            points.setdefault(frame.name, frame.placement.translation.copy())
    points.pop(model.frames[tip_id].name, None)
    return points


def scara_urdf() -> Path:
    """Path of the SCARA URDF shipped with the toolkit (``robots/scara.urdf``)."""
    from importlib.resources import files

    return Path(str(files("lcp_control.robots").joinpath("scara.urdf")))
