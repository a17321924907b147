"""Chebyshev polynomials of the first kind T_0 … T_{m−1} of normalised time."""

from __future__ import annotations

from lcp_control.control.bases.recurrence import ThreeTermBasis


class ChebyshevBasis(ThreeTermBasis):
    """ξ_k(t) = T_k(τ(t)), orthogonal on [-1, 1] with weight 1/√(1 − τ²).

    Recurrence T_{k+1} = 2 τ T_k − T_{k−1}.
    """

    name = "chebyshev"

    def coefficients(self, k: int) -> tuple[float, float]:
        return 2.0, 1.0
