"""Orthogonal bases for the uncertainty-bound estimate η̂ = P̂ᵀ ξ(t)."""

from __future__ import annotations

from lcp_control.control.bases.basis import MAX_TERMS, Basis
from lcp_control.control.bases.chebyshev import ChebyshevBasis
from lcp_control.control.bases.fourier import FourierBasis
from lcp_control.control.bases.legendre import LegendreBasis
from lcp_control.core.exceptions import ParameterError

BASES: dict[str, type[Basis]] = {
    cls.name: cls for cls in (LegendreBasis, ChebyshevBasis, FourierBasis)
}


def make_basis(name: str, terms: int, window: tuple[float, float]) -> Basis:
    """The basis called ``name`` ('legendre', 'chebyshev' or 'fourier')."""
    try:
        cls = BASES[name]
    except KeyError:
        raise ParameterError(
            f"basis {name!r} is not known; available bases: {sorted(BASES)}"
        ) from None
    return cls(terms, window)


__all__ = [
    "BASES", "MAX_TERMS", "Basis", "ChebyshevBasis", "FourierBasis", "LegendreBasis", "make_basis",
]
