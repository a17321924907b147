"""Legendre polynomials P_0 … P_{m−1} of normalised time."""

from __future__ import annotations

import numpy as np

from .basis import Basis


class LegendreBasis(Basis):
    """ξ_k(t) = P_k(τ(t)), the Legendre polynomials, orthogonal on [-1, 1] with weight 1.

    Evaluated by Bonnet's three-term recurrence (k+1) P_{k+1} = (2k+1) τ P_k − k P_{k−1},
    which is exact to rounding for any m (no monomial coefficients are formed).
    """

    name = "legendre"

    def _fill(self, times: np.ndarray, out: np.ndarray) -> None:
        tau = self.normalised_time(times)
        out[0] = 1.0
        if self.terms > 1:
            out[1] = tau
        for k in range(1, self.terms - 1):
            np.multiply(tau, out[k], out=out[k + 1])
            out[k + 1] *= (2 * k + 1) / (k + 1)
            out[k + 1] -= (k / (k + 1)) * out[k - 1]
