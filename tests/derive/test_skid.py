"""The skid extension: the model reduces to the paper's, the controller's V̇ is exact, and
mutations of the model or of the update laws are caught."""

import dataclasses
import random

import pytest
import sympy as sp
from trackslip_gen.derive import printed, skid, skid_control
from trackslip_gen.derive.skid_control import close_loop
from trackslip_gen.derive.symbols import b, e2, e4, e5, gamma, k2, k4, omega_r, r, v_r

from trackslip_gen.claims import check

REDUCTIONS = ("skid-reduces-to-paper-S", "skid-reduces-to-paper-A", "skid-reduces-to-paper-xi-dot")


def model_claim(derivation, claim_id, model=None):
    model = model or derivation.skid
    (c,) = [c for c in skid.claims(derivation.kinematics, derivation.dynamics, model) if c.id == claim_id]
    return c


def control_claim(control, claim_id):
    (c,) = [c for c in skid_control.claims(control) if c.id == claim_id]
    return c


@pytest.mark.parametrize("claim_id", REDUCTIONS)
def test_the_model_reduces_to_the_papers_when_the_extra_parameters_vanish(derivation, claim_id):
    result = check(model_claim(derivation, claim_id))
    assert result.verdict == "holds" and result.evidence == "symbolic"


@pytest.mark.parametrize("claim_id", REDUCTIONS[:2])
def test_the_reduction_needs_the_limit(derivation, claim_id):
    # Not vacuous: with x_0 and two slips free, S and A are not the paper's.
    claim = dataclasses.replace(model_claim(derivation, claim_id), assumptions=())
    assert check(claim).verdict == "erratum"


def test_the_printed_input_matrix_breaks_the_reduction(derivation):
    # A plausible bug: the model built with the paper's B (yaw row (b/2, b/2)/r, claim 6-B).
    broken = skid.derive(printed.EQ6_B)
    assert check(model_claim(derivation, "skid-reduces-to-paper-xi-dot", broken)).verdict == "erratum"
    assert check(model_claim(derivation, "skid-dynamics", broken)).verdict == "erratum"


def test_a_slip_ratio_of_the_ground_speed_breaks_the_reduction(derivation, monkeypatch):
    # A plausible bug: the slip taken relative to the ground speed, i = (rω − v)/v.
    monkeypatch.setattr(printed, "slip_ratio", lambda w, g: (r * w - g) / g)
    broken = skid.derive(derivation.dynamics.B)
    assert check(model_claim(derivation, "skid-reduces-to-paper-S", broken)).verdict == "erratum"


def test_lyapunov_derivative_at_the_icr_holds_exactly(derivation):
    for claim_id in ("skid-V-dot-at-ICR", "skid-unmatched", "skid-projection-weights",
                     "skid-composite-rest"):
        result = check(control_claim(derivation.skid_control, claim_id))
        assert result.verdict == "holds" and result.evidence == "symbolic", claim_id


def _mutated(control, a_laws=None, p_laws=None):
    a_laws = a_laws or control.a_hat_laws
    p_laws = p_laws or control.p_hat_laws
    closed = close_loop(control.V_dot, a_laws, p_laws, control.p_hat_dot, control.at_truth)
    return dataclasses.replace(control, a_hat_laws=a_laws, p_hat_laws=p_laws, V_dot_closed=closed)


def test_a_flipped_slip_update_law_makes_the_lyapunov_claim_fail(derivation):
    sc = derivation.skid_control
    flipped = _mutated(sc, a_laws=(-sc.a_hat_laws[0], sc.a_hat_laws[1]))
    result = check(control_claim(flipped, "skid-V-dot-at-ICR"))
    assert result.verdict == "erratum" and result.residual != 0


def test_a_flipped_prediction_error_term_makes_the_lyapunov_claim_fail(derivation):
    # A plausible bug: the composite term's sign (−γκs_kε_k written +γκs_kε_k) on one track.
    sc = derivation.skid_control
    term = -gamma * skid_control.kappa * sc.track_speed[0] * sc.prediction_error[0]
    flipped = _mutated(sc, a_laws=(sc.a_hat_laws[0] - 2 * term, sc.a_hat_laws[1]))
    result = check(control_claim(flipped, "skid-V-dot-at-ICR"))
    assert result.verdict == "erratum" and result.residual != 0


def test_the_prediction_error_is_zero_at_the_true_slips_only(derivation):
    sc = derivation.skid_control
    assert check(control_claim(sc, "skid-prediction-error")).verdict == "holds"
    truth = {ah: 1 / th for ah, th in zip(skid_control.a_hat, skid_control.theta, strict=True)}
    assert sc.prediction_error.xreplace(sc.at_truth).xreplace(truth).applyfunc(sp.simplify) == sp.zeros(2, 1)
    # the track speeds swapped (left at −b/2): the error no longer vanishes at the truth
    swapped = dataclasses.replace(sc, prediction_error=sc.prediction_error.xreplace(
        {sc.track_speed[0]: sc.track_speed[1], sc.track_speed[1]: sc.track_speed[0]}))
    assert check(control_claim(swapped, "skid-prediction-error")).verdict == "erratum"


def test_a_dropped_term_of_a_parameter_law_makes_the_lyapunov_claim_fail(derivation):
    sc = derivation.skid_control
    rows = [list(row) for row in sc.p_hat_laws]
    rows[1][0] = 0  # the estimate of p_R0 no longer adapts
    dropped = _mutated(sc, p_laws=tuple(tuple(row) for row in rows))
    assert check(control_claim(dropped, "skid-V-dot-at-ICR")).verdict == "erratum"


def test_the_regressor_reproduces_what_the_torque_must_supply(derivation):
    sc = derivation.skid_control
    for row, Y, p in zip(sc.F, sc.regressor, sc.parameters, strict=True):
        assert sp.expand(row - sum(y * x for y, x in zip(Y, p, strict=True))) == 0
        assert all(y.free_symbols <= set(skid_control.SIGNALS) for y in Y)  # nothing to lump
        assert not any(x.has(*skid_control.SIGNALS) for x in p)  # constants


def test_parameter_laws_are_the_gradient_laws(derivation):
    sc = derivation.skid_control
    for side, e_side in enumerate((e4, e5)):
        for law, Y in zip(sc.p_hat_laws[side], sc.regressor[side], strict=True):
            assert sp.expand(law + skid_control.gamma_p * e_side * Y / k4) == 0


def flipped(estimate, y, lo, hi):
    inwards = ((estimate >= hi) & (y < 0)) | ((estimate <= lo) & (y > 0))
    return sp.Piecewise((0, inwards), (y, True))


def test_a_broken_projection_makes_the_projection_claim_fail(derivation, monkeypatch):
    monkeypatch.setattr(skid_control, "project", flipped)
    result = check(control_claim(derivation.skid_control, "skid-projection"))
    assert result.verdict == "erratum"
    assert result.evidence.startswith("numeric counterexample in the case")


def test_lyapunov_derivative_at_the_icr_is_never_positive(derivation):
    sc = derivation.skid_control
    V_dot = sc.V_dot_closed.xreplace({skid_control.d: skid.x_0})
    rng = random.Random(5)
    for _ in range(100):
        point = {s: rng.uniform(0.1, 3) if s.is_nonnegative else rng.uniform(-3, 3)
                 for s in V_dot.free_symbols}
        assert float(V_dot.xreplace(point)) <= 1e-9


def test_any_lateral_error_is_a_rest_of_the_two_slip_loop(derivation):
    """skid-e2-equilibria holds, and it is not the trivial rest: the gains are the true ones
    (θ_kâ_k = 1) at e2 = 0 and differ from them at any other e2."""
    sc = derivation.skid_control
    result = check(control_claim(sc, "skid-e2-equilibria"))
    assert result.verdict == "holds" and result.evidence == "symbolic"
    values = {b: 0.65, k2: 8.0, v_r: 0.5, omega_r: 0.3}
    assert sc.equilibrium_gains.xreplace({e2: 0}) == sp.Matrix([1, 1])
    off = sc.equilibrium_gains.xreplace({**values, e2: 0.05})
    assert all(abs(g - 1) > 0.01 for g in off)
