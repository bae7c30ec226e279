"""SymPy's ``factor`` with its multivariate integer core done by FLINT (python-flint).

``sympy.factor`` reduces every polynomial it factors to one over the integers and hands it,
when it has several variables, to ``factortools.dmp_zz_factor``: Wang's EEZ algorithm in
pure Python, most of the time of the derivation's normal forms (``derive/algebra.simplified``,
the claims' ``tidy``). FLINT's ``fmpz_mpoly.factor`` computes the same factorisation in C.
The irreducible factors of a polynomial over Z are unique up to order and sign; both sides
make each factor's leading coefficient (lexicographic, SymPy's variable order) positive,
put the sign in the content and order the factors with SymPy's ``_sort_factors``, so
`zz_factor` returns what ``dmp_zz_factor`` returns (tests/test_factoring.py checks it
against SymPy's own on random products) and the derivation's results are unchanged.

`flint_factoring` swaps it in for the duration of a block: SymPy itself is left as it was
for everything else in the process.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

import flint
from sympy.polys import factortools
from sympy.polys.densebasic import dmp_from_dict, dmp_to_dict, dmp_zero_p

SYMPY_ZZ_FACTOR = factortools.dmp_zz_factor  # SymPy's own, also the univariate path


def zz_factor(f: list, u: int, K: object) -> tuple[object, list[tuple[list, int]]]:
    """``dmp_zz_factor(f, u, K)``: the content of ``f`` (a dense polynomial over Z in u + 1
    variables), with its sign, and its irreducible factors with multiplicities."""
    if not u:
        return SYMPY_ZZ_FACTOR(f, u, K)
    if dmp_zero_p(f, u):
        return K.zero, []
    context = flint.fmpz_mpoly_ctx.get(tuple(f"x{k}" for k in range(u + 1)), "lex")
    content, factors = context.from_dict({m: int(c) for m, c in dmp_to_dict(f, u).items()}).factor()
    return K(int(content)), factortools._sort_factors(
        [(dmp_from_dict({m: K(int(c)) for m, c in g.to_dict().items()}, u, K), k) for g, k in factors])


@contextlib.contextmanager
def flint_factoring() -> Iterator[None]:
    """Within the block, SymPy factors multivariate integer polynomials by `zz_factor`."""
    previous = factortools.dmp_zz_factor
    factortools.dmp_zz_factor = zz_factor
    try:
        yield
    finally:
        factortools.dmp_zz_factor = previous
