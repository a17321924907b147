"""The conventional robust law: eq. (9) with the known uncertainty bound of eq. (8).

    η(t) = ‖R‖ ‖I_a‖ + ‖L‖ ‖İ_a‖ + ‖K_b r⁻¹ J⁻¹ − K̂_b r̂⁻¹ Ĵ⁻¹‖ ‖Ẋ‖ + ‖φ‖     (eq. 8)
    u_r = ŷ η / (‖ŷ‖ + λ e^{−βt}),   ŷ = η μᵀ,   μ = X̃ᵀ Ĵ K̂_r⁻¹

It needs the true motor constants and Jacobian (to evaluate the bound) and the feedback
X, q, Ẋ, I_a and İ_a: exactly what the Legendre estimate removes.

Norms: for the diagonal R and L the spectral norm is the largest entry; for the Jacobian
difference the Frobenius norm is used, an upper bound of the spectral norm, so η stays a bound.
"""

from __future__ import annotations

import numpy as np

from lcp_control.control.law import LAW_CONVENTIONAL_ROBUST
from lcp_control.control.nominal import NominalModel
from lcp_control.control.task_space import TaskSpaceLaw, robust_parameters
from lcp_control.core.deprecation import renamed_attributes
from lcp_control.core.exceptions import ParameterError
from lcp_control.model.model_spec import model_spec, same_kinematics
from lcp_control.model.motors import MotorSet
from lcp_control.model.robot import Robot
from lcp_control.model.validation import check_number

#: Norms of the model-error matrix in eq. (8).
MATRIX_NORMS = ("frobenius", "spectral")


class ConventionalRobustLaw(TaskSpaceLaw):
    """Robust task-space voltage control with the known bound η(t) of eq. (8).

    Args:
        nominal: The controller's model (K̂_b r̂⁻¹, Ĵ).
        true_motors: The actual motors (R, L, K_b r⁻¹) the bound is computed from.
        true_jacobian_scale: J = true_jacobian_scale · (J of ``nominal.robot``); 1 when the
            nominal robot's kinematics are exact. It must be 1 with a ``true_robot`` of other
            kinematics (whose own J then is the true one): that combination raises
            :class:`~lcp_control.core.exceptions.ParameterError`.
        true_robot: The true arm, when its kinematics differ from the nominal robot's by more
            than a scale (e.g. other link lengths): the bound then uses its J at the measured q.
            With the nominal robot's kinematics it changes nothing.
        disturbance_bound: Known bound of ‖φ(t)‖ [V].
        matrix_norm: The norm of K_b r⁻¹J⁻¹ − K̂_b r̂⁻¹Ĵ⁻¹ in eq. (8): ``"frobenius"`` (the
            default; an upper bound of the induced 2-norm) or ``"spectral"`` (the induced
            2-norm itself, the tight bound).
        kp, lam, beta: As for the Legendre law.
    """

    feedback = ("x", "q", "x_dot", "i", "di")
    label = "conventional"
    _kind = LAW_CONVENTIONAL_ROBUST

    def __init__(
        self,
        nominal: NominalModel,
        true_motors: MotorSet,
        kp=20.0,
        *,
        true_jacobian_scale: float = 1.0,
        true_robot: Robot | None = None,
        disturbance_bound: float = 0.0,
        matrix_norm: str = "frobenius",
        lam: float = 1e-4,
        beta: float = 0.0,
        posture_gain: float = 0.0,
        posture: np.ndarray | None = None,
    ) -> None:
        super().__init__(nominal, kp, posture_gain=posture_gain, posture=posture)
        self.true_motors = true_motors
        self.true_robot = true_robot
        self.true_jacobian_scale = check_number("true_jacobian_scale", true_jacobian_scale)
        self.disturbance_bound = check_number("disturbance_bound", disturbance_bound,
                                              strict=False)
        if matrix_norm not in MATRIX_NORMS:
            raise ParameterError(f"matrix_norm={matrix_norm!r}: expected one of "
                                 f"{list(MATRIX_NORMS)}")
        self.matrix_norm = matrix_norm
        self.lam, self.beta = robust_parameters(lam, beta)
        self._r_norm = float(np.max(true_motors.resistance))
        self._l_norm = float(np.max(true_motors.inductance))
        # (true robot, nominal model, the true body of the bound), computed once for the two
        self._truth: tuple[Robot, NominalModel, dict | None] | None = None
        self._true_body()  # refuses a true_jacobian_scale the bound could not apply

    def _law_fields(self, at: float | None) -> dict:
        # η of eq. (8). Ĵ = s_hat J and J = s_true J_model, so J⁻¹ = (s_hat / s_true) Ĵ⁻¹: the
        # compiled law needs one inverse, of Ĵ.
        return {
            "lam": self.lam, "beta": self.beta, "r_norm": self._r_norm, "l_norm": self._l_norm,
            "disturbance_bound": self.disturbance_bound,
            "jacobian_ratio": self.nominal.jacobian_scale / self.true_jacobian_scale,
            "k_r_true": self.true_motors.k_r,
            "true_body": self._true_body(),
            "spectral_norm": self.matrix_norm == "spectral",
        }

    def _true_body(self) -> dict | None:
        """The true kinematics the bound (8) inverts J from, as a model spec, when they are
        not the nominal robot's; None when J = true_jacobian_scale · (J of the nominal robot).

        Raises:
            ParameterError: ``true_jacobian_scale`` ≠ 1 with a ``true_robot`` of other
                kinematics: the bound takes J from that robot, so the scale would be ignored.
        """
        if self.true_robot is None:
            return None
        robot, nominal, body = self._truth or (None, None, None)
        if robot is not self.true_robot or nominal is not self.nominal:
            spec = model_spec(self.true_robot.model, self.true_robot.tip_id)
            body = None if same_kinematics(spec, self.nominal.spec) else spec
            self._truth = (self.true_robot, self.nominal, body)
        if body is not None and self.true_jacobian_scale != 1.0:
            raise ParameterError(
                f"true_jacobian_scale={self.true_jacobian_scale!r} with "
                f"true_robot={self.true_robot.name!r}, whose kinematics differ from the nominal "
                f"robot's ({self.nominal.robot.name!r}): the bound (8) inverts true_robot's own "
                f"J at the measured q, so the scale cannot apply. Expected "
                f"true_jacobian_scale=1 with a true_robot of other kinematics, or no true_robot "
                f"(J = true_jacobian_scale · J of the nominal robot)"
            )
        return body

    def describe(self) -> dict:
        return {
            **super().describe(),
            "lambda": self.lam,
            "beta": self.beta,
            "true_jacobian_scale": self.true_jacobian_scale,
            "disturbance_bound": self.disturbance_bound,
            "matrix_norm": self.matrix_norm,
        }


#: Names of lcp-control 0.1 (DeprecationWarning).
__getattr__ = renamed_attributes(__name__, {
    "ConventionalRobustController": "lcp_control.control.conventional:ConventionalRobustLaw",
})
