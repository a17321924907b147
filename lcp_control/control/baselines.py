"""The literature's baselines, written on the public law API (:class:`~lcp_control.PythonLaw`).

Three laws the paper's Legendre law is measured against, each ``Class(nominal, kp,
**parameters)`` and registered under the entry-point group ``lcp_control.laws``:

* ``function-approximation`` (:class:`FunctionApproximationLaw`): the lumped uncertainty F(t)
  of eq. (7) itself, joint by joint, as a truncated Fourier series, added to eq. (9);
* ``fixed-bound`` (:class:`FixedBoundLaw`): eq. (9) with a constant, hand-set bound ρ and a
  boundary layer, u_r = ρ sat(μᵀ/ε);
* ``computed-torque`` (:class:`ComputedTorqueLaw`): the torque control strategy (TCS) the
  paper's introduction argues against: computed torque on the nominal rigid body and a PI
  current loop that commands the volts.

Notation (the paper's, SI units): X̃ = X_d − X [m]; K̂_r = K̂_b r̂⁻¹ [V·s/rad] (diagonal, the
nominal motors' joint-side back-EMF constant, equal to the joint torque per ampere in N·m/A);
μ = X̃ᵀĴK̂_r⁻¹ [m²/(V·s)] the row vector of eq. (15); q̇_r = Ĵ⁻¹(Ẋ_d + K_p X̃) [rad/s] the joint
rate command of eq. (9), so that eq. (9) reads v = K̂_r q̇_r + u_r. Ĵ, X̃, μ and q̇_r are the
engine's provided inputs, computed on the law's nominal model.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from lcp_control.control import BatchOutput, NominalModel, PythonLaw
from lcp_control.control.law_state import LawState
from lcp_control.core.exceptions import ParameterError
from lcp_control.model.validation import check_number, check_whole

_NAN = float("nan")


def _nv(nominal: NominalModel | None, law: str) -> int:
    if nominal is None:
        raise ParameterError(f"{law} needs its nominal model (K̂_r, Ĵ): pass nominal=")
    return nominal.robot.nv


class FunctionApproximationLaw(PythonLaw):
    r"""Uncertainty compensation by function approximation: F̂(t) = Ŵᵀz(t), Fourier series.

    The earlier, Fourier-series form of this line of work (Khorashadizadeh & Fateh; the
    paper's bibliography does not list it; its ref. [8], the regression
    paper its introduction credits with the Fourier series, is Han et al.'s support-vector
    regression). Where the Legendre law estimates the scalar bound η ≥ ‖F‖ (eq. 11), this law
    estimates the lumped uncertainty F(t) ∈ Rⁿ of eq. (7) itself, one series per joint j, and
    cancels it::

        F̂_j(t) = Ŵ_jᵀ z(t)                   Ŵ_j ∈ R^m [V], j = 1 … n
        dŴ_j/dt = γ z(t) μ_j                  μ = X̃ᵀ Ĵ K̂_r⁻¹ (eq. 15)
        v = K̂_r Ĵ⁻¹(Ẋ_d + K_p X̃) + u_r,      u_r = F̂(t)                      (eq. 9)

    with z(t) = [1, cos ωt, sin ωt, cos 2ωt, sin 2ωt, …] (m terms), ω = 2π/T₀.

    Why the adaptation makes a Lyapunov function non-increasing. With u_r = F̂, eq. (10) gives
    dX̃/dt = −K_p X̃ + Ĵ K̂_r⁻¹ (F − F̂). By the orthogonal-function theorem, on the run
    F_j(t) = W_j*ᵀ z(t) + δ_j(t), with δ the truncation error. Take eq. (12) with the weight
    errors W̃_j = W_j* − Ŵ_j in place of P̃::

        L = ½ X̃ᵀX̃ + Σ_j W̃_jᵀW̃_j / (2γ)
        dL/dt = −X̃ᵀK_pX̃ + μ(F − F̂) − Σ_j W̃_jᵀ (dŴ_j/dt)/γ
              = −X̃ᵀK_pX̃ + Σ_j W̃_jᵀ (z μ_j − (dŴ_j/dt)/γ) + μ δ
              = −X̃ᵀK_pX̃ + μ δ                         with dŴ_j/dt = γ z μ_j

    so dL/dt ≤ 0 for a vanishing truncation error, and otherwise wherever
    λ_min(K_p) ‖X̃‖ ≥ ‖Ĵ K̂_r⁻¹‖ ‖δ‖: X̃ is ultimately bounded, in a ball that shrinks with
    the number of terms (W* constant is the usual function-approximation assumption: F is
    treated as a function of time along the run). The law needs no bound on F, no current and
    no velocity: feedback X and q only, like the Legendre law.

    Args:
        nominal, kp: The nominal model (K̂_r, Ĵ) and K_p [1/s] of eq. (9).
        fourier_terms: m, the basis size (odd: the constant and (m−1)/2 harmonics). Default
            11, the paper's Legendre size, so the two estimators have the same terms per series.
        fundamental_period: T₀ [s]. Default 5 s, the period of the paper's circle (path.period):
            in the periodic steady state F(t) repeats with the path, so its harmonics are
            exactly the basis' (five of them here); a longer T₀ spends terms on sub-harmonics.
        gamma: γ [V²/m²], the adaptation gain. Default 3·10⁴, the default γ of the Legendre
            law (the same units: P̂ and Ŵ are volts, ξ and z dimensionless). Linearised, the
            constant term closes s² + k_p s + γb² with b ≈ ‖ĴK̂_r⁻¹‖: Ŵ is an integral action,
            and γ sets its loop gain. On the SCARA γ = 10⁵ already goes unstable with the
            uncertain model (b doubled: C_f 177 mm, the drives saturated), so 3·10⁴ keeps a
            margin of about 3 on both models.
        initial_weights: Ŵ(0) [V], shape (m, n); default zero (no prior knowledge of F).
    """

    feedback = ("x", "q")
    provided = ("mu", "rate_command")
    label = "function approximation (Fourier)"
    #: Ŵ [V], one weight per term and joint.
    state = LawState("weights", "V", component="weight")

    def __init__(self, nominal: NominalModel, kp=20.0, *, fourier_terms: int = 11,
                 fundamental_period: float = 5.0, gamma: float = 3e4,
                 initial_weights: np.ndarray | None = None) -> None:
        super().__init__(nominal, kp)
        nv = _nv(nominal, type(self).__name__)
        self.terms = check_whole("fourier_terms", fourier_terms, low=1)
        self.fundamental_period = check_number("fundamental_period", fundamental_period)
        self.gamma = check_number("gamma", gamma)
        self._omega = 2.0 * np.pi / self.fundamental_period
        #: harmonic k of each term (0 for the constant), and which terms are sines
        self._harmonic = np.array([(k + 1) // 2 for k in range(self.terms)], dtype=float)
        self._sine = np.array([k % 2 == 0 and k > 0 for k in range(self.terms)])
        if initial_weights is None:
            self.initial_weights = np.zeros((self.terms, nv))
        else:
            self.initial_weights = np.array(initial_weights, dtype=float)
            if self.initial_weights.shape != (self.terms, nv):
                raise ParameterError(f"initial_weights has shape {self.initial_weights.shape}: "
                                     f"expected ({self.terms}, {nv}), terms × joints [V]")

    @property
    def state_size(self) -> int:
        return self.initial_weights.size  # Ŵ, row k: term k of every joint

    def initial_state(self) -> np.ndarray:
        return self.initial_weights.ravel().copy()

    def basis(self, t: float) -> np.ndarray:
        """z(t) = [1, cos ωt, sin ωt, cos 2ωt, …] (m,), dimensionless."""
        angle = self._harmonic * self._omega * t
        return np.where(self._sine, np.sin(angle), np.cos(angle))

    def batch_voltage(self, t, inputs, state):
        z = self.basis(t)
        weights = state.reshape(state.shape[0], self.terms, -1)      # Ŵ (B, m, n) [V]
        estimate = np.einsum("k,bkj->bj", z, weights)                 # F̂_j = Ŵ_jᵀz
        rate = self.gamma * z[None, :, None] * inputs.mu[:, None, :]  # dŴ_j/dt = γ z μ_j
        return BatchOutput(self.nominal.k_r * inputs.rate_command + estimate,  # eq. (9)
                           rate.reshape(state.shape), _NAN, np.linalg.norm(estimate, axis=1))

    def describe(self) -> dict:
        # not "terms": the study's basis size is not this series' (the law ignores it)
        return {**super().describe(), "fourier_terms": self.terms,
                "fundamental_period": self.fundamental_period, "gamma": self.gamma,
                "initial_weights": self.initial_weights.ravel().tolist()}


class FixedBoundLaw(PythonLaw):
    r"""Eq. (9) with a constant, hand-set bound ρ and a boundary layer (the classical robust
    law of Corless's line, the paper's refs. [3, 4], on the voltage control strategy)::

        v = K̂_r Ĵ⁻¹(Ẋ_d + K_p X̃) + u_r                                       (eq. 9)
        u_r = ρ sat(μᵀ/ε),   sat(s) = s if ‖s‖ ≤ 1, else s/‖s‖                (vector saturation)

    The saturation is of the vector (Euclidean norm), not per component: u_r points along μᵀ,
    as the paper's u_r of eq. (15) does, and the argument of eq. (14) holds as it is: outside
    the layer μ(F − u_r) ≤ ‖μ‖(‖F‖ − ρ) ≤ 0 whenever ρ ≥ η ≥ ‖F‖ (eq. 8). ε has the units of μ,
    m²/(V·s); inside the layer u_r = (ρ/ε) μᵀ, a linear gain ρ/ε [V²·s/m²].

    The default ε = λ/ρ (λ = 10⁻⁴ m²/s, the Legendre law's default λ) makes this exactly the
    paper's u_r with η̂ frozen at ρ in both limits: ŷη̂/(‖ŷ‖ + λ) → ρ²μᵀ/λ inside
    and ρ μᵀ/‖μ‖ outside. So the law asks one question: does adapting η̂ beat a well-tuned
    constant? Feedback X and q only.

    Args:
        nominal, kp: The nominal model (K̂_r, Ĵ) and K_p [1/s] of eq. (9).
        rho: ρ [V], the constant bound (> 0).
        epsilon: ε [m²/(V·s)], the boundary layer's radius in μ; default λ/ρ.
        lam: λ [m²/s] of that default (ignored when ``epsilon`` is given).
    """

    feedback = ("x", "q")
    provided = ("mu", "rate_command")
    label = "fixed bound"

    def __init__(self, nominal: NominalModel, kp=20.0, *, rho: float = 1.0,
                 epsilon: float | None = None, lam: float = 1e-4) -> None:
        super().__init__(nominal, kp)
        _nv(nominal, type(self).__name__)
        self.rho = check_number("rho", rho)
        self.lam = check_number("lam", lam)
        self.epsilon = (self.lam / self.rho if epsilon is None
                        else check_number("epsilon", epsilon))

    def robust_term(self, mu: np.ndarray) -> np.ndarray:
        """u_r = ρ sat(μᵀ/ε) [V], (B, n) from μ (B, n)."""
        norm = np.linalg.norm(mu, axis=1, keepdims=True)
        return self.rho * mu / np.maximum(norm, self.epsilon)  # μ/ε inside, μ/‖μ‖ outside

    def batch_voltage(self, t, inputs, state):
        robust = self.robust_term(inputs.mu)
        return BatchOutput(self.nominal.k_r * inputs.rate_command + robust,  # eq. (9)
                           None, self.rho, np.linalg.norm(robust, axis=1))

    def describe(self) -> dict:
        return {**super().describe(), "rho": self.rho, "epsilon": self.epsilon,
                "lambda": self.lam}


class ComputedTorqueLaw(PythonLaw):
    r"""The torque control strategy: computed torque on the nominal rigid body and a PI
    current loop that turns the torque into volts (the classical cascade, e.g. Spong & Vidyasagar,
    *Robot Dynamics and Control*; the TCS of the paper's introduction).

    Outer loop, resolved rate (the same joint-rate command q̇_r as eq. 9, so the two strategies
    differ only in how they make q̇ follow it)::

        q̇_r = Ĵ⁻¹(Ẋ_d + K_p X̃)                                     [rad/s]
        q̈_ref = K_v (q̇_r − q̇)                                      [rad/s²]
        τ = M̂(q) q̈_ref + ĥ(q, q̇)                                   [N·m]
          M̂ = D̂(q) + J_m r̂⁻²,  ĥ = Ĉ(q, q̇) q̇ + Ĝ(q) + (B_m r̂⁻² + d̂) q̇   (eq. 2 ÷ r)

    computed as τ = RNEA(q, q̇, q̈_ref) + J_m r̂⁻² q̈_ref + (B_m r̂⁻² + d̂) q̇ on the nominal robot
    (d̂: the URDF's joint damping). The derivative of q̇_r is not fed forward: the law is given
    X_d and Ẋ_d, not Ẍ_d (nor J̇). With the exact model the closed loop is q̈ = K_v(q̇_r − q̇),
    Ẋ = J q̇, so X̃ follows dX̃/dt = −K_p X̃ + J (q̇_r − q̇) and the speed loop's lag
    ≈ q̈_r / K_v is what remains.

    Inner loop, per motor, from eq. (2) divided by r: the joint torque is K_b r⁻¹ I_a = K_r I_a,
    and from eq. (4)::

        I_ref = τ / K̂_r = r̂ τ / K̂_b                                 [A]
        v = R̂ I_ref + K̂_r q̇ + K_P,i (I_ref − I_a) + K_I,i ζ,   dζ/dt = I_ref − I_a

    (feedforward of the resistive drop and of the back-EMF K̂_b r̂⁻¹ q̇, then PI; ζ [A·s] is the
    law's state, no anti-windup). With I_ref constant and q̇ = 0, e = I_ref − I_a obeys
    L ë + (R + K_P,i) ė + K_I,i e = 0 (exact R̂): e → 0.

    Gains (defaults): the current loop's fast pole is (R + K_P,i)/L = 500 rad/s with K_P,i =
    0.8 Ω (ω·dt = 1 at the default dt = 2 ms, inside RK4's stability limit of 2.8 and accurate);
    K_I,i = 100 Ω/s puts the integral's slow pole at ≈ K_I,i/(R + K_P,i) = 42 rad/s, enough to
    remove a steady offset within a fraction of the 5 s period; K_v = 100 rad/s keeps the speed
    loop 5× below the current loop, so the current loop is seen as a unit gain, and matches the
    bandwidth K_r²/(R M) ≈ 100 rad/s the voltage law gets from the back-EMF on the SCARA.

    Feedback: X, q, q̇ and I_a.

    Args:
        nominal, kp: The nominal model (robot, motors, K̂_r, Ĵ) and K_p [1/s].
        speed_gain: K_v [1/s].
        current_kp: K_P,i [Ω = V/A].
        current_ki: K_I,i [Ω/s = V/(A·s)].
        rotors: Whether M̂ and ĥ include the nominal motors' J_m r̂⁻² and B_m r̂⁻² (default
            True: the strategy knows its own motors' mechanics, only not their electrics).
    """

    feedback = ("x", "q", "q_dot", "i")
    provided = ("rate_command",)
    label = "computed torque + PI current"
    #: ζ = ∫(I_ref − I_a) dt [A·s], per joint.
    state = LawState("current_integral", "A_s")

    def __init__(self, nominal: NominalModel, kp=20.0, *, speed_gain: float = 100.0,
                 current_kp: float = 0.8, current_ki: float = 100.0,
                 rotors: bool = True) -> None:
        super().__init__(nominal, kp)
        _nv(nominal, type(self).__name__)
        self.speed_gain = check_number("speed_gain", speed_gain)
        self.current_kp = check_number("current_kp", current_kp, strict=False)
        self.current_ki = check_number("current_ki", current_ki, strict=False)
        self.rotors = bool(rotors)
        motors, model = nominal.motors, nominal.robot.model
        self._model, self._data = model, model.createData()
        self._armature = motors.armature if self.rotors else np.zeros(model.nv)
        self._damping = (motors.joint_damping if self.rotors else 0.0) + np.asarray(
            model.damping, dtype=float)
        self._resistance = motors.resistance

    @property
    def state_size(self) -> int:
        return self._model.nv  # ζ = ∫(I_ref − I_a) dt [A·s]

    def torque(self, q: np.ndarray, q_dot: np.ndarray, q_ddot: np.ndarray) -> np.ndarray:
        """τ = M̂(q) q̈ + ĥ(q, q̇) [N·m per joint] of one run, on the nominal model."""
        tau = pin.rnea(self._model, self._data, q, q_dot, q_ddot)
        return tau + self._armature * q_ddot + self._damping * q_dot

    def batch_voltage(self, t, inputs, state):
        q_ddot_ref = self.speed_gain * (inputs.rate_command - inputs.q_dot)
        tau = np.array([self.torque(q, qd, a)
                        for q, qd, a in zip(inputs.q, inputs.q_dot, q_ddot_ref, strict=True)])
        k_r = self.nominal.k_r
        current_ref = tau / k_r                                  # I_ref = r̂ τ / K̂_b
        error = current_ref - inputs.i
        volts = (self._resistance * current_ref + k_r * inputs.q_dot  # R̂ I_ref + K̂_b r̂⁻¹ q̇
                 + self.current_kp * error + self.current_ki * state)
        return BatchOutput(volts, error)

    def describe(self) -> dict:
        return {**super().describe(), "speed_gain": self.speed_gain,
                "current_kp": self.current_kp, "current_ki": self.current_ki,
                "rotors": self.rotors}


__all__ = ["ComputedTorqueLaw", "FixedBoundLaw", "FunctionApproximationLaw"]
