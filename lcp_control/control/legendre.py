"""The proposed law: eq. (19) with the uncertainty bound estimated online, eq. (11).

    η̂(t) = P̂ᵀ ξ(t)                     ξ: m orthogonal functions (Legendre by default)  (eq. 11)
    dP̂/dt = γ ‖μ‖ ξ(t)                 μ = X̃ᵀ Ĵ K̂_r⁻¹                                  (eq. 18)
    v = K̂_r Ĵ⁻¹ (Ẋ_d + K_p X̃) + u_r    u_r = ŷ η̂ / (‖ŷ‖ + λ e^{−βt}),  ŷ = η̂ μᵀ      (eq. 19)

Feedback: X and q only. The state is P̂ ∈ R^m.

Leakage (extensions of the paper's law, which has none; :data:`LEAKAGES`):

* ``"sigma"``: σ-modification, dP̂/dt = γ ‖μ‖ ξ − σ P̂ (σ = ``leakage_gain`` [1/s]);
* ``"e-mod"``: e-modification, dP̂/dt = γ ‖μ‖ ξ − σ_e ‖μ‖ P̂ (σ_e = ``leakage_gain``);
* ``"projection"``: eq. (18) projected onto the ball ‖P̂‖ ≤ P_max (``projection_bound``): on
  its surface the outward part of the rate is removed.
"""

from __future__ import annotations

import numpy as np

from lcp_control import _engine
from lcp_control.control.bases import Basis
from lcp_control.control.law import LAW_LEGENDRE_ROBUST
from lcp_control.control.law_state import LawState
from lcp_control.control.nominal import NominalModel
from lcp_control.control.task_space import TaskSpaceLaw, robust_parameters
from lcp_control.core.deprecation import renamed_attributes
from lcp_control.core.exceptions import ParameterError
from lcp_control.model.validation import check_number

#: Adaptation laws of P̂ and their codes in the engine (the extension's own table).
LEAKAGES: dict[str, int] = dict(_engine.LEAKAGES)


class LegendreRobustLaw(TaskSpaceLaw):
    """Robust task-space voltage control with an orthogonal-series bound estimate.

    Args:
        nominal: The controller's model (K̂_b r̂⁻¹, Ĵ).
        basis: ξ(t), e.g. ``LegendreBasis(11, (0, T))``; any
            :class:`~lcp_control.control.bases.Basis`.
        kp: K_p [1/s].
        gamma: Adaptation gain γ > 0 [V²/m²]: the study's default (the paper's 1000 is in its
            own units; docs/model/choices.md).
        lam, beta: λ > 0 and β ≥ 0 of the robust term.
        initial_coefficients: P̂(0) (size m). Default: uniform on [0, ``initial_scale``) from
            ``seed``, the paper's "random initial value", reproducible.
        posture_gain, posture: Null-space posture term for redundant arms (see base class).
        leakage: ``"none"`` (the paper's eq. 18), ``"sigma"``, ``"e-mod"`` or ``"projection"``
            (module docstring); ``leakage_gain`` σ or σ_e, ``projection_bound`` P_max.
    """

    feedback = ("x", "q")
    label = "legendre"
    #: P̂ [V]: ``result.coefficients``, ``max_abs_coefficient_V``.
    state = LawState("coefficients", "V", component="coefficient")
    _kind = LAW_LEGENDRE_ROBUST

    def __init__(
        self,
        nominal: NominalModel,
        basis: Basis,
        kp=20.0,
        *,
        gamma: float = 3e4,
        lam: float = 1e-4,
        beta: float = 0.0,
        initial_coefficients: np.ndarray | None = None,
        initial_scale: float = 0.01,
        seed: int = 0,
        posture_gain: float = 0.0,
        posture: np.ndarray | None = None,
        leakage: str = "none",
        leakage_gain: float = 0.0,
        projection_bound: float = np.inf,
    ) -> None:
        super().__init__(nominal, kp, posture_gain=posture_gain, posture=posture)
        if leakage not in LEAKAGES:
            raise ParameterError(f"leakage={leakage!r}: expected one of {list(LEAKAGES)}")
        self.leakage = leakage
        self.leakage_gain = check_number("leakage_gain", leakage_gain,
                                         strict=leakage in ("sigma", "e-mod"))
        if leakage == "projection":
            self.projection_bound = check_number("projection_bound", projection_bound)
        else:
            self.projection_bound = float(projection_bound)
        if not isinstance(basis, Basis):
            raise ParameterError(f"basis: expected a Basis, got {type(basis).__name__}")
        self.basis = basis
        self.label = basis.name
        self.gamma = check_number("gamma", gamma)
        self.lam, self.beta = robust_parameters(lam, beta)
        if initial_coefficients is None:
            check_number("initial_scale", initial_scale, strict=False)
            rng = np.random.default_rng(seed)
            initial_coefficients = initial_scale * rng.random(basis.terms)
        p0 = np.asarray(initial_coefficients, dtype=float)
        if p0.shape != (basis.terms,) or not np.all(np.isfinite(p0)):
            raise ParameterError(
                f"initial_coefficients: expected {basis.terms} finite numbers, got shape {p0.shape}"
            )
        if leakage == "projection" and np.linalg.norm(p0) > self.projection_bound:
            raise ParameterError(
                f"projection_bound={self.projection_bound:g}: the initial coefficients have norm "
                f"{np.linalg.norm(p0):.3g}, outside the set P̂ is projected onto"
            )
        self.p0 = p0
        self.seed = seed
        self._table: np.ndarray | None = None
        # (basis, t, ξ(t) as a one-row table): the last time the law was asked for off its grid
        self._row: tuple[Basis, float, np.ndarray] | None = None

    @property
    def state_size(self) -> int:
        return self.basis.terms

    def initial_state(self) -> np.ndarray:
        return self.p0.copy()

    def prepare(self, times: np.ndarray) -> None:
        super().prepare(times)
        self._table = self.basis.table(times)  # ξ at every evaluation time, by recurrence

    def _law_fields(self, at: float | None) -> dict:
        if at is not None:
            basis, t, table = self._row or (None, None, None)
            if basis is not self.basis or t != at:
                table = self.basis.values(at)[None, :]
                self._row = (self.basis, at, table)
        elif self._table is not None:
            table = self._table
        else:
            raise ParameterError("the Legendre law needs its evaluation times: call prepare()")
        #   η̂ = P̂ᵀ ξ (eq. 11),  dP̂/dt = γ ‖μ‖ ξ (eq. 18),  u_r of eq. (15)
        return {"gamma": self.gamma, "lam": self.lam, "beta": self.beta, "xi": table,
                "leakage": LEAKAGES[self.leakage], "leakage_gain": self.leakage_gain,
                "projection_bound": self.projection_bound}

    def describe(self) -> dict:
        return {
            **super().describe(),
            "basis": self.basis.name,
            "terms": self.basis.terms,
            "basis_window": list(self.basis.window),
            "gamma": self.gamma,
            "lambda": self.lam,
            "beta": self.beta,
            "seed": self.seed,
            "initial_coefficients": self.p0.tolist(),
            "leakage": self.leakage,
            "leakage_gain": self.leakage_gain,
            "projection_bound": self.projection_bound,
        }


#: Names of lcp-control 0.1 (DeprecationWarning).
__getattr__ = renamed_attributes(__name__, {
    "LegendreRobustController": "lcp_control.control.legendre:LegendreRobustLaw",
})
