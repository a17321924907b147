"""The toolkit's one damped least-squares solver (compiled), shared by the laws, the inverse
kinematics and the feasibility check.

A leaf module: it imports only the compiled extension, so every layer may use it.
"""

from __future__ import annotations

import math

import numpy as np

from lcp_control import _engine
from lcp_control.core.exceptions import ParameterError


def damped_solve(
    jacobian: np.ndarray, w: np.ndarray, damping: float, singular_threshold: float = math.inf
) -> tuple[np.ndarray, bool]:
    """x with J x ≈ w (the compiled laws call the same C++ function).

    A square J whose smallest singular value is ≥ ``singular_threshold`` is solved exactly (LU);
    otherwise x = Jᵀ (J Jᵀ + δ² I)⁻¹ w with δ = ``damping`` (in the units of J). Returns (x,
    σ_min(J) < ``singular_threshold``). With the default threshold (∞) the damped form is always
    used.
    """
    jac = np.asarray(jacobian, dtype=float)
    if jac.ndim != 2:
        raise ParameterError(f"jacobian has shape {jac.shape}: expected a matrix")
    x, near = _engine.damped_solve(jac, np.asarray(w, dtype=float).reshape(-1), float(damping),
                                   float(singular_threshold))
    return np.asarray(x), bool(near)
