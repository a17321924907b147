"""Legendre polynomials P_0 … P_{m−1} of normalised time."""

from __future__ import annotations

from lcp_control.control.bases.recurrence import ThreeTermBasis


class LegendreBasis(ThreeTermBasis):
    """ξ_k(t) = P_k(τ(t)), the Legendre polynomials, orthogonal on [-1, 1] with weight 1.

    Bonnet's recurrence (k+1) P_{k+1} = (2k+1) τ P_k − k P_{k−1}.
    """

    name = "legendre"

    def coefficients(self, k: int) -> tuple[float, float]:
        return (2 * k + 1) / (k + 1), k / (k + 1)
