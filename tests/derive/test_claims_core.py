"""The claim-checking core: zero test and verdict rules, on toy claims."""

import dataclasses
import json

import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st
from trackslip_gen.derive.paper import CLAIMS, all_claims, claims_as_derived

from trackslip_gen import audit, claims, layout
from trackslip_gen.claims import Assumption, Claim, check, tidy, zero_test

x, y = sp.symbols("x y", real=True)
c = sp.Symbol("c", positive=True)


def toy(printed, derived, assumptions=(), definition=False):
    return Claim("toy", "", "0", "toy", printed, derived, tuple(assumptions), definition)


def test_zero_test_proves_a_trigonometric_identity_symbolically():
    result = zero_test(sp.sin(x) ** 2 + sp.cos(x) ** 2 - 1 + sp.sin(2 * x) - 2 * sp.sin(x) * sp.cos(x))
    assert result.is_zero and result.evidence == "symbolic"


def test_zero_test_finds_a_counterexample():
    result = zero_test(sp.Matrix([0, sp.sin(x) - x]))
    assert not result.is_zero and result.evidence.startswith("numeric counterexample")


def test_zero_test_reports_numeric_evidence_when_simplification_cannot_decide():
    # Γ(x + 1) = xΓ(x) is true, but none of the simplification steps expands gamma.
    result = zero_test(sp.gamma(c + 1) - c * sp.gamma(c))
    assert result.is_zero and result.evidence.startswith("numeric evidence")
    assert "not a proof" in result.evidence


def test_a_small_perturbation_is_not_mistaken_for_zero():
    assert not zero_test(sp.sin(x) ** 2 + sp.cos(x) ** 2 - 1 - sp.Rational(1, 10**12) * y).is_zero


def test_verdict_holds_without_assumptions():
    assert check(toy(x + x, 2 * x)).verdict == "holds"


def test_verdict_holds_under_a_stated_assumption_and_lists_it():
    r = check(toy(x, x + y, [Assumption("y vanishes (stated)", {y: 0}, stated=True)]))
    assert r.verdict == "holds" and r.assumptions == ("y vanishes (stated)",)


def test_verdict_conditional_needs_an_unstated_assumption():
    r = check(toy(x, x + y, [Assumption("needs y = 0", {y: 0})]))
    assert r.verdict == "conditional" and r.assumptions == ("needs y = 0",)


def test_verdict_erratum_reports_the_corrected_form_and_residual():
    r = check(toy(2 * x, 3 * x + y, [Assumption("needs y = 0", {y: 0})]))
    assert r.verdict == "erratum"
    assert r.derived == 3 * x and sp.simplify(r.residual + x) == 0


def test_a_definition_that_disagrees_with_its_use_is_an_erratum():
    assert check(toy(x, x, definition=True)).verdict == "definition"
    assert check(toy(x, 2 * x, definition=True)).verdict == "erratum"


def test_functions_of_time_are_compared_as_variables():
    q = sp.Function("q")(sp.Symbol("t"))
    assert check(toy(q.diff() * 2, 2 * sp.Derivative(q, sp.Symbol("t")))).verdict == "holds"


TRIG = st.sampled_from([sp.sin(x), sp.cos(x), sp.sin(2 * x), sp.cos(x + y), x, y, c])


@pytest.mark.slow
@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(TRIG, TRIG), min_size=1, max_size=3))
def test_rewritten_forms_are_zero_and_perturbed_forms_are_not(terms):
    expr = sum(p * q for p, q in terms)
    rewritten = sp.expand(sp.expand_trig(expr))
    assert zero_test(expr - rewritten).is_zero
    assert not zero_test(expr - rewritten + sp.Rational(1, 1000) * sp.sin(y) ** 2).is_zero


def bound(printed, derived, cases=(), assumptions=()):
    return Claim("toy-bound", "", "0", "toy bound", printed, derived, tuple(assumptions),
                 relation="<=", cases=tuple(cases))


def test_a_bound_that_holds_is_proved_from_the_signs_of_the_symbols():
    r = check(bound(c, c - x**2 - c * y**2))
    assert r.verdict == "holds" and r.evidence == "symbolic, one case"


def test_a_bound_that_fails_somewhere_is_an_erratum_with_a_counterexample():
    r = check(bound(sp.S.Zero, x))
    assert r.verdict == "erratum" and r.evidence.startswith("numeric counterexample")


def test_a_true_bound_simplification_cannot_show_is_numeric_evidence():
    r = check(bound(sp.S.Zero, x - sp.exp(x)))  # x ≤ eˣ, which the sign rules do not see
    assert r.verdict == "holds" and "not a proof" in r.evidence


def test_a_piecewise_bound_is_decided_case_by_case():
    p = sp.Symbol("p", positive=True)
    step = sp.Piecewise((-x, x > 0), (x, True))  # −|x|
    cases = [Assumption("x > 0", {x: p}), Assumption("x < 0", {x: -p}), Assumption("x = 0", {x: 0})]
    r = check(bound(sp.S.Zero, step, cases))
    assert r.verdict == "holds" and r.evidence == "symbolic, 3 cases"
    wrong = sp.Piecewise((x, x > 0), (x, True))  # x itself: positive in the first case
    r = check(bound(sp.S.Zero, wrong, cases))
    assert r.verdict == "erratum" and "in the case 'x > 0'" in r.evidence
    assert r.residual == p


def test_a_relation_must_be_known_and_cases_belong_to_bounds():
    with pytest.raises(ValueError, match="relation must be one of"):
        Claim("bad", "", "0", "bad", x, x, relation="<")
    with pytest.raises(ValueError, match="only used by a bound"):
        Claim("bad", "", "0", "bad", x, x, cases=(Assumption("x = 0", {x: 0}),))


def test_a_case_is_one_simultaneous_substitution():
    """bound_test applies a case at once (xreplace): a value that holds a key would be
    substituted again by a sequential subs, so such a case is refused."""
    with pytest.raises(ValueError, match="substitutes into its own values"):
        bound(sp.S.Zero, x, [Assumption("x = y, y = 1", {x: y, y: 1})])
    bound(sp.S.Zero, x, [Assumption("x = y + 1, y = 0", {x: c, y: 0})])  # keys not in values


def test_a_residual_not_finite_at_any_sample_is_undecided():
    """x·e^(1/c) under c → 0⁺ is x·∞: infinite at every sample, so the numbers say nothing
    (before: no finite value above the tolerance read as 'holds', numeric evidence)."""
    test = zero_test(x * sp.oo)
    assert not test.is_zero and not test.decided and test.evidence.startswith("undecided")
    result = check(toy(x * sp.exp(1 / c), sp.S.Zero, [Assumption("c → 0⁺", {sp.exp(1 / c): sp.oo})]))
    assert result.verdict == "undecided" and result.evidence.startswith("undecided")


def test_a_bound_not_finite_at_any_sample_is_undecided():
    claim = Claim("toy", "", "0", "toy", sp.S.Zero, x * sp.oo, relation="<=")
    assert check(claim).verdict == "undecided"


def test_a_restatement_shares_the_result_and_is_counted_once():
    first = Claim("a", "", "0", "toy", x + x, 2 * x)
    again = Claim("b", "", "0", "toy again", x + x, 2 * x, restates="a")
    result = audit.run([first, again, Claim("c", "", "0", "other", x, x)])
    assert [r.verdict for r in result.results] == ["holds"] * 3
    assert result.results[1].claim is again and "comparison of claim a" in result.results[1].evidence
    assert result.table().splitlines()[-1] == "2 holds, 0 conditional, 0 erratum, 0 definition; " \
                                              "b restate earlier claims (counted once)"


@pytest.mark.parametrize("claims", [
    [Claim("a", "", "0", "t", x + x, 2 * x), Claim("b", "", "0", "t", x + y, 2 * x, restates="a")],
    [Claim("b", "", "0", "t", x + x, 2 * x, restates="a"), Claim("a", "", "0", "t", x + x, 2 * x)],
    [Claim("b", "", "0", "t", x + x, 2 * x, restates="z")],
])
def test_a_restatement_must_repeat_an_earlier_claim(claims):
    with pytest.raises(ValueError, match="restates"):
        audit.run(claims)


def test_the_paper_checks_each_comparison_once(derivation):
    """Two checked claims comparing the same forms under the same assumptions are one claim
    counted twice: the later must say that it restates the earlier ((7) and (10) print (1)).
    Forms without symbols (a derived 0 against a printed 0) are different statements."""
    seen = {}
    for claim in all_claims(derivation):
        constant = not (claim.printed.free_symbols or claim.derived.free_symbols)  # 0 = 0, say
        if not claim.restates and not constant:
            key = (sp.srepr((claim.printed, claim.derived)), claim.relation,
                   tuple(sp.srepr(tuple(a.subs.items())) for a in claim.assumptions))
            assert key not in seen, f"claim {claim.id} repeats claim {seen[key]}'s comparison"
            seen[key] = claim.id


@pytest.mark.slow
def test_forked_workers_give_the_sequential_audit(derivation):
    """`make derive` checks the claims in forked workers, and the committed audit.json is what
    it wrote (test_audit regenerates it byte for byte): the records are those of one process
    checking the claims in order."""
    sequential = audit.run(all_claims(derivation), processes=1).records()
    committed = json.loads((layout.DERIVATION_OUT / layout.AUDIT_FILE).read_text(encoding="utf-8"))
    assert json.loads(json.dumps(sequential)) == {k: v for k, v in committed.items() if k != "written_by"}


@pytest.mark.slow
def test_the_claims_as_derived_are_all_claims_in_order(derivation):
    """`make derive` takes the claims group by group as the sections are derived: in the
    groups' order they are `all_claims`' list, the same claims."""
    groups = dict(claims_as_derived())
    assert sorted(groups) == list(range(len(CLAIMS)))
    assert [c for n in sorted(groups) for c in groups[n]] == all_claims(derivation)


def test_groups_checked_as_they_arrive_are_listed_in_their_order():
    """Groups arriving out of order (as `claims_as_derived` yields them) give the audit of
    their claims in the groups' order, checked by workers or in this process alike."""
    first, second = toy(x + x, 2 * x), toy(x * (y + 1), x * y + x)
    first, second = (dataclasses.replace(first, id="a"), dataclasses.replace(second, id="b"))
    for processes in (1, 2):
        ran = audit.run_groups([(1, [second]), (0, [first])], processes=processes)
        assert [r.claim.id for r in ran.results] == ["a", "b"]
        assert [r.verdict for r in ran.results] == ["holds", "holds"]


def test_a_claim_that_cannot_be_checked_fails_the_audit_in_a_worker_too():
    broken = toy(sp.Matrix([x]), sp.Matrix([x, y]))  # shapes that cannot be compared
    for processes in (1, 2):
        with pytest.raises(sp.ShapeError, match="size mismatch"):
            audit.run_groups([(0, [broken])], processes=processes)


def test_a_claim_is_checked_with_the_same_random_draws_whatever_ran_before(monkeypatch):
    """A factorisation's path depends on SymPy's random evaluation points (`paper._seeded`):
    `check_fresh` seeds the generator by the claim's id, so the draws do not depend on what
    the process did before; two claims draw differently."""
    from trackslip_gen import claim_workers, claims

    draws = []
    real_check = claims.check
    monkeypatch.setattr(claim_workers, "check", lambda c: (draws.append(sp.core.random.rng.random()),
                                                           real_check(c))[1])
    first, other = toy(x + x, 2 * x), dataclasses.replace(toy(x + x, 2 * x), id="other")
    claim_workers.check_fresh(first)
    sp.core.random.rng.random()  # whatever else the process drew in between
    claim_workers.check_fresh(first)
    claim_workers.check_fresh(other)
    assert draws[0] == draws[1] != draws[2]


def test_every_derivation_starts_from_the_same_random_state(monkeypatch):
    """Both ways into the derivation seed SymPy's generator first (`paper._seeded`)."""
    from trackslip_gen.derive import paper

    states = []
    monkeypatch.setattr(paper, "SECTIONS", (("kinematics", lambda p: states.append(
        sp.core.random.rng.random())),))
    monkeypatch.setattr(paper, "CLAIMS", ())
    monkeypatch.setattr(paper, "Derivation", lambda **sections: sections)
    sp.core.random.rng.random()
    paper.derive_all.__wrapped__()
    sp.core.random.rng.random()
    list(paper.claims_as_derived())
    assert states[0] == states[1]


def test_tidy_prefers_fewest_operations_then_the_shorter_then_the_lesser_text():
    x, y = sp.symbols("x y")
    assert tidy(x**2 + 2 * x * y + y**2) == (x + y) ** 2  # factored: 2 operations, not 5
    assert tidy(x * y + x) == x * y + x  # x*(y + 1) has as many operations and a longer text
    assert claims._tidiest((y - x, x - y)) == x - y  # one operation each: "x - y" is shorter
    assert claims._tidiest((x + 2 * y, 2 * x + y)) == 2 * x + y  # same length: the lesser text
    assert claims._tidiest((2 * x + y, x + 2 * y)) == 2 * x + y  # whichever comes first


def _toy_derivation(monkeypatch, sections, claims, branches):
    from trackslip_gen.derive import paper

    monkeypatch.setattr(paper, "SECTIONS", sections)
    monkeypatch.setattr(paper, "CLAIMS", claims)
    monkeypatch.setattr(paper, "BRANCHES", branches)
    return dict(paper.claims_as_derived())


def test_a_section_derived_in_a_forked_branch_gives_the_groups_of_one_process(monkeypatch):
    """`paper.BRANCHES`: the child derives the section from what it needs and makes its
    groups; they arrive as the parent would have made them, the other groups unchanged."""
    sections = (("a", lambda p: 2), ("b", lambda p: p["a"] * 10), ("c", lambda p: p["a"] + 1))
    claims = ((("a",), lambda p: [p["a"]]), (("b",), lambda p: [p["b"], "b"]),
              (("a", "b"), lambda p: [p["a"] + p["b"]]), (("c",), lambda p: [p["c"]]))
    one_process = _toy_derivation(monkeypatch, sections, claims, {})
    assert one_process == {0: [2], 1: [20, "b"], 2: [22], 3: [3]}
    assert _toy_derivation(monkeypatch, sections, claims, {"b": ("a",)}) == one_process


def test_a_branch_that_fails_or_leaves_a_group_unmade_fails_the_derivation(monkeypatch):
    from trackslip_gen.derive.algebra import DerivationError

    sections = (("a", lambda p: 2), ("b", lambda p: p["a"] * 10), ("c", lambda p: p["a"] + 1))
    with pytest.raises(DerivationError, match="section b, derived in a child process, failed"):
        _toy_derivation(monkeypatch, sections, ((("b",), lambda p: [p["b"]]),), {"b": ()})
    with pytest.raises(DerivationError, match=r"claim groups \[0\] were not made"):
        _toy_derivation(monkeypatch, sections, ((("b", "c"), lambda p: [p["b"]]),), {"b": ("a",)})
