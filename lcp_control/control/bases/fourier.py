"""Truncated Fourier series of time: 1, cos ωt, sin ωt, cos 2ωt, sin 2ωt, …"""

from __future__ import annotations

import numpy as np

from lcp_control.control.bases.basis import Basis


class FourierBasis(Basis):
    """ξ = [1, cos θ, sin θ, cos 2θ, sin 2θ, …] (m terms), θ = π (τ + 1) ∈ [0, 2π].

    The fundamental period is the window length, so the functions are orthogonal over the
    window. cos kθ and sin kθ come from the angle-addition recurrence, one cos/sin per time.
    """

    name = "fourier"

    def _fill(self, times: np.ndarray, out: np.ndarray) -> None:
        theta = np.pi * (self.normalised_time(times) + 1.0)
        out[0] = 1.0
        if self.terms == 1:
            return
        c1, s1 = np.cos(theta), np.sin(theta)
        out[1] = c1
        if self.terms > 2:
            out[2] = s1
        for row in range(3, self.terms, 2):
            c_prev, s_prev = out[row - 2], out[row - 1]
            # cos(k+1)θ = cos kθ cos θ − sin kθ sin θ ; sin(k+1)θ = sin kθ cos θ + cos kθ sin θ
            out[row] = c_prev * c1 - s_prev * s1
            if row + 1 < self.terms:
                out[row + 1] = s_prev * c1 + c_prev * s1
