"""Bases evaluated by recurrence against numpy's polynomial modules and closed forms."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.polynomial import chebyshev, legendre

import lcp_control as lc
from lcp_control.control.bases import make_basis

WINDOW = (0.0, 10.0)


@pytest.mark.parametrize(
    ("cls", "vander"),
    [(lc.LegendreBasis, legendre.legvander), (lc.ChebyshevBasis, chebyshev.chebvander)],
)
@settings(max_examples=50, deadline=None)
@given(terms=st.integers(1, 120), t=st.floats(0.0, 10.0))
def test_polynomial_bases_match_numpy(cls, vander, terms, t):
    basis = cls(terms, WINDOW)
    tau = 2 * t / 10.0 - 1
    expected = vander([tau], terms - 1)[0]
    np.testing.assert_allclose(basis.values(t), expected, atol=1e-10)


def test_fourier_closed_form():
    times = np.linspace(0, 10, 37)
    table = lc.FourierBasis(7, WINDOW).table(times)
    theta = 2 * np.pi * times / 10.0
    expected = np.column_stack([np.ones_like(theta)] + [
        f(k * theta) for k in (1, 2, 3) for f in (np.cos, np.sin)
    ])
    np.testing.assert_allclose(table, expected, atol=1e-12)


def test_legendre_orthogonality_by_gauss_quadrature():
    nodes, weights = legendre.leggauss(40)
    basis = lc.LegendreBasis(19, (-1.0, 1.0))
    table = basis.table(nodes)
    gram = table.T @ (weights[:, None] * table)
    np.testing.assert_allclose(gram, np.diag(2.0 / (2 * np.arange(19) + 1)), atol=1e-13)


def test_table_equals_pointwise_values():
    basis = lc.LegendreBasis(15, WINDOW)
    times = np.linspace(-1, 11, 50)  # includes times outside the window (clamped)
    table = basis.table(times)
    for k, t in enumerate(times):
        np.testing.assert_array_equal(table[k], basis.values(t))
    np.testing.assert_allclose(table[0], (-1.0) ** np.arange(15))  # τ clamped to -1
    np.testing.assert_allclose(table[-1], np.ones(15))  # τ clamped to +1


@pytest.mark.parametrize(
    ("terms", "window", "message"),
    [
        (0, WINDOW, "terms=0: expected 1 ≤ terms ≤ 1000"),
        (10**6, WINDOW, "terms=1000000: expected 1 ≤ terms ≤ 1000"),
        (2.5, WINDOW, "terms=2.5: expected a whole number"),
        (5, (1.0, 1.0), r"window=\(1.0, 1.0\): expected finite"),
        (5, (0.0, float("inf")), "expected finite"),
    ],
)
def test_bad_basis_parameters(terms, window, message):
    with pytest.raises(lc.ParameterError, match=message):
        lc.LegendreBasis(terms, window)


def test_unknown_basis_lists_available():
    with pytest.raises(lc.ParameterError, match=r"basis 'hermite' is not known.*'chebyshev'"):
        make_basis("hermite", 5, WINDOW)
