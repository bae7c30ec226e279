"""Fast, targeted simplification (``sympy.simplify`` is slow on trigonometric forms)."""

import sympy as sp


def simplified(expr: sp.Expr | sp.MatrixBase) -> sp.Expr | sp.MatrixBase:
    """Entry-wise cancel, trigsimp and factor: enough for the rational-trigonometric forms here."""
    if isinstance(expr, sp.MatrixBase):
        return expr.applyfunc(simplified)
    return sp.factor(sp.trigsimp(sp.cancel(sp.expand(expr))))
