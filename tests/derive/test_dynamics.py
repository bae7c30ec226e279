"""§2.2: the Lagrangian model, cross-checked against sympy.physics.mechanics."""

import sympy as sp
from sympy.physics.mechanics import LagrangesMethod
from trackslip_gen.derive import printed
from trackslip_gen.derive.dynamics import q_t
from trackslip_gen.derive.symbols import Iz, b, i, lam, m, psi, r, t


def test_equal_torques_give_no_yaw_moment_and_opposite_ones_a_pure_moment(derivation):
    B = derivation.dynamics.B
    assert sp.simplify((B * sp.Matrix([1, 1]))[2]) == 0
    pure = B * sp.Matrix([-1, 1])
    assert sp.simplify(pure[0]) == 0 and sp.simplify(pure[1]) == 0
    assert sp.simplify(pure[2] - b / r) == 0


def test_printed_B_makes_the_reduced_input_matrix_singular(derivation):
    k = derivation.kinematics
    assert sp.simplify((k.S.T * printed.EQ6_B).det()) == 0
    assert sp.simplify(derivation.dynamics.B_bar.det() - (1 - i) ** 2) == 0


def test_reduced_inertia_is_symmetric_positive_definite(derivation):
    M_bar = derivation.dynamics.M_bar
    assert sp.simplify(M_bar - M_bar.T) == sp.zeros(2, 2)
    assert sp.simplify(M_bar.det()).subs({i: 0, r: 1, b: 1, m: 1, Iz: 1}) > 0


def test_lagranges_method_with_the_constraint_gives_the_same_equations(derivation):
    """An independent derivation: sympy.physics.mechanics with nonhol_coneqs.

    LagrangesMethod stores the *negative* constraint Jacobian, so its multiplier has the
    opposite sign of (6)'s λ; we compare M q̈ + Aᵀλ = Bτ with λ_LM = −λ.
    """
    q_dot = q_t.diff(t)
    L = (q_dot.T * sp.diag(m, m, Iz) * q_dot)[0] / 2
    A = derivation.kinematics.A.subs(psi, q_t[2])
    lm = LagrangesMethod(L, list(q_t), nonhol_coneqs=[(A * q_dot)[0]], forcelist=None)
    lm.form_lagranges_equations()
    lhs_ours = derivation.dynamics.lagrange_lhs + A.T * lam
    (lm_lambda,) = lm.lam_vec
    lhs_lm = (lm.mass_matrix_full[3:, 3:] * sp.Matrix([*q_t.diff(t, 2), lm_lambda]))
    # mass_matrix_full · [q̈; λ_LM] = forcing_full, with the constraint row last.
    lhs_lm = sp.Matrix(lhs_lm[:3]).subs(lm_lambda, -lam)
    assert sp.simplify(lhs_lm - lhs_ours) == sp.zeros(3, 1)
