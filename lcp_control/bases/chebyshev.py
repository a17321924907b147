"""Chebyshev polynomials of the first kind T_0 … T_{m−1} of normalised time."""

from __future__ import annotations

import numpy as np

from .basis import Basis


class ChebyshevBasis(Basis):
    """ξ_k(t) = T_k(τ(t)), orthogonal on [-1, 1] with weight 1/√(1 − τ²).

    Recurrence T_{k+1} = 2 τ T_k − T_{k−1}.
    """

    name = "chebyshev"

    def _fill(self, times: np.ndarray, out: np.ndarray) -> None:
        tau = self.normalised_time(times)
        out[0] = 1.0
        if self.terms > 1:
            out[1] = tau
        for k in range(1, self.terms - 1):
            np.multiply(tau, out[k], out=out[k + 1])
            out[k + 1] *= 2.0
            out[k + 1] -= out[k - 1]
