"""SymPy -> CasADi bridge: numeric agreement on random expressions, structure, errors."""

from __future__ import annotations

import itertools
import math

import casadi as ca
import numpy as np
import pytest
import sympy as sp
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from trackslip_gen.bridge import UnsupportedExpression, to_casadi

X, Y, Z = sp.symbols("x y z", real=True)
SYMBOLS = (X, Y, Z)
SX = {s: ca.SX.sym(s.name) for s in SYMBOLS}

# Random expression trees, built only from forms whose value is real for real inputs (SymPy
# still writes atan2 of two constants with I, −I·log(…): the test skips those, which the
# real-valued bridge refuses by design: test_unsupported_nodes_are_named). Each node records
# its value, evaluated in float as built, which bounds the magnitude of every intermediate
# (the rounding-error scale).
LEAVES = st.sampled_from(SYMBOLS) | st.sampled_from(
    [sp.Integer(2), sp.Integer(-3), sp.Rational(1, 3), sp.Rational(-5, 4), sp.Float(0.7),
     sp.pi, sp.E])
SAFE = sp.Rational(1, 2)
UNARY = [
    sp.sin, sp.cos, sp.atan, lambda a: sp.tan(sp.sin(a)), lambda a: sp.exp(sp.sin(a)),
    lambda a: sp.log(a**2 + SAFE), lambda a: sp.sqrt(a**2 + SAFE), sp.Abs, sp.sign, lambda a: -a,
    lambda a: a**2, lambda a: a**3, lambda a: a**4, lambda a: 1 / (a**2 + SAFE),
    lambda a: (a**2 + SAFE) ** sp.Rational(3, 2), lambda a: (a**2 + SAFE) ** sp.Rational(-5, 2),
    lambda a: (a**2 + SAFE) ** sp.Rational(1, 3), lambda a: (a**2 + SAFE) ** -2.5,
    lambda a: (a**2 + SAFE) ** 0.3, lambda a: a / 3, lambda a: a / 8,
]
BINARY = [
    lambda a, b: a + b, lambda a, b: a - b, lambda a, b: a * b,
    lambda a, b: a / (b**2 + SAFE), lambda a, b: sp.atan2(a, b**2 + SAFE),
    lambda a, b: (a**2 + SAFE) ** sp.sin(b), lambda a, b: 2 * a * b / 5 - a / b**2,
    sp.Min, sp.Max,
]
EXPRESSIONS = st.recursive(
    LEAVES,
    lambda children: (
        st.tuples(st.sampled_from(UNARY), children).map(lambda t: t[0](t[1]))
        | st.tuples(st.sampled_from(BINARY), children, children).map(lambda t: t[0](t[1], t[2]))
    ),
    max_leaves=8,
)
POINTS = st.tuples(*(st.floats(-2.0, 2.0) for _ in SYMBOLS))


def casadi_value(expr: sp.Expr, point: tuple[float, ...]) -> float:
    f = ca.Function("f", [SX[s] for s in SYMBOLS], [to_casadi(expr, SX)])
    return float(f(*point))


def scale(expr: sp.Expr, point: tuple[float, ...]) -> float:
    """Largest magnitude over all sub-expressions at the point (bounds rounding errors)."""
    values = []
    for sub in sp.preorder_traversal(expr):
        if isinstance(sub, sp.Expr) and not isinstance(sub, sp.Symbol):
            with np.errstate(all="ignore"):
                values.append(abs(float(sp.lambdify(SYMBOLS, sub, modules="numpy")(
                    *map(np.float64, point)))))
    assume(all(math.isfinite(v) for v in values))  # no infinite intermediate (e.g. 1/0)
    return max([1.0, *values])


@pytest.mark.slow
@settings(max_examples=200, deadline=None)
@given(EXPRESSIONS, POINTS)
def test_casadi_matches_sympy_lambdify(expr, point):
    assume(not expr.has(sp.zoo, sp.oo, sp.nan))  # SymPy folded a constant division by zero
    assume(not expr.has(sp.I))  # SymPy's complex form of a real constant (atan2 of constants)
    with np.errstate(all="ignore"):
        reference = float(sp.lambdify(SYMBOLS, expr, modules="numpy")(*map(np.float64, point)))
    assume(math.isfinite(reference))
    got = casadi_value(expr, point)
    assert abs(got - reference) <= 1e-12 * scale(expr, point), (got, reference)


PIECEWISE = [
    sp.Piecewise((X, (X < Y) | (Y >= 1)), (Y * 2, sp.Ne(X, Y)), (0, True)),
    sp.Piecewise((X * Y, (X <= Y) & ~sp.Eq(X, 1)), (-Y, X > 0), (X, True)),
    sp.Piecewise((sp.sin(X), sp.ITE(X > 0, Y > 0, Y < -1)), (sp.Min(X, Y, Z), True)),
    sp.Max(X, 2 * Y) - sp.Min(Z, X),
]


@pytest.mark.parametrize("expr", PIECEWISE)
def test_piecewise_and_logic_match_sympy(expr):
    """Conditions, Min/Max, ITE: CasADi's value equals SymPy's exact one at points on and
    off every boundary."""
    values = (-1.5, -1.0, 0.0, 0.5, 1.0, 2.0)
    f = ca.Function("f", [SX[s] for s in SYMBOLS], [to_casadi(expr, SX)])
    for point in itertools.product(values, repeat=3):
        expected = float(expr.subs(dict(zip(SYMBOLS, map(sp.Float, point), strict=True))))
        assert float(f(*point)) == pytest.approx(expected, rel=1e-15, abs=0), point


@pytest.mark.parametrize(
    ("expr", "expected"),
    [
        (X**2, "sq(x)"),
        (X**3, "(x*sq(x))"),
        (X**-1, "(1./x)"),
        (X ** sp.Rational(3, 2), "(x*sqrt(x))"),
        (X ** sp.Rational(-1, 2), "(1./sqrt(x))"),
        (X**2.5, "(sq(x)*sqrt(x))"),
        (X / 4, "(0.25*x)"),
        (2 * X / 3, "((2.*x)/3)"),
        (X - Y, "(x-y)"),
        (X**Y, "pow(x,y)"),
        (Y**2 / (5 * X**3), "(sq(y)/(5*(x*sq(x))))"),
    ],
)
def test_structure_of_powers_and_quotients(expr, expected):
    assert str(to_casadi(expr, SX)) == expected


def test_powers_use_repeated_squaring():
    f = ca.Function("f", [SX[X]], [to_casadi(X**13, SX)])
    assert f.n_instructions() - 2 == 5  # x^2, x^4, x^8 and two products
    assert float(f(1.1)) == pytest.approx(1.1**13, rel=1e-15)


def test_matrix_keeps_shape_and_is_dense():
    m = sp.Matrix([[X, 0], [sp.sin(Y), 1], [X * Y, sp.pi]])
    result = to_casadi(m, SX)
    assert result.shape == (3, 2) and result.nnz() == 6
    f = ca.Function("f", [SX[X], SX[Y]], [result])
    expected = np.array(m.subs({X: 0.5, Y: -1.5}).evalf(), dtype=float)
    np.testing.assert_allclose(np.array(f(0.5, -1.5)), expected, rtol=1e-15)


def test_shared_subexpressions_are_translated_once():
    s = sp.sin(X + Y)
    f = ca.Function("f", [SX[X], SX[Y]], [to_casadi(s * s + 3 * s, SX)])
    sines = [k for k in range(f.n_instructions()) if f.instruction_id(k) == ca.OP_SIN]
    assert len(sines) == 1


@pytest.mark.parametrize(
    ("expr", "pattern"),
    [
        (sp.asin(X), r"SymPy asin node to CasADi: asin\(x\)"),
        (sp.Function("g")(X) + 1, r"SymPy undefined function g node to CasADi: g\(x\)"),
        (sp.I * X, r"SymPy ImaginaryUnit node to CasADi: I"),
        (sp.oo * X, r"SymPy Infinity node"),
        (sp.Piecewise((X, X > 0)), r"Piecewise that is undefined where x > 0 is false"),
        (sp.Derivative(sp.Function("h")(X), X), r"SymPy Derivative node"),
        (X ** (2 * sp.I), r"SymPy ImaginaryUnit node to CasADi: I"),
    ],
)
def test_unsupported_nodes_are_named(expr, pattern):
    with pytest.raises(UnsupportedExpression, match=pattern):
        to_casadi(expr, SX)
    assert issubclass(UnsupportedExpression, ValueError)


def test_missing_symbol_is_named():
    w = sp.Symbol("w")
    with pytest.raises(ValueError, match=r"free symbol\(s\) w missing .*mapped: x, y, z"):
        to_casadi(X + w, SX)
    with pytest.raises(ValueError, match="missing"):
        to_casadi(sp.Matrix([X, w]), SX)


def test_mapping_values_must_be_scalar_sx():
    with pytest.raises(ValueError, match=r"mapping\[x\] must be a 1x1 casadi.SX"):
        to_casadi(X, {X: ca.SX.sym("v", 2)})
