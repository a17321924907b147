"""Orthogonal bases for the uncertainty-bound estimate η̂ = P̂ᵀ ξ(t)."""

from __future__ import annotations

from ..exceptions import ParameterError
from .basis import MAX_TERMS, Basis
from .chebyshev import ChebyshevBasis
from .fourier import FourierBasis
from .legendre import LegendreBasis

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
