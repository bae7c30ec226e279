"""The paper's proof repaired: V_λ with the slip known, and what stays unmatched without it."""

import random

import mpmath
import pytest
import sympy as sp
from trackslip_gen.derive import printed, repair
from trackslip_gen.derive.backstepping import xi_d_dot
from trackslip_gen.derive.repair import lam, s3, z
from trackslip_gen.derive.symbols import a, a_tilde, b, e3, e4, e5, k1, k2, k3, k4, r

from trackslip_gen.claims import check

PARAMS = (a, b, r, k1, k2, k3)


def claim(derivation, claim_id):
    (c,) = [c for c in repair.claims(derivation.repair) if c.id == claim_id]
    return c


def test_rescaled_claim_holds(derivation):
    result = check(claim(derivation, "3.1-V1-dot-rescaled"))
    assert result.verdict == "holds" and result.evidence == "symbolic"


def test_the_matrix_is_read_off_the_derived_lyapunov_derivative(derivation):
    rp = derivation.repair
    quadratic = -(z.T * rp.P * z)[0]
    assert sp.expand(rp.V_dot - quadratic.subs(s3, sp.sin(e3))) == 0
    assert rp.P.is_symmetric() and rp.P[2:, 2:] == lam * sp.eye(2)


def _positive_definite(P):
    with mpmath.workdps(30):
        return min(mpmath.eigsy(mpmath.matrix(P.tolist()))[0]) > 0


@pytest.mark.slow
def test_the_condition_on_lambda_is_exact(derivation):
    """P(λ) ≻ 0 just above λ* and not just below it, at random parameters."""
    rp = derivation.repair
    rng = random.Random(5)
    for _ in range(40):
        values = {a: rng.uniform(1, 10), b: rng.uniform(0.2, 1.5), r: rng.uniform(0.05, 0.6),
                  k1: rng.uniform(0.05, 20), k2: rng.uniform(0.05, 20), k3: rng.uniform(0.05, 20)}
        threshold = float(rp.lam_min.subs(values))
        P = rp.P.subs(values)
        assert _positive_definite(P.subs(lam, threshold * 1.001))
        assert not _positive_definite(P.subs(lam, threshold * 0.999))


def test_below_the_threshold_the_derivative_is_positive_somewhere(derivation):
    rp = derivation.repair
    values = {a: 1, b: sp.Rational(1, 2), r: sp.Rational(1, 2), k1: 1, k2: 1, k3: 1}
    P = rp.P.subs(values).subs(lam, rp.lam_min.subs(values) / 2)
    vals, vecs = mpmath.eigsy(mpmath.matrix(P.evalf(30).tolist()))
    worst = vecs[:, min(range(4), key=lambda j: vals[j])]
    point = dict(zip(z, worst, strict=True))
    assert rp.V_dot.subs(values).subs(lam, rp.lam_min.subs(values) / 2).subs(
        sp.sin(e3), s3).subs(point) > 0


def test_paper_gains_satisfy_the_condition_with_lambda_one(derivation):
    rp = derivation.repair
    section4 = {**printed.SECTION4_ROBOT, **printed.SECTION4_GAINS}
    for slip in printed.SECTION4_SLIPS:
        values = {**section4, a: 1 / (1 - slip)}
        assert rp.lam_min.subs(values) < sp.Rational(1, 300)
        assert _positive_definite(rp.P.subs(values).subs(lam, 1).evalf(30))


def test_a_wrong_threshold_is_an_erratum(derivation):
    c = claim(derivation, "3.1-V1-dot-rescaled")
    wrong = type(c)(c.id, c.equation, c.section, c.statement,
                    sp.Max(r**2 / (4 * k1 * a**2), r**2 / (2 * k2 * k3 * b**2 * a**2)), c.derived)
    assert check(wrong).verdict == "erratum"


def test_unmatched_claim_holds(derivation):
    result = check(claim(derivation, "3.2-unknown-slip-unmatched"))
    assert result.verdict == "holds" and result.evidence == "symbolic"


def test_the_unmatched_terms_are_the_feedforward_mismatch(derivation):
    rp = derivation.repair
    a_hat = a + a_tilde
    expected = lam * (a / a_hat - 1) * (e4 * xi_d_dot[0] + e5 * xi_d_dot[1]) / k4
    assert sp.cancel(rp.unmatched - expected) == 0


@pytest.mark.parametrize("part", ["matched", "V_dot_unknown"])
def test_with_the_true_slip_the_unknown_slip_derivative_reduces_to_the_known_one(derivation, part):
    rp = derivation.repair
    assert sp.cancel(getattr(rp, part).subs(a_tilde, 0) - rp.V_dot) == 0
