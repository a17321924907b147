"""A serial arm: a Pinocchio model plus the task frame whose position the controller tracks.

The robot knows rigid-body kinematics and dynamics only. Motors are added by
:class:`lcp_control.plant.ElectricPlant`; controllers never see this class's dynamics.

Frames: positions and Jacobians are expressed in the world frame of the URDF root
(``LOCAL_WORLD_ALIGNED`` in Pinocchio's terms), in metres.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pinocchio as pin

from .exceptions import FrameNotFoundError, ParameterError
from .linalg import damped_solve
from .urdf import UrdfDescription

AXES = "xyz"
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
        source: What it was loaded from, as :func:`~lcp_control.loading.load_robot` was given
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
        q[rows] = np.where(finite, 0.5 * (lo[rows] + hi[rows]), q[rows])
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


def scara_urdf() -> Path:
    """Path of the SCARA URDF shipped with the toolkit (``robots/scara.urdf``)."""
    from importlib.resources import files

    return Path(str(files("lcp_control.robots").joinpath("scara.urdf")))
