"""Bases defined by a three-term recurrence ξ_{k+1} = a_k τ ξ_k − b_k ξ_{k−1}."""

from __future__ import annotations

from abc import abstractmethod

import numpy as np

from lcp_control.control.bases.basis import Basis


class ThreeTermBasis(Basis):
    """Orthogonal polynomials with ξ_0 = 1, ξ_1 = τ and ξ_{k+1} = a_k τ ξ_k − b_k ξ_{k−1}.

    Subclasses give (a_k, b_k) in :meth:`coefficients`. The recurrence is evaluated directly
    (no monomial coefficients are formed), so it is exact to rounding for any number of terms.
    """

    @abstractmethod
    def coefficients(self, k: int) -> tuple[float, float]:
        """(a_k, b_k) of the step from ξ_k to ξ_{k+1}."""

    def _fill(self, times: np.ndarray, out: np.ndarray) -> None:
        tau = self.normalised_time(times)
        out[0] = 1.0
        if self.terms > 1:
            out[1] = tau
        for k in range(1, self.terms - 1):
            a, b = self.coefficients(k)
            np.multiply(tau, out[k], out=out[k + 1])
            out[k + 1] *= a
            out[k + 1] -= b * out[k - 1]
