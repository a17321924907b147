"""Orthogonal function bases ξ(t) ∈ R^m for the bound estimate η̂(t) = P̂ᵀ ξ(t) (eq. 11).

A basis lives on a time window [t_start, t_end]. Polynomial bases map it onto [-1, 1] with
τ = 2 (t − t_start)/(t_end − t_start) − 1; outside the window τ is clamped, so ξ holds its end
value instead of growing without bound.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from lcp_control.core.exceptions import ParameterError

#: Largest number of terms a basis accepts (the three-term recurrences stay exact far beyond;
#: the bound keeps a typo such as terms=10**6 from allocating gigabytes).
MAX_TERMS = 1000


class Basis(ABC):
    """m basis functions of time on a window.

    Args:
        terms: Number of functions m (≥ 1).
        window: (t_start, t_end) in seconds, t_end > t_start.
    """

    #: Short name used by the CLI and in result files.
    name: str = ""

    def __init__(self, terms: int, window: tuple[float, float]) -> None:
        if isinstance(terms, bool) or not isinstance(terms, (int, np.integer)):
            raise ParameterError(f"terms={terms!r}: expected a whole number of basis functions")
        if not 1 <= terms <= MAX_TERMS:
            raise ParameterError(f"terms={terms}: expected 1 ≤ terms ≤ {MAX_TERMS}")
        t_start, t_end = (float(w) for w in window)
        if not (np.isfinite(t_start) and np.isfinite(t_end) and t_end > t_start):
            raise ParameterError(
                f"window={window!r}: expected finite (t_start, t_end) with t_end > t_start [s]"
            )
        self.terms = int(terms)
        self.window = (t_start, t_end)

    def normalised_time(self, t: np.ndarray | float) -> np.ndarray:
        """τ ∈ [-1, 1] for time(s) t [s] (clamped outside the window)."""
        t_start, t_end = self.window
        tau = 2.0 * (np.asarray(t, dtype=float) - t_start) / (t_end - t_start) - 1.0
        return np.clip(tau, -1.0, 1.0)

    def table(self, times: np.ndarray) -> np.ndarray:
        """ξ at every time of ``times``: array of shape (len(times), m)."""
        times = np.atleast_1d(np.asarray(times, dtype=float))
        out = np.empty((self.terms, times.size))
        self._fill(times, out)
        return out.T.copy()

    def values(self, t: float, out: np.ndarray | None = None) -> np.ndarray:
        """ξ(t) ∈ R^m at one time t [s]; written into ``out`` (shape (m, 1) or (m,)) if given."""
        if out is None:
            out = np.empty(self.terms)
        self._fill(np.array([float(t)]), out.reshape(self.terms, 1))
        return out

    @abstractmethod
    def _fill(self, times: np.ndarray, out: np.ndarray) -> None:
        """Write ξ_k(times) into row k of ``out`` (shape (m, len(times))) by a recurrence."""

    def __repr__(self) -> str:
        return f"{type(self).__name__}(terms={self.terms}, window={self.window})"
