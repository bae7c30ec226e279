"""``report.md``: the derivation audit for a human reader, LaTeX in Markdown."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import sympy as sp
from sympy.core.function import AppliedUndef
from sympy.printing.latex import LatexPrinter

from trackslip_gen import __version__
from trackslip_gen.claims import TEXT_FORMS, Result
from trackslip_gen.derive.symbols import LATEX_NAMES, t
from trackslip_gen.templating import render

SECTIONS = {
    "2.1": "§2.1 Kinematic equations under slip conditions",
    "2.2": "§2.2 Dynamic equations of the mobile robot",
    "3.1": "§3.1 Backstepping controller design",
    "3.2": "§3.2 Update law and Lyapunov analysis",
    "obs": "Beyond the paper: can real sensors tell the slip? (observability)",
    "EKF": "Beyond the paper: the slip estimator (EKF)",
    "skid": "trackslip-gen's extension, beyond the paper: two track slips, lateral skid and "
            "turning resistance",
}


class _TimeLatexPrinter(LatexPrinter):
    """SymPy's LaTeX with a function of time written as its name and its time derivatives as
    dots, as ``sympy.physics.vector.vlatex`` prints them, without importing sympy.physics
    (0.15 s in every claim worker)."""

    def _print_Function(self, expr: sp.Expr, exp: str | None = None) -> str:
        if not (isinstance(expr, AppliedUndef) and expr.args == (t,)):
            return super()._print_Function(expr, exp)
        name = self._print(sp.Symbol(expr.func.__name__))
        return name if exp is None else f"{self.parenthesize_super(name)}^{{{exp}}}"

    def _print_Derivative(self, expr: sp.Derivative) -> str:
        order = len(expr.variables)
        if not (isinstance(expr.expr, AppliedUndef) and set(expr.variables) == {t}
                and 1 <= order <= len(_DOTS)):
            return super()._print_Derivative(expr)
        base, *subscript = self._print_Function(expr.expr).split("_", 1)
        return f"\\{_DOTS[order - 1]}{{{base}}}" + "".join(f"_{s}" for s in subscript)


_DOTS = ("dot", "ddot", "dddot", "ddddot")


def latex(expr: sp.Basic) -> str:
    """LaTeX for a report block: time derivatives as dots, the report's symbol names."""
    names = {s: n for s, n in LATEX_NAMES.items() if s in expr.free_symbols}
    return _TimeLatexPrinter({"symbol_names": names} if names else {}).doprint(expr)


def with_texts(result: Result) -> Result:
    """``result`` with its forms printed for ``audit.json`` (SymPy's text) and this report
    (LaTeX): `Result.texts`. The claim workers print them as they check, so that writing
    the outputs prints nothing."""
    printers = {"sympy": sp.sstr, "latex": latex}
    return dataclasses.replace(result, texts={f"{name}.{kind}": printer(form)
                                              for name, form in result.forms().items()
                                              for kind, printer in printers.items()})


def render_report(results: Sequence[Result], notes: Sequence[str]) -> str:
    """The Markdown report for ``results`` (printed: `with_texts`) and the reading ``notes``."""
    entries = [
        {
            "id": r.claim.id,
            "equation": r.claim.equation,
            "section": r.claim.section,
            "statement": r.claim.statement,
            "verdict": r.verdict,
            "assumptions": r.assumptions,
            **{name: r.texts[f"{name}.latex"] for name in TEXT_FORMS},
            "evidence": r.evidence,
            "note": r.claim.note,
            "relation": r.claim.relation,
            "cases": [c.text for c in r.claim.cases],
        }
        for r in results
    ]
    return render("report/derivation.md.j2", version=__version__, entries=entries,
                  sections=SECTIONS, notes=notes)
