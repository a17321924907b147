"""The voltage-based task-space law of eq. (9), and the robust term shared by its variants.

    v = K̂_b r̂⁻¹ Ĵ⁻¹(q) (Ẋ_d + K_p X̃) + u_r,      X̃ = X_d − X                  (eq. 9)

With u_r = 0 this is :class:`TaskSpaceController`. The robust variants add

    u_r = ŷ η / (‖ŷ‖ + λ e^{−βt}),   ŷ = η μᵀ,   μ = X̃ᵀ Ĵ K̂_r⁻¹                 (eq. 15)

with η the known bound of eq. (8) (:mod:`.conventional`) or its Legendre estimate η̂ = P̂ᵀξ
of eq. (11) (:mod:`.legendre`).
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from ..exceptions import ParameterError
from .controller import Controller, Inputs
from .nominal import NominalModel


def gain_matrix(value, size: int, name: str = "K_p") -> np.ndarray:
    """A symmetric positive-definite gain from a scalar, a diagonal or a full matrix."""
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        arr = np.eye(size) * float(arr)
    elif arr.ndim == 1:
        if arr.size != size:
            raise ParameterError(
                f"{name} has {arr.size} entries: expected {size} (one per task axis)"
            )
        arr = np.diag(arr)
    if arr.shape != (size, size):
        raise ParameterError(f"{name} has shape {arr.shape}: expected ({size}, {size})")
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} has non-finite entries: {arr.tolist()}")
    if not np.allclose(arr, arr.T, rtol=1e-12, atol=1e-12):
        raise ParameterError(f"{name} is not symmetric: {arr.tolist()}")
    smallest = float(np.linalg.eigvalsh(arr).min())
    if smallest <= 0.0:
        raise ParameterError(
            f"{name} is not positive definite (smallest eigenvalue {smallest:.3g}): {arr.tolist()}"
        )
    return arr


def check_positive(name: str, value: float, *, allow_zero: bool = False) -> float:
    """``value`` as a float, or a ParameterError naming it."""
    ok = np.isfinite(value) and (value >= 0.0 if allow_zero else value > 0.0)
    if isinstance(value, bool) or not ok:
        bound = "≥ 0" if allow_zero else "> 0"
        raise ParameterError(f"{name}={value!r}: expected a finite value {bound}")
    return float(value)


class TaskSpaceController(Controller):
    """Eq. (9) with u_r = 0: the nominal voltage-based task-space law.

    Args:
        nominal: The controller's model (K̂_b r̂⁻¹, Ĵ).
        kp: Task-space gain K_p [1/s], scalar, diagonal or symmetric positive-definite matrix.
        posture_gain: For a redundant arm (nv > task_dim), gain k₀ [1/s] of the null-space term
            (I − Ĵ⁺Ĵ) k₀ (q_rest − q) added to the joint-rate command; 0 disables it.
        posture: q_rest (size nq); defaults to the middle of the joint limits
            (:meth:`~lcp_control.robot.Robot.middle`).
    """

    feedback = ("x", "q")
    label = "task-space (u_r = 0)"

    def __init__(
        self,
        nominal: NominalModel,
        kp=20.0,
        *,
        posture_gain: float = 0.0,
        posture: np.ndarray | None = None,
    ) -> None:
        self.nominal = nominal
        self.task_dim = nominal.robot.task_dim
        self.kp = gain_matrix(kp, self.task_dim)
        self.posture_gain = check_positive("posture_gain", posture_gain, allow_zero=True)
        model = nominal.robot.model
        if posture is None:
            posture = nominal.robot.middle()
        posture = np.asarray(posture, dtype=float)
        if posture.shape != (model.nq,):
            raise ParameterError(f"posture has shape {posture.shape}: expected ({model.nq},)")
        self.posture = posture
        self.redundant = nominal.robot.nv > self.task_dim and self.posture_gain > 0.0
        self.near_singular = False

    # eq. (9) without u_r; returns (v, X̃, Ĵ) for the robust variants
    def _nominal_voltage(self, inputs: Inputs) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        nominal = self.nominal
        jac = nominal.jacobian(inputs.q)
        error = inputs.xd - inputs.x  # X̃ = X_d − X
        qdot_cmd, self.near_singular = nominal.solve(jac, inputs.xd_dot + self.kp @ error)
        if self.redundant:
            qdot_cmd += self._null_space(jac, inputs.q)
        return nominal.k_r * qdot_cmd, error, jac

    def _null_space(self, jac: np.ndarray, q: np.ndarray) -> np.ndarray:
        model = self.nominal.robot.model
        pull = self.posture_gain * pin.difference(model, q, self.posture)
        jpinv = np.linalg.pinv(jac)
        return pull - jpinv @ (jac @ pull)

    def voltage(self, inputs: Inputs, state: np.ndarray, state_rate: np.ndarray) -> np.ndarray:
        v, _, _ = self._nominal_voltage(inputs)
        return v

    def describe(self) -> dict:
        return {
            **super().describe(),
            "kp": self.kp.tolist(),
            "posture_gain": self.posture_gain,
            **self.nominal.describe(),
        }


class RobustTerm:
    """u_r = ŷ η / (‖ŷ‖ + λ e^{−βt}) with ŷ = η μᵀ (eq. 15 and [10]).

    Since ŷ = η μᵀ, this is u_r = η² μᵀ / (|η| ‖μ‖ + λ e^{−βt}): a unit vector along μᵀ of
    amplitude |η| once |η| ‖μ‖ ≫ λ e^{−βt}, smoothed inside that boundary layer.

    Args:
        lam: λ > 0, width of the boundary layer, in the units of η‖μ‖.
        beta: β ≥ 0 [1/s], how fast the layer shrinks (β = 0 keeps it constant).
    """

    def __init__(self, lam: float, beta: float) -> None:
        self.lam = check_positive("lambda", lam)
        self.beta = check_positive("beta", beta, allow_zero=True)

    def __call__(self, eta: float, mu: np.ndarray, mu_norm: float, t: float) -> np.ndarray:
        layer = self.lam * math.exp(-self.beta * t)
        gain = eta * eta / (abs(eta) * mu_norm + layer)
        self.magnitude = gain * mu_norm  # ‖u_r‖ = |η| · |η|‖μ‖ / (|η|‖μ‖ + λe^{−βt}) ≤ |η|
        return mu * gain
