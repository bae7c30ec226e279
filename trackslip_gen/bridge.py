"""SymPy → CasADi SX translation.

`to_casadi` walks a SymPy expression (or Matrix) bottom-up and builds the same
expression in CasADi SX, sharing every repeated SymPy sub-expression.  Only a
small, explicit set of node types is translated; anything else raises
`UnsupportedExpression` so that a new construct in the derivation fails loudly
instead of being approximated.
"""

from __future__ import annotations

import functools
import operator
from collections.abc import Callable, Mapping

import casadi as ca
import sympy as sp
from sympy.core.function import AppliedUndef

__all__ = ["UnsupportedExpression", "to_casadi"]

# SymPy function class -> (CasADi function, number of arguments)
_FUNCTIONS: dict[type, tuple[Callable[..., ca.SX], int]] = {
    sp.sin: (ca.sin, 1),
    sp.cos: (ca.cos, 1),
    sp.tan: (ca.tan, 1),
    sp.exp: (ca.exp, 1),
    sp.log: (ca.log, 1),
    sp.atan: (ca.atan, 1),  # SymPy rewrites atan2(y, x) with x > 0 as atan(y/x)
    sp.atan2: (ca.atan2, 2),
    sp.Abs: (ca.fabs, 1),
    sp.floor: (ca.floor, 1),
    sp.sign: (ca.sign, 1),
}
# Comparisons and logic (1 for true, 0 for false) for the conditions of a Piecewise
_RELATIONS: dict[type, Callable[[ca.SX, ca.SX], ca.SX]] = {
    sp.StrictLessThan: operator.lt,
    sp.LessThan: operator.le,
    sp.StrictGreaterThan: operator.gt,
    sp.GreaterThan: operator.ge,
    sp.Equality: operator.eq,
    sp.Unequality: operator.ne,
}
_VARIADIC: dict[type, Callable[[ca.SX, ca.SX], ca.SX]] = {
    sp.Min: ca.fmin,
    sp.Max: ca.fmax,
    sp.And: ca.logic_and,
    sp.Or: ca.logic_or,
}


class UnsupportedExpression(ValueError):  # noqa: N818 (name fixed by the public API)
    """A SymPy node that the bridge does not translate."""


def to_casadi(expr: sp.Expr | sp.MatrixBase, mapping: Mapping[sp.Symbol, ca.SX]) -> ca.SX:
    """Translate `expr` into CasADi SX, replacing each symbol by `mapping[symbol]`.

    A Matrix gives a dense SX of the same shape; a scalar gives a 1x1 SX.
    Raises `UnsupportedExpression` for a node type outside the supported set and
    `ValueError` for a free symbol missing from `mapping`.
    """
    for symbol, value in mapping.items():
        if not (isinstance(value, ca.SX) and value.shape == (1, 1)):
            raise ValueError(f"mapping[{symbol}] must be a 1x1 casadi.SX, got {value!r}")
    translator = _Translator(mapping)
    if isinstance(expr, sp.MatrixBase):
        _check_symbols(expr.free_symbols, mapping)
        rows, cols = expr.shape
        entries = [translator.visit(expr[i, j]) for j in range(cols) for i in range(rows)]
        if not entries:
            return ca.SX(rows, cols)
        return ca.reshape(ca.vertcat(*entries), rows, cols)
    expr = sp.sympify(expr)
    _check_symbols(expr.free_symbols, mapping)
    return translator.visit(expr)


def _check_symbols(symbols: set[sp.Basic], mapping: Mapping[sp.Symbol, ca.SX]) -> None:
    missing = sorted(str(s) for s in symbols if s not in mapping)
    if missing:
        raise ValueError(
            f"free symbol(s) {', '.join(missing)} missing from the CasADi mapping "
            f"(mapped: {', '.join(sorted(str(s) for s in mapping)) or 'none'})"
        )


def _is_power_of_two(n: int) -> bool:
    return n > 0 and n & (n - 1) == 0


class _Translator:
    """Memoised bottom-up translation; one instance per `to_casadi` call."""

    def __init__(self, mapping: Mapping[sp.Symbol, ca.SX]) -> None:
        self._memo: dict[sp.Basic, ca.SX] = dict(mapping)

    def visit(self, node: sp.Basic) -> ca.SX:
        try:
            return self._memo[node]
        except KeyError:
            pass
        result = self._translate(node)
        self._memo[node] = result
        return result

    def _translate(self, node: sp.Basic) -> ca.SX:
        if isinstance(node, sp.Number | sp.NumberSymbol) and node.is_finite:
            return ca.SX(float(node))
        if isinstance(node, sp.Add):
            return self._add(node)
        if isinstance(node, sp.Mul):
            return self._mul(node)
        if isinstance(node, sp.Pow):
            exponent = _exact_exponent(node.exp)
            if exponent.is_negative and exponent.is_Rational:
                return 1 / self._reciprocal(node.base, exponent)
            return self._power(node.base, exponent)
        function, arity = _FUNCTIONS.get(type(node), (None, 0))
        if function is not None and len(node.args) == arity:
            return function(*(self.visit(arg) for arg in node.args))
        if type(node) in _RELATIONS:
            return _RELATIONS[type(node)](self.visit(node.lhs), self.visit(node.rhs))
        if type(node) in _VARIADIC:
            return functools.reduce(_VARIADIC[type(node)], (self.visit(a) for a in node.args))
        if isinstance(node, sp.Not):
            return ca.logic_not(self.visit(node.args[0]))
        if isinstance(node, sp.logic.boolalg.BooleanAtom):
            return ca.SX(1.0 if node else 0.0)
        if isinstance(node, sp.ITE):
            return ca.if_else(*(self.visit(a) for a in node.args))
        if isinstance(node, sp.Piecewise):
            return self._piecewise(node.args)
        kind = type(node).__name__
        if isinstance(node, AppliedUndef):
            kind = f"undefined function {kind}"
        raise UnsupportedExpression(f"cannot translate SymPy {kind} node to CasADi: {_short(node)}")

    def _piecewise(self, pieces: tuple[tuple[sp.Expr, sp.Basic], ...]) -> ca.SX:
        """(value, condition) pairs, the first true condition selecting; the last must be
        True (a Piecewise defined everywhere)."""
        (value, condition), rest = pieces[0], pieces[1:]
        if condition is sp.true:
            return self.visit(value)
        if not rest:
            raise UnsupportedExpression(f"cannot translate a Piecewise that is undefined where "
                                        f"{_short(condition)} is false")
        return ca.if_else(self.visit(condition), self.visit(value), self._piecewise(rest))

    def _add(self, node: sp.Add) -> ca.SX:
        positive, negative = [], []
        for term in node.args:
            if term.could_extract_minus_sign():
                negative.append(self.visit(-term))
            else:
                positive.append(self.visit(term))
        result = functools.reduce(operator.add, positive) if positive else -negative.pop(0)
        for term in negative:
            result = result - term
        return result

    def _mul(self, node: sp.Mul) -> ca.SX:
        coeff, factors = node.as_coeff_mul()
        numerator, denominator = [], []
        for factor in factors:
            exponent = _exact_exponent(factor.exp) if isinstance(factor, sp.Pow) else None
            if exponent is not None and exponent.is_negative and exponent.is_Rational:
                denominator.append(self._reciprocal(factor.base, exponent))
            else:
                numerator.append(self.visit(factor))
        negate = coeff.is_negative
        coeff = abs(coeff)
        if coeff.is_Rational and not _is_power_of_two(int(coeff.q)):
            if coeff.p != 1:
                numerator.insert(0, ca.SX(float(coeff.p)))
            denominator.insert(0, ca.SX(float(coeff.q)))
        elif coeff != 1:
            numerator.insert(0, ca.SX(float(coeff)))
        result = functools.reduce(operator.mul, numerator) if numerator else ca.SX(1.0)
        if denominator:
            result = result / functools.reduce(operator.mul, denominator)
        return -result if negate else result

    def _reciprocal(self, base: sp.Expr, exponent: sp.Expr) -> ca.SX:
        """`base**-exponent` for a negative rational exponent, shared through the memo."""
        return self.visit(sp.Pow(base, -exponent, evaluate=False))

    def _power(self, base: sp.Expr, exponent: sp.Expr) -> ca.SX:
        """`base**exponent` with integer and half-integer powers as products and sqrt."""
        b = self.visit(base)
        if exponent.is_Integer and exponent > 0:
            return _integer_power(b, int(exponent))
        if exponent.is_Rational and exponent.q == 2:
            root = ca.sqrt(b)
            whole = int(exponent.p) // 2
            return root if whole == 0 else _integer_power(b, whole) * root
        if exponent.is_Rational or exponent.is_Float:
            return ca.constpow(b, ca.SX(float(exponent)))
        return ca.power(b, self.visit(exponent))


def _exact_exponent(exponent: sp.Expr) -> sp.Expr:
    """A Float exponent that is an integer or half-integer, as the exact Rational."""
    if exponent.is_Float:
        exact = sp.Rational(float(exponent))
        if exact.q <= 2:
            return exact
    return exponent


def _integer_power(base: ca.SX, n: int) -> ca.SX:
    """`base**n` for n >= 1 by repeated squaring (CasADi turns x*x into sq(x))."""
    result = None
    square = base
    while True:
        if n & 1:
            result = square if result is None else result * square
        n >>= 1
        if not n:
            return result
        square = square * square


def _short(node: sp.Basic, limit: int = 200) -> str:
    text = str(node)
    return text if len(text) <= limit else text[: limit - 3] + "..."
