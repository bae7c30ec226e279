"""Fast, targeted simplification (``sympy.simplify`` is slow on trigonometric forms)."""

import sympy as sp


def simplified(expr: sp.Expr | sp.MatrixBase) -> sp.Expr | sp.MatrixBase:
    """Entry-wise cancel, trigsimp and factor: enough for the rational-trigonometric forms here."""
    if isinstance(expr, sp.MatrixBase):
        return expr.applyfunc(simplified)
    return sp.factor(sp.trigsimp(sp.cancel(sp.expand(expr))))


class DerivationError(RuntimeError):
    """A step of the derivation has no (unique) result, e.g. a singular system."""


def solve_unique(equations: list[sp.Expr], unknowns: list[sp.Basic], what: str) -> list[sp.Expr]:
    """The unique solution of ``equations = 0`` for ``unknowns``, in their order.

    ``what`` names the step for the error raised when there is none or many.
    """
    solutions = sp.solve(equations, unknowns, dict=True)
    if len(solutions) != 1 or set(solutions[0]) != set(unknowns):
        raise DerivationError(f"{what}: no unique solution for {', '.join(map(str, unknowns))}")
    return [solutions[0][x] for x in unknowns]
