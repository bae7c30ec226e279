"""Claim checking: compare a printed statement with its derivation and give a verdict.

A :class:`Claim` holds the paper's statement exactly as printed, the form derived
independently from the model, and the assumptions the comparison may use. Both
forms are written as expressions (for an equation ``lhs = rhs``: the side that is
claimed, e.g. the right-hand side of an ODE). :func:`check` decides:

``holds``
    printed − derived is zero, using at most the paper's own (stated) assumptions;
``conditional``
    zero only once assumptions the paper does not state are added (they are named);
``erratum``
    not zero even then; the derived form under all the assumptions is the correction;
``definition``
    the paper defines the object; the check only confirms that the printed form is
    the one the derivation uses (a mismatch is an erratum);
``undecided``
    neither shown zero nor refuted: the residual is not finite at any sample (an
    assumption divides by zero, say), so the numbers are no evidence either way.

A claim that ``restates`` an earlier one (the paper prints the same equation again) is
not checked again: it shares that claim's result and is counted once (`trackslip_gen.audit`).

The zero test (:func:`zero_test`) is symbolic first (expand, cancel, trigsimp, exp
rewrite) and falls back to randomized high-precision evaluation, which is reported
as numeric evidence, not proof (and is none when no sample is finite).

A claim may also be a bound (``relation="<="``: derived ≤ printed). It is checked case
by case (:func:`bound_test`): each case is a substitution that parametrises one region
of the claim's hypotheses by symbols of known sign (e.g. â = a_max + s with s ≥ 0).
Under it the conditions of every ``Piecewise`` are decided by the sign of
lhs − rhs, and derived − printed must then be provably ≤ 0. A case in which it is
positive at a random point is a counterexample (verdict ``erratum``); the cases
must together cover the hypotheses, which the claim's author states in the case texts.
"""

from __future__ import annotations

import multiprocessing
import pickle
import random
import sys
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field

import mpmath
import sympy as sp

NUMERIC_POINTS = 24
NUMERIC_DIGITS = 30
_ZERO_TOLERANCE = mpmath.mpf(10) ** -20
RELATIONS = ("=", "<=")
TEXT_FORMS = ("printed", "derived", "residual")  # the forms a result shows as text

Expr = sp.Expr | sp.MatrixBase


@dataclass(frozen=True)
class Assumption:
    """A substitution a comparison may use, described in words."""

    text: str
    subs: Mapping[sp.Basic, sp.Basic]
    stated: bool = False


@dataclass(frozen=True)
class Claim:
    """One statement of the paper: printed as printed, derived from the model."""

    id: str
    equation: str
    section: str
    statement: str
    printed: Expr
    derived: Expr
    assumptions: tuple[Assumption, ...] = ()
    definition: bool = False
    note: str = ""
    domain: Mapping[sp.Symbol, tuple[float, float]] = field(default_factory=dict)
    relation: str = "="  # "=": printed = derived; "<=": derived ≤ printed (a bound)
    cases: tuple[Assumption, ...] = ()  # for "<=": the case split (see bound_test)
    restates: str = ""  # the id of an earlier claim whose comparison this one repeats

    def __post_init__(self) -> None:
        if self.relation not in RELATIONS:
            raise ValueError(f"claim {self.id}: relation must be one of {RELATIONS}, "
                             f"got {self.relation!r}")
        if self.cases and self.relation == "=":
            raise ValueError(f"claim {self.id}: cases are only used by a bound (relation '<=')")
        for case in self.cases:  # applied at once (xreplace): no value may hold a key
            keys = set(case.subs)
            if any(keys & sp.sympify(v).free_symbols for v in case.subs.values()):
                raise ValueError(f"claim {self.id}: the case '{case.text}' substitutes into "
                                 "its own values")


@dataclass(frozen=True)
class ZeroTest:
    """Outcome of :func:`zero_test`: ``is_zero`` and how it was decided (``decided`` False:
    neither shown nor refuted)."""

    is_zero: bool
    evidence: str
    decided: bool = True


@dataclass(frozen=True)
class Result:
    """The verdict on one claim, with the forms that decided it."""

    claim: Claim
    verdict: str
    assumptions: tuple[str, ...]
    derived: Expr
    residual: Expr
    evidence: str
    seconds: float
    texts: Mapping[str, str] = field(default_factory=dict, compare=False, repr=False)
    """The forms as text, keyed by `TEXT_FORMS` and a printer (e.g. ``derived.latex``), printed
    where the claim was checked (`trackslip_gen.claim_workers`); empty until then."""

    def forms(self) -> dict[str, Expr]:
        """The three forms a record shows, by their names in `TEXT_FORMS`."""
        return dict(zip(TEXT_FORMS, (self.claim.printed, self.derived, self.residual), strict=True))

    def as_record(self) -> dict[str, object]:
        """The claim as one entry of ``audit.json`` (its forms in SymPy's text: `texts`)."""
        c = self.claim
        return {
            "id": c.id,
            "equation": c.equation,
            "section": c.section,
            "statement": c.statement,
            "verdict": self.verdict,
            "assumptions": list(self.assumptions),
            **{name: self.texts[f"{name}.sympy"] for name in TEXT_FORMS},
            "evidence": self.evidence,
            "note": c.note,
            "relation": c.relation,
            "cases": [case.text for case in c.cases],
        }


def fork_safe() -> bool:
    """Whether this process may fork the claims' helper processes (`claim_workers`, the
    derivation's branches): fork is available and JAX is not loaded (its threads make a
    fork unsafe; e.g. in a test process that ran the diffrax benchmark's tests)."""
    return "jax" not in sys.modules and "fork" in multiprocessing.get_all_start_methods()


def loads(data: bytes) -> object:
    """Unpickle expressions (claims, results) rebuilt from their arguments unevaluated, so
    that they are the very trees that were pickled: evaluated, a form such as −2·(a − b)
    would come back as −2a + 2b."""
    with sp.evaluate(False):
        return pickle.loads(data)


def freeze(expr: Expr) -> Expr:
    """Replace functions of time and their derivatives by plain symbols.

    ``x(t)`` becomes the symbol ``x`` and ``x(t)'`` the symbol ``x'`` so that the
    symbolic and numeric zero tests see ordinary variables.
    """
    replacements: dict[sp.Basic, sp.Symbol] = {}
    for d in sorted(expr.atoms(sp.Derivative), key=sp.default_sort_key):
        replacements[d] = sp.Symbol(sp.sstr(d.expr.func) + "'" * d.derivative_count)
    expr = expr.xreplace(replacements)
    functions = [f for f in expr.atoms(sp.Function) if isinstance(f.func, sp.core.function.UndefinedFunction)]
    return expr.xreplace({f: sp.Symbol(sp.sstr(f.func)) for f in functions})


def _symbolic_zero(e: sp.Expr) -> bool:
    """True when a chain of ever costlier normalisations of ``e`` (expanded) reaches 0."""
    steps: Sequence[Callable[[sp.Expr], sp.Expr]] = (
        lambda x: sp.cancel(sp.together(x)),
        lambda x: sp.cancel(sp.expand_trig(sp.trigsimp(x))),
        lambda x: sp.cancel(sp.expand(x.rewrite(sp.exp))),
    )
    for step in steps:
        e = step(e)
        if e == 0:
            return True
    return False


def _sample(symbol: sp.Symbol, domain: Mapping[sp.Symbol, tuple[float, float]],
            rng: random.Random) -> mpmath.mpf:
    if symbol in domain:
        lo, hi = domain[symbol]
    elif symbol.is_positive:
        lo, hi = 0.2, 3.0
    elif symbol.is_nonnegative:
        lo, hi = 0.0, 3.0
    else:
        lo, hi = -3.0, 3.0
    return mpmath.mpf(lo) + (mpmath.mpf(hi) - mpmath.mpf(lo)) * mpmath.mpf(rng.random())


def _numeric_worst(entries: Sequence[sp.Expr], domain: Mapping[sp.Symbol, tuple[float, float]],
                   seed: int, signed: bool = False) -> tuple[mpmath.mpf, str, int]:
    """Largest finite |entry| (``signed``: largest entry) over random points, where it occurs,
    and how many of the values were finite."""
    symbols = sorted(set().union(*(e.free_symbols for e in entries)), key=sp.default_sort_key)
    # one function (lambdify is slow), without the docstring that would print every entry
    evaluate = sp.lambdify(symbols, list(entries), modules="mpmath", docstring_limit=0)
    rng = random.Random(seed)
    worst, where, finite = mpmath.mpf(0), "", 0
    with mpmath.workdps(NUMERIC_DIGITS):
        for _ in range(NUMERIC_POINTS):
            point = [_sample(s, domain, rng) for s in symbols]
            for value in evaluate(*point):
                value = value if signed else abs(value)
                if not mpmath.isfinite(value):
                    continue
                finite += 1
                if value > worst:
                    worst = value
                    where = ", ".join(f"{s}={float(x):.3g}" for s, x in zip(symbols, point, strict=True))
    return worst, where, finite


def _no_finite_sample(what: str) -> str:
    return (f"undecided: {what} is not finite at any of {NUMERIC_POINTS} points, "
            "so the numbers are no evidence")


def zero_test(expr: Expr, domain: Mapping[sp.Symbol, tuple[float, float]] | None = None,
              seed: int = 0) -> ZeroTest:
    """Decide whether ``expr`` (scalar or matrix) vanishes identically.

    An entry that expands to 0 is zero. Of the others, a clearly non-zero value at one of
    :data:`NUMERIC_POINTS` random points (:data:`NUMERIC_DIGITS` digits) is a
    counterexample; otherwise costlier simplification proves zero; if it cannot, the
    numbers are reported as evidence.
    """
    domain = domain or {}
    frozen = [freeze(e) for e in (list(expr) if isinstance(expr, sp.MatrixBase) else [expr])]
    pairs = [(e, x) for e, x in zip(frozen, map(sp.expand, frozen), strict=True) if x != 0]
    if not pairs:
        return ZeroTest(True, "symbolic")
    entries, expanded = zip(*pairs, strict=True)
    worst, where, finite = _numeric_worst(entries, domain, seed)
    if worst > _ZERO_TOLERANCE:
        return ZeroTest(False, f"numeric counterexample: |residual| = {float(worst):.3g} at {where}")
    if all(_symbolic_zero(x) for x in expanded):
        return ZeroTest(True, "symbolic")
    if not finite:
        return ZeroTest(False, _no_finite_sample("the residual"), decided=False)
    return ZeroTest(True, f"numeric evidence: {NUMERIC_POINTS} points, {NUMERIC_DIGITS} digits, "
                          f"max |residual| = {float(worst):.1e} (not a proof)")


@dataclass(frozen=True)
class BoundTest:
    """Outcome of :func:`bound_test`: ``holds``, how it was decided, and the failing case."""

    holds: bool
    evidence: str
    residual: sp.Expr  # the expression in the first failing case (0 when the bound holds)
    decided: bool = True  # False: a case neither proved nor refuted (no finite sample)


def _normal_forms(e: sp.Expr) -> Iterator[sp.Expr]:
    """``e``, over a common denominator (numerator as is, expanded), factored, then
    trigsimp'd: cheapest first."""
    yield e
    together = sp.together(e)
    yield together
    numerator, denominator = sp.fraction(together)
    yield sp.expand(numerator) / denominator
    factored = sp.factor(sp.cancel(together))
    yield factored
    if factored.has(sp.sin, sp.cos):
        yield sp.factor(sp.trigsimp(factored))


def decide_conditions(expr: sp.Expr, cache: dict | None = None) -> sp.Expr:
    """Replace every relation lhs ⋚ rhs whose truth the signs of the symbols decide.

    The sign of lhs − rhs is read off a normal form (``Relational`` does the reading,
    from the symbols' assumptions); a ``Piecewise`` whose conditions become
    ``True``/``False`` collapses to the branch that applies. ``cache`` maps relations
    already decided (cases often share them).
    """
    cache = {} if cache is None else cache

    def decide(rel: sp.core.relational.Relational) -> sp.Basic:
        if rel not in cache:
            cache[rel] = rel
            for form in _normal_forms(rel.lhs - rel.rhs):
                decided = type(rel)(form, 0)
                if decided in (sp.true, sp.false):
                    cache[rel] = decided
                    break
        return cache[rel]

    return expr.replace(lambda x: isinstance(x, sp.core.relational.Relational), decide)


def provably_nonpositive(expr: sp.Expr) -> bool:
    """True when the symbols' signs show ``expr`` ≤ 0 (False: not shown, not disproved).

    Tries the whole expression, then term by term, in each normal form.
    """
    expr = sp.expand(expr)
    if expr.has(sp.Piecewise):
        return False
    forms = _normal_forms(expr)
    if next(forms).is_nonpositive:
        return True
    if expr.is_Add and all(any(f.is_nonpositive for f in _normal_forms(term))
                           for term in expr.args):
        return True
    return any(form.is_nonpositive for form in forms)


def bound_test(expr: sp.Expr, cases: Sequence[Assumption] = (),
               domain: Mapping[sp.Symbol, tuple[float, float]] | None = None,
               seed: int = 0) -> BoundTest:
    """Decide whether ``expr`` ≤ 0 in every case of ``cases`` (one case: no split).

    In each case the case's substitution is applied (all at once) and the ``Piecewise`` conditions are
    decided (:func:`decide_conditions`), and :func:`provably_nonpositive` proves the case
    from the signs of the symbols (sound: SymPy's assumptions never claim a false sign).
    A case it cannot prove is evaluated at :data:`NUMERIC_POINTS` random points: a value
    > 0 is a counterexample, otherwise the numbers are reported as evidence, not proof.
    """
    domain = domain or {}
    cases = tuple(cases) or (Assumption("no case split", {}),)
    unproved, decided = [], {}
    expr = freeze(expr)
    for case in cases:
        e = sp.expand(decide_conditions(expr.xreplace(dict(case.subs)), decided))
        if e == 0 or provably_nonpositive(e):
            continue
        worst, where, finite = _numeric_worst([e], domain, seed, signed=True)
        if worst > _ZERO_TOLERANCE:
            return BoundTest(False, f"numeric counterexample in the case '{case.text}': "
                                    f"residual = {float(worst):.3g} > 0 at {where}", e)
        if not finite:
            return BoundTest(False, _no_finite_sample(f"the case '{case.text}'"), e, decided=False)
        unproved.append(case.text)
    n = len(cases)
    split = f"{n} cases" if n > 1 else "one case"
    if not unproved:
        return BoundTest(True, f"symbolic, {split}", sp.S.Zero)
    return BoundTest(True, f"numeric evidence in {len(unproved)} of {split} "
                           f"({'; '.join(unproved)}): {NUMERIC_POINTS} points, "
                           f"{NUMERIC_DIGITS} digits, never > 0 (not a proof)", sp.S.Zero)


# Operations beyond which `tidy` does not factor: factoring skid-V-dot-at-ICR's V̇ (1,300
# operations) took 5 s, the whole claim check's time, for a form no more readable.
FACTOR_LIMIT = 600


def tidy(expr: Expr) -> Expr:
    """A deterministic, readable normal form used for the derived forms we report."""
    if isinstance(expr, sp.MatrixBase):  # equal entries (a covariance is symmetric) once
        forms: dict[sp.Expr, sp.Expr] = {}
        return expr.applyfunc(lambda e: _tidy(e, forms))
    return _tidy(expr, {})


def _tidy(expr: sp.Expr, forms: dict[sp.Expr, sp.Expr]) -> sp.Expr:
    """`tidy` of one expression; ``forms`` maps the normal forms already tidied."""
    if expr.has(sp.Piecewise):  # expanding would repeat each Piecewise in many terms
        return expr
    base = sp.cancel(sp.expand(expr))
    if base not in forms:
        factored = (sp.factor(base),) if sp.count_ops(base) <= FACTOR_LIMIT else ()
        forms[base] = _tidiest((*factored, sp.expand(base), base))
    return forms[base]


def _tidiest(candidates: Sequence[sp.Expr]) -> sp.Expr:
    """The first of ``candidates`` with the fewest operations, then the shortest text, then
    the least text (`tidy`'s order); the texts are printed only to break a tie."""
    ops = [sp.count_ops(c) for c in candidates]
    tied = [c for c, n in zip(candidates, ops, strict=True) if n == min(ops)]
    if len(tied) == 1:
        return tied[0]
    return min(tied, key=lambda c: (len(text := sp.sstr(c)), text))


def _apply(expr: Expr, assumptions: Sequence[Assumption]) -> Expr:
    for a in assumptions:
        expr = expr.subs(dict(a.subs))
    return expr


def _stages(claim: Claim) -> list[tuple[Assumption, ...]]:
    """No assumption, then the stated ones, then all: the first that suffices decides."""
    stated = tuple(a for a in claim.assumptions if a.stated)
    stages: list[tuple[Assumption, ...]] = [()]
    if stated:
        stages.append(stated)
    if len(stated) < len(claim.assumptions):
        stages.append(tuple(claim.assumptions))
    return stages


def _check_bound(claim: Claim, start: float) -> Result:
    """The verdict on a bound: derived − printed ≤ 0 in every case."""
    for used in _stages(claim):
        test = bound_test(_apply(claim.derived - claim.printed, used), claim.cases, claim.domain)
        if test.holds:
            unstated = any(not a.stated for a in used)
            verdict = "definition" if claim.definition else ("conditional" if unstated else "holds")
            return Result(claim, verdict, tuple(a.text for a in used),
                          tidy(_apply(claim.derived, used)), sp.S.Zero, test.evidence,
                          time.perf_counter() - start)
    return Result(claim, "erratum" if test.decided else "undecided", tuple(a.text for a in used),
                  tidy(_apply(claim.derived, used)), tidy(test.residual), test.evidence,
                  time.perf_counter() - start)


def check(claim: Claim) -> Result:
    """Give ``claim`` its verdict (see the module docstring for the rules)."""
    start = time.perf_counter()
    if claim.relation == "<=":
        return _check_bound(claim, start)
    stages = _stages(claim)
    outcome = None
    for used in stages:
        residual = _apply(claim.printed - claim.derived, used)
        test = zero_test(residual, claim.domain)
        if test.is_zero:
            outcome = (used, test)
            break
    if outcome is not None:
        used, test = outcome
        unstated = any(not a.stated for a in used)
        verdict = "definition" if claim.definition else ("conditional" if unstated else "holds")
        derived = tidy(_apply(claim.derived, used))
        residual = sp.zeros(*claim.printed.shape) if isinstance(claim.printed, sp.MatrixBase) else sp.S.Zero
    elif not test.decided:  # under all the assumptions: no finite sample
        used = tuple(claim.assumptions)
        verdict = "undecided"
        derived = tidy(_apply(claim.derived, used))
        residual = tidy(_apply(claim.printed, used) - derived)
    else:
        used = tuple(claim.assumptions)
        verdict = "erratum"
        derived = tidy(_apply(claim.derived, used))
        residual = tidy(_apply(claim.printed, used) - derived)
        test = zero_test(residual, claim.domain)
    return Result(claim, verdict, tuple(a.text for a in used), derived, residual, test.evidence,
                  time.perf_counter() - start)
