"""§2.1: the kinematics derived from the track geometry."""

import sympy as sp
from trackslip_gen.derive import printed
from trackslip_gen.derive.symbols import b, i, omega_L, omega_R, psi, r


def test_equal_wheel_speeds_drive_straight_and_opposite_ones_turn_on_the_spot(derivation):
    S = derivation.kinematics.S
    forward = S * sp.Matrix([1, 1])
    spin = S * sp.Matrix([-1, 1])
    assert sp.simplify(forward[2]) == 0
    assert sp.simplify(spin[0]) == 0 and sp.simplify(spin[1]) == 0
    assert sp.simplify(spin[2] - 2 * r * (1 - i) / b) == 0  # right faster: turn left (ψ grows)


def test_T_inverse_and_S_a_are_consistent(derivation):
    k = derivation.kinematics
    assert sp.simplify(k.T * k.T_inv - sp.eye(2)) == sp.zeros(2, 2)
    assert k.S_a.free_symbols == {psi}  # the slip cancels in S T^-1


def test_the_constraint_annihilates_every_admissible_velocity(derivation):
    k = derivation.kinematics
    assert sp.simplify(k.A * k.S) == sp.zeros(1, 2)


def test_slip_lowers_ground_speed(derivation):
    v = derivation.kinematics.body_velocity[0]
    assert sp.simplify(v.subs({omega_L: 1, omega_R: 1}) - r * (1 - i)) == 0
    assert printed.EQ1_S.shape == derivation.kinematics.S.shape
