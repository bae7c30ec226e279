"""Fast, targeted simplification (``sympy.simplify`` is slow on trigonometric forms)."""

import sympy as sp
from sympy.solvers.solveset import NonlinearError


def simplified(expr: sp.Expr | sp.MatrixBase) -> sp.Expr | sp.MatrixBase:
    """Entry-wise cancel, trigsimp and factor: enough for the rational-trigonometric forms here."""
    if isinstance(expr, sp.MatrixBase):
        return expr.applyfunc(simplified)
    return sp.factor(trig_reduced(sp.cancel(sp.expand(expr))))


def _is_sine_power(x: sp.Basic) -> bool:
    return x.is_Pow and isinstance(x.base, sp.sin) and x.exp.is_Integer and x.exp >= 2


def trig_reduced(expr: sp.Expr) -> sp.Expr:
    """``expr`` free of sines and cosines when sin²x + cos²x = 1 makes it so, else ``trigsimp``.

    Writing every sin(x)ⁿ, n ≥ 2, as (1 − cos²x)^(n//2)·sin(x)^(n%2) and cancelling is what
    trigsimp achieves on the forms here, at a fraction of its time: a rational function of
    the other symbols, which factors to the same normal form. When a sine or cosine remains,
    trigsimp decides.
    """
    def lowered(x: sp.Pow) -> sp.Expr:
        return (1 - sp.cos(x.base.args[0]) ** 2) ** (x.exp // 2) * x.base ** (x.exp % 2)

    reduced = sp.cancel(sp.expand(expr.replace(_is_sine_power, lowered)))
    return sp.trigsimp(expr) if reduced.has(sp.sin, sp.cos) else reduced


class DerivationError(RuntimeError):
    """A step of the derivation has no (unique) result, e.g. a singular system."""


def solve_unique(equations: list[sp.Expr], unknowns: list[sp.Basic], what: str,
                 simplify: bool = True) -> list[sp.Expr]:
    """The unique solution of ``equations = 0`` for ``unknowns``, in their order.

    ``what`` names the step for the error raised when there is none or many. A square
    linear system is solved by Cramer's rule, each solution cancelled (``solve`` takes
    many times longer for the same normal form); ``simplify`` False leaves the solutions
    as ``solve`` finds them (the caller normalises them).
    """
    if simplify and (linear := _linear_system(equations, unknowns)) is not None:
        A, b = linear
        det = sp.cancel(A.det())
        if det == 0:
            raise DerivationError(f"{what}: no unique solution for {', '.join(map(str, unknowns))}")
        return [sp.cancel(x) for x in A.adjugate() * b / det]
    # solve's own default differs by path (some simplify unless told): pass only an explicit False
    flags = {} if simplify else {"simplify": False}
    solutions = sp.solve(equations, unknowns, dict=True, **flags)
    if len(solutions) != 1 or set(solutions[0]) != set(unknowns):
        raise DerivationError(f"{what}: no unique solution for {', '.join(map(str, unknowns))}")
    return [solutions[0][x] for x in unknowns]


def _linear_system(equations: list[sp.Expr], unknowns: list[sp.Basic]
                   ) -> tuple[sp.Matrix, sp.Matrix] | None:
    """(A, b) with ``equations`` = A·unknowns − b when they are as many and linear, else None."""
    if len(equations) != len(unknowns):
        return None
    try:
        return sp.linear_eq_to_matrix(equations, unknowns)
    except NonlinearError:
        return None
