"""FLINT's multivariate factorisation (trackslip_gen.factoring) against SymPy's own."""

from __future__ import annotations

import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st
from sympy.polys import factortools
from sympy.polys.domains import ZZ
from sympy.polys.rings import ring

from trackslip_gen.factoring import SYMPY_ZZ_FACTOR, flint_factoring, zz_factor

R, x, y, z = ring("x, y, z", ZZ)
TERMS = st.lists(st.tuples(st.integers(-4, 4), st.integers(0, 2), st.integers(0, 2), st.integers(0, 2)),
                 min_size=1, max_size=4)


def _polynomial(terms: list[tuple[int, int, int, int]]):
    return sum((c * x**i * y**j * z**k for c, i, j, k in terms), R.zero)


@settings(max_examples=150, deadline=None)
@given(st.lists(TERMS, min_size=1, max_size=3), st.integers(1, 2))
def test_the_factors_are_sympys_own(factors, power):
    f = R.one
    for terms in factors:
        f *= _polynomial(terms)
    f = f**power
    dense = f.to_dense()
    assert zz_factor(dense, 2, ZZ) == SYMPY_ZZ_FACTOR(dense, 2, ZZ)


def test_signs_contents_and_repeated_factors_are_sympys():
    for f in (-6 * (x - y) ** 2 * (y + 2 * z) * z, 5 * R.one, (2 * x * y - 4) ** 3, -(y**2) + z):
        dense = f.to_dense()
        assert zz_factor(dense, 2, ZZ) == SYMPY_ZZ_FACTOR(dense, 2, ZZ)
    assert zz_factor(R.zero.to_dense(), 2, ZZ) == (0, [])


def test_sympy_is_itself_again_after_the_block_even_after_an_error():
    a, b = sp.symbols("a b")
    expr = sp.expand((a - b) ** 2 * (a + 2 * b))
    with flint_factoring():
        assert factortools.dmp_zz_factor is zz_factor
        inside = sp.factor(expr)
    assert factortools.dmp_zz_factor is SYMPY_ZZ_FACTOR
    assert inside == sp.factor(expr) == (a - b) ** 2 * (a + 2 * b)
    with pytest.raises(RuntimeError), flint_factoring():
        raise RuntimeError
    assert factortools.dmp_zz_factor is SYMPY_ZZ_FACTOR
