"""The built-in laws as factories of the law registry (:mod:`lcp_control.control.registry`).

Each is ``factory(nominal, kp, **parameters) -> Law``, like every registered law; its
keyword parameters, with their defaults and units, are the law's ``law.parameters``. A
keyword named in :data:`lcp_control.control.registry.CONTEXT` (``duration``, ``true_plant``,
``disturbance_norm``) is not a parameter: the run supplies it.
"""

from __future__ import annotations

import numpy as np

from lcp_control.control.bases import make_basis
from lcp_control.control.conventional import ConventionalRobustLaw
from lcp_control.control.legendre import LegendreRobustLaw
from lcp_control.control.nominal import NominalModel
from lcp_control.control.task_space import TaskSpaceLaw
from lcp_control.model.validation import check_number, check_whole


def legendre(
    nominal: NominalModel,
    kp: float,
    *,
    gamma: float = 3e4,
    lam: float = 1e-4,
    beta: float = 0.0,
    terms: int = 11,
    basis: str = "legendre",
    basis_horizon: float | None = None,
    initial_scale: float = 0.01,
    seed: int = 0,
    leakage: str = "none",
    leakage_gain: float = 0.0,
    projection_bound: float | None = None,
    duration: float,
) -> LegendreRobustLaw:
    """The paper's robust law, eq. (9)–(19): u_r from the bound η̂ = P̂ᵀξ(τ) estimated online.

    Args:
        gamma: γ of the adaptation dP̂/dt = γ ξ ‖μ‖ (eq. 18) [V²/m²]. The paper's γ = 1000 is
            in its own units; in SI on the SCARA it leaves η̂ at most 0.11 V and the nominal
            run that of u_r = 0 (docs/model/choices.md).
        lam: λ of the robust term's boundary layer (eq. 17) [m²/s], compared with η‖μ‖.
        beta: β [1/s]; 0 keeps the boundary layer, so the voltage stays smooth.
        terms: Number of basis functions m.
        basis: ``legendre`` (the paper's), ``chebyshev`` or ``fourier``.
        basis_horizon: ξ is evaluated on τ = 2t/H − 1 over the window [0, H] [s]
            (none: the run's duration, the paper's finite-time estimate).
        initial_scale: P̂(0) ~ U[0, initial_scale) per coefficient [V], from ``seed``.
        seed: Seed of P̂(0) (the paper's random start).
        leakage: Adaptation of P̂: ``none`` (the paper's eq. 18), or the extensions ``sigma``
            (dP̂/dt gains −σP̂), ``e-mod`` (−σ‖μ‖P̂), ``projection`` (onto ‖P̂‖ ≤ the bound).
        leakage_gain: σ of the leakage [1/s for sigma, V·s/m² for e-mod].
        projection_bound: The bound of ``projection`` [V].
        duration: The run's length [s] (supplied by the run).
    """
    if basis_horizon is not None:
        check_number("law.basis_horizon", basis_horizon)
    check_whole("law.seed", seed)
    window = (0.0, duration if basis_horizon is None else basis_horizon)
    return LegendreRobustLaw(
        nominal, make_basis(basis, terms, window), kp, gamma=gamma, lam=lam, beta=beta,
        initial_scale=initial_scale, seed=seed, leakage=leakage, leakage_gain=leakage_gain,
        projection_bound=np.inf if projection_bound is None else projection_bound,
    )


def no_robust(nominal: NominalModel, kp: float) -> TaskSpaceLaw:
    """The same law with u_r = 0: the nominal task-space voltage law alone."""
    return TaskSpaceLaw(nominal, kp)


def conventional(
    nominal: NominalModel,
    kp: float,
    *,
    lam: float = 1e-4,
    beta: float = 0.0,
    disturbance_bound: float | None = None,
    bound_norm: str = "frobenius",
    true_plant,
    disturbance_norm: float,
) -> ConventionalRobustLaw:
    """The conventional robust law with the known bound η(t) of eq. (8), which needs the true
    robot and motors (it is the law with the known bound) and feedback X, q, Ẋ, I_a, İ_a.

    Args:
        lam: λ of the boundary layer [m²/s].
        beta: β [1/s].
        disturbance_bound: The bound φ̄ [V] stated to the law (none: the true max ‖φ(t)‖ of
            the run, ``disturbance_norm``).
        bound_norm: The norm of the model-error matrix in eq. (8): ``frobenius`` (an upper
            bound of the induced 2-norm) or ``spectral`` (the induced 2-norm, the tight bound).
        true_plant: The true plant (supplied by the run).
        disturbance_norm: The true max ‖φ(t)‖ [V] of the run (supplied by the run).
    """
    bound = disturbance_norm if disturbance_bound is None else float(disturbance_bound)
    return ConventionalRobustLaw(
        nominal, true_plant.motors, kp, lam=lam, beta=beta, true_robot=true_plant.robot,
        disturbance_bound=bound, matrix_norm=bound_norm,
    )
