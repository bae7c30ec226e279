"""§3.2: the update law solved for, and what the printed one leaves behind."""

import sympy as sp
from trackslip_gen.derive import printed
from trackslip_gen.derive.adaptation import COMMAND_15, CONSTANT_A, NO_COUPLING, TRUE_SLIP_19
from trackslip_gen.derive.symbols import a_hat_dot, a_tilde, b, omega_c, v_c


def _paper_path(expr):
    for assumption in (CONSTANT_A, NO_COUPLING, TRUE_SLIP_19, COMMAND_15):
        expr = expr.subs(assumption.subs)
    return sp.expand(expr)


def test_the_solved_law_removes_every_a_tilde_term(derivation):
    ad = derivation.adaptation
    V_dot = _paper_path(ad.V_dot.subs(a_hat_dot, ad.update_law))
    assert sp.simplify(V_dot.diff(a_tilde)) == 0


def test_the_printed_law_leaves_a_term_that_vanishes_only_for_b_equal_2(derivation):
    ad = derivation.adaptation
    V_dot = _paper_path(ad.V_dot.subs(a_hat_dot, printed.eq23_update(v_c, omega_c)))
    leftover = sp.factor(V_dot.diff(a_tilde))
    assert leftover != 0
    assert sp.simplify(leftover.subs(b, 2)) == 0


def test_estimated_xi_d_is_exact_when_the_estimate_is_right(derivation):
    ad = derivation.adaptation
    eta = ad.eta_robot.subs({a_tilde: 0, sp.Symbol("e4", real=True): 0, sp.Symbol("e5", real=True): 0})
    assert sp.simplify(eta - sp.Matrix([v_c, omega_c])) == sp.zeros(2, 1)
