"""Projection of the corrected design's estimates: V̇_c keeps its bound, and mutations fail."""

import random

import pytest
import sympy as sp
from trackslip_gen.derive import printed, projection
from trackslip_gen.derive.correction import theta_hat
from trackslip_gen.derive.projection import a_max, a_min, project, y_a, y_theta
from trackslip_gen.derive.symbols import a, a_hat, e4, e5

from trackslip_gen.claims import check

BOUND = printed.V0_DOT_FINAL - (e4**2 + e5**2) / a


def claim_for(derivation):
    (claim,) = projection.claims(projection.derive(derivation.correction))
    return claim


@pytest.mark.slow
def test_projected_bound_holds_symbolically_in_every_case(derivation):
    result = check(claim_for(derivation))
    assert result.verdict == "holds"
    assert result.evidence == f"symbolic, {len(projection.cases())} cases"
    assert result.claim.relation == "<="


def test_projection_adds_exactly_the_two_correction_terms(derivation):
    pr = derivation.projection
    a_tilde, theta_tilde = a_hat - a, theta_hat - 1 / a
    gamma, gamma2 = sp.symbols("gamma gamma_2", positive=True)
    expected = (BOUND + a_tilde * (pr.a_hat_dot - y_a) / (gamma * a)
                + theta_tilde * (pr.theta_hat_dot - y_theta) / gamma2)
    assert sp.expand(pr.V_dot - expected) == 0


def flipped(estimate, y, lo, hi):
    """The sign flipped: stop the updates that point inwards instead of outwards."""
    inwards = ((estimate >= hi) & (y < 0)) | ((estimate <= lo) & (y > 0))
    return sp.Piecewise((0, inwards), (y, True))


def frozen_at_bounds(estimate, y, lo, hi):
    """Stops every update at a bound, whichever way it points."""
    return sp.Piecewise((0, (estimate >= hi) | (estimate <= lo)), (y, True))


@pytest.mark.parametrize("mutant", [flipped, frozen_at_bounds])
def test_a_broken_projection_makes_the_claim_fail(derivation, monkeypatch, mutant):
    monkeypatch.setattr(projection, "project", mutant)
    result = check(claim_for(derivation))
    assert result.verdict == "erratum"
    assert result.evidence.startswith("numeric counterexample in the case")
    assert result.residual != 0


def test_theta_bounds_must_be_the_reciprocals(derivation, monkeypatch):
    # θ̂ estimates 1/a: bounding it by [a_min, a_max] (a ≥ 1 ≥ 1/a) breaks the argument.
    monkeypatch.setattr(projection, "THETA_BOUNDS", (a_min, a_max))
    assert check(claim_for(derivation)).verdict == "erratum"


def _value(expr, point):
    return float(expr.subs(point))


@pytest.mark.slow
def test_projected_bound_at_random_points_including_the_bounds(derivation):
    """Numerically, at/outside/inside both intervals, with a drawn inside [a_min, a_max]."""
    gap = derivation.projection.V_dot - BOUND
    symbols = sorted(gap.free_symbols, key=sp.default_sort_key)
    rng = random.Random(9)
    for _ in range(300):
        lo = 1 + 2 * rng.random()
        hi = lo + 0.1 + 5 * rng.random()
        truth = rng.choice([lo, hi, rng.uniform(lo, hi)])
        a_est = rng.choice([lo, hi, lo - rng.random(), hi + rng.random(), rng.uniform(lo, hi)])
        t_lo, t_hi = 1 / hi, 1 / lo
        t_est = rng.choice([t_lo, t_hi, t_lo - rng.random(), t_hi + rng.random(),
                            rng.uniform(t_lo, t_hi)])
        point = {a_min: lo, a_max: hi, a: truth, a_hat: a_est, theta_hat: t_est,
                 y_a: rng.choice([-1, 0, 1]) * rng.uniform(0.01, 3),
                 y_theta: rng.choice([-1, 0, 1]) * rng.uniform(0.01, 3)}
        point |= {s: rng.uniform(0.1, 3) for s in symbols if s not in point}
        assert _value(gap, point) <= 1e-12, point


def test_projection_operator_keeps_estimates_from_leaving():
    x, y = sp.symbols("x y", real=True)
    proj = project(x, y, 1, 3)
    assert proj.subs({x: 3, y: 2}) == 0 and proj.subs({x: 3, y: -2}) == -2
    assert proj.subs({x: 1, y: -2}) == 0 and proj.subs({x: 1, y: 2}) == 2
    assert proj.subs({x: 2, y: 5}) == 5 and proj.subs({x: 2, y: -5}) == -5
