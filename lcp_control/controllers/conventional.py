"""The conventional robust law: eq. (9) with the known uncertainty bound of eq. (8).

    η(t) = ‖R‖ ‖I_a‖ + ‖L‖ ‖İ_a‖ + ‖K_b r⁻¹ J⁻¹ − K̂_b r̂⁻¹ Ĵ⁻¹‖ ‖Ẋ‖ + ‖φ‖     (eq. 8)
    u_r = ŷ η / (‖ŷ‖ + λ e^{−βt}),   ŷ = η μᵀ,   μ = X̃ᵀ Ĵ K̂_r⁻¹

It needs the true motor constants and Jacobian (to evaluate the bound) and the feedback
X, q, Ẋ, I_a and İ_a: exactly what the Legendre estimate removes.

Norms: for the diagonal R and L the spectral norm is the largest entry; for the Jacobian
difference the Frobenius norm is used, an upper bound of the spectral norm, so η stays a bound.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg import lapack

from ..motors import MotorSet
from .controller import Inputs
from .nominal import NominalModel
from .task_space import RobustTerm, TaskSpaceController, check_positive


def _inverse(jac: np.ndarray) -> np.ndarray:
    """J⁻¹ for a square, invertible J (LU); the pseudo-inverse otherwise."""
    if jac.shape[0] == jac.shape[1]:
        _, _, inv, info = lapack.dgesv(jac, np.eye(jac.shape[0]))
        if info == 0 and np.all(np.isfinite(inv)):
            return inv
    return np.linalg.pinv(jac)


class ConventionalRobustController(TaskSpaceController):
    """Robust task-space voltage control with the known bound η(t) of eq. (8).

    Args:
        nominal: The controller's model (K̂_b r̂⁻¹, Ĵ).
        true_motors: The actual motors (R, L, K_b r⁻¹) the bound is computed from.
        true_jacobian_scale: J = true_jacobian_scale · (J of ``nominal.robot``); 1 when the
            nominal robot's kinematics are exact.
        disturbance_bound: Known bound of ‖φ(t)‖ [V].
        kp, lam, beta: As for the Legendre law.
    """

    feedback = ("x", "q", "x_dot", "i", "di")
    label = "conventional"

    def __init__(
        self,
        nominal: NominalModel,
        true_motors: MotorSet,
        kp=20.0,
        *,
        true_jacobian_scale: float = 1.0,
        disturbance_bound: float = 0.0,
        lam: float = 1e-4,
        beta: float = 0.0,
        posture_gain: float = 0.0,
        posture: np.ndarray | None = None,
    ) -> None:
        super().__init__(nominal, kp, posture_gain=posture_gain, posture=posture)
        self.true_motors = true_motors
        self.true_jacobian_scale = check_positive("true_jacobian_scale", true_jacobian_scale)
        self.disturbance_bound = check_positive(
            "disturbance_bound", disturbance_bound, allow_zero=True
        )
        self.robust = RobustTerm(lam, beta)
        self._r_norm = float(np.max(true_motors.resistance))
        self._l_norm = float(np.max(true_motors.inductance))

    def uncertainty_bound(self, inputs: Inputs, jac_hat: np.ndarray) -> float:
        """η(t) of eq. (8) [V]."""
        # Ĵ = s_hat J and J = s_true J_model, so J⁻¹ = (s_hat / s_true) Ĵ⁻¹: one inverse suffices.
        inv_hat = _inverse(jac_hat)
        ratio = self.nominal.jacobian_scale / self.true_jacobian_scale
        mismatch = (self.true_motors.k_r * ratio - self.nominal.k_r)[:, None] * inv_hat
        return (
            self._r_norm * math.sqrt(inputs.i @ inputs.i)
            + self._l_norm * math.sqrt(inputs.di @ inputs.di)
            + math.sqrt(np.vdot(mismatch, mismatch)) * math.sqrt(inputs.x_dot @ inputs.x_dot)
            + self.disturbance_bound
        )

    def voltage(self, inputs: Inputs, state: np.ndarray, state_rate: np.ndarray) -> np.ndarray:
        v, error, jac = self._nominal_voltage(inputs)
        mu = (error @ jac) * self.nominal.k_r_inv  # μ = X̃ᵀ Ĵ K̂_r⁻¹
        eta = self.uncertainty_bound(inputs, jac)
        self.bound = eta
        v += self.robust(eta, mu, math.sqrt(mu @ mu), inputs.t)
        self.robust_voltage = self.robust.magnitude
        return v

    def describe(self) -> dict:
        return {
            **super().describe(),
            "lambda": self.robust.lam,
            "beta": self.robust.beta,
            "true_jacobian_scale": self.true_jacobian_scale,
            "disturbance_bound": self.disturbance_bound,
        }
