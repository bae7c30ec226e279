"""derive/algebra.py's solver: Cramer's rule on square linear systems, solve otherwise."""

import pytest
import sympy as sp
from trackslip_gen.derive.algebra import DerivationError, solve_unique

x, y, a, b = sp.symbols("x y a b", real=True)


def test_a_square_linear_system_gives_the_unique_solution_cancelled():
    solution = solve_unique([a * x + y - 1, x - b * y], [x, y], "toy")
    expected = [b / (a * b + 1), 1 / (a * b + 1)]
    assert [sp.cancel(s - e) for s, e in zip(solution, expected, strict=True)] == [0, 0]
    assert solution == [sp.cancel(e) for e in expected]  # the normal form solve's callers factor


def test_a_singular_linear_system_is_a_derivation_error_naming_the_step():
    with pytest.raises(DerivationError, match="toy step: no unique solution for x, y"):
        solve_unique([a * x + a * y - 1, x + y - b], [x, y], "toy step")


def test_a_nonlinear_system_goes_to_solve():
    c = sp.Symbol("c", positive=True)
    assert solve_unique([sp.exp(x) - c], [x], "toy") == [sp.log(c)]
    with pytest.raises(DerivationError, match="no unique solution"):
        solve_unique([x**2 - a], [x], "toy")
