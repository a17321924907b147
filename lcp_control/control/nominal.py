"""The controller's model of the robot: K̂_b, r̂ and Ĵ(q), kept apart from the true plant.

Uncertainty scenarios are nominal models that differ from the truth, e.g. the paper's
Ĵ(q) = 0.5 J(q) and K̂_r = 0.25 K_r.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from lcp_control.core.exceptions import ParameterError
from lcp_control.core.linalg import damped_solve
from lcp_control.model.model_spec import model_spec
from lcp_control.model.motors import MotorSet
from lcp_control.model.robot import Robot


class NominalModel:
    """Nominal kinematics and motor constants used by a controller.

    Args:
        robot: Kinematic model used to compute Ĵ(q) (its own Pinocchio data is used).
        motors: Nominal motors; K̂_r = K̂_b r̂⁻¹ comes from them.
        jacobian_scale: Ĵ(q) = jacobian_scale · J(q).
        k_r_scale: K̂_r = k_r_scale · K_b r⁻¹ of ``motors``: one factor, or one per joint.
        damping: Damping δ [m] of the inverse near singularities and for non-square Ĵ:
            Ĵ⁺ = Ĵᵀ (Ĵ Ĵᵀ + δ² I)⁻¹. A square Ĵ whose smallest singular value stays above
            ``singular_threshold`` is inverted exactly (δ = 0), as in eq. (9).
        singular_threshold: Smallest singular value [m] below which Ĵ counts as near-singular.
    """

    def __init__(
        self,
        robot: Robot,
        motors: MotorSet,
        *,
        jacobian_scale: float = 1.0,
        k_r_scale: float | np.ndarray = 1.0,
        damping: float = 1e-3,
        singular_threshold: float = 1e-2,
    ) -> None:
        for name, value in (("jacobian_scale", jacobian_scale), ("k_r_scale", k_r_scale)):
            try:
                arr = np.asarray(value, dtype=float)
            except (TypeError, ValueError):
                arr = np.array(np.nan)
            if not (np.all(np.isfinite(arr)) and np.all(arr > 0.0)) or (
                    name == "jacobian_scale" and arr.ndim):
                what = "one number" if name == "jacobian_scale" else "one or one per joint"
                raise ParameterError(f"{name}={value!r}: expected finite values > 0 ({what})")
        scale = np.asarray(k_r_scale, dtype=float)
        if scale.ndim and scale.shape != (robot.nv,):
            raise ParameterError(f"k_r_scale has {scale.size} factors: expected 1 or {robot.nv} "
                                 f"(one per joint)")
        if not (np.isfinite(damping) and damping >= 0.0):
            raise ParameterError(f"damping={damping!r}: expected a finite value ≥ 0 [m]")
        if isinstance(singular_threshold, bool) or not (
                np.isfinite(singular_threshold) and singular_threshold > 0.0):
            raise ParameterError(f"singular_threshold={singular_threshold!r}: expected a finite "
                                 f"value > 0 [m] (the smallest singular value of Ĵ below which "
                                 f"the damped inverse is used)")
        if len(motors) != robot.nv:
            raise ParameterError(
                f"nominal model: {len(motors)} motors for {robot.nv} degrees of freedom"
            )
        self.robot = robot
        self.motors = motors
        self.jacobian_scale = float(jacobian_scale)
        self.k_r_scale = float(scale) if scale.ndim == 0 else scale.copy()
        self.k_r = motors.k_r * k_r_scale  # K̂_r = K̂_b r̂⁻¹ (diagonal)
        self.damping = float(damping)
        self.singular_threshold = float(singular_threshold)
        self._model, self._data = robot.model, robot.model.createData()
        self._tip, self._rows = robot.tip_id, robot.task_index
        self._spec: dict | None = None

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """Ĵ(q) ∈ R^{task_dim × nv} [m/rad or m/m], world-aligned task rows."""
        jac = pin.computeFrameJacobian(
            self._model, self._data, q, self._tip, pin.LOCAL_WORLD_ALIGNED
        )
        if self.jacobian_scale == 1.0:
            return jac[self._rows]
        return self.jacobian_scale * jac[self._rows]

    @property
    def spec(self) -> dict:
        """The nominal kinematics as arrays for the compiled law
        (:func:`~lcp_control.model.model_spec.model_spec`)."""
        if self._spec is None:
            self._spec = model_spec(self._model, self._tip)
        return self._spec

    def solve(self, jac: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, bool]:
        """(Ĵ⁻¹ w, near_singular), by the compiled law's own solver
        (:func:`~lcp_control.core.linalg.damped_solve`).

        A square Ĵ whose smallest singular value is at least ``singular_threshold`` is inverted
        exactly (LU), as in eq. (9); a near-singular or non-square Ĵ gets the damped inverse
        Ĵᵀ (Ĵ Ĵᵀ + δ² I)⁻¹ w: the minimum-norm least-squares solution for a redundant arm
        (nv > task_dim), the least-squares fit of the reachable axes for nv < task_dim.
        ``near_singular`` is True when σ_min < ``singular_threshold``.
        """
        return damped_solve(jac, w, self.damping, self.singular_threshold)

    def __repr__(self) -> str:
        scale = np.asarray(self.k_r_scale)
        k_r_scale = f"{float(scale):g}" if scale.ndim == 0 else np.array2string(
            scale, precision=3, separator=", ")
        return (f"NominalModel({self.robot.name!r}, jacobian_scale={self.jacobian_scale:g}, "
                f"k_r_scale={k_r_scale}, damping={self.damping:g} m, "
                f"singular_threshold={self.singular_threshold:g} m)")

    def describe(self) -> dict:
        return {
            "jacobian_scale": self.jacobian_scale,
            "k_r_scale": np.asarray(self.k_r_scale).tolist(),
            "k_r_hat": self.k_r.tolist(),
            "inverse_damping": self.damping,
            "singular_threshold": self.singular_threshold,
        }
