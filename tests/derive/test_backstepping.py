"""§3.1: error dynamics and Lyapunov derivatives, checked by finite differences."""

import math

from trackslip_gen.derive.backstepping import e_c, tracking_error
from trackslip_gen.derive.symbols import X, X_r, Y, Y_r, e1, e2, e3, omega, omega_r, psi, psi_r, v, v_r

STATE = {X: 0.3, Y: -0.7, psi: 0.4, X_r: 1.1, Y_r: 0.2, psi_r: -0.3}
VELOCITY = {v: 0.8, omega: -0.4, v_r: 0.5, omega_r: 0.3}


def _pose_step(values, h):
    """Move robot and reference along (4) and (12) for a time h (Euler, h small)."""
    moved = dict(values)
    moved[X] += h * VELOCITY[v] * math.cos(values[psi])
    moved[Y] += h * VELOCITY[v] * math.sin(values[psi])
    moved[psi] += h * VELOCITY[omega]
    moved[X_r] += h * VELOCITY[v_r] * math.cos(values[psi_r])
    moved[Y_r] += h * VELOCITY[v_r] * math.sin(values[psi_r])
    moved[psi_r] += h * VELOCITY[omega_r]
    return moved


def test_error_dynamics_14_match_a_central_difference(derivation):
    from trackslip_gen.derive.backstepping import q, q_r

    e = tracking_error(q, q_r)
    h = 1e-6
    ahead, behind = _pose_step(STATE, h), _pose_step(STATE, -h)
    numeric = [(float(e[k].subs(ahead)) - float(e[k].subs(behind))) / (2 * h) for k in range(3)]
    errors = {sym: float(val.subs(STATE)) for sym, val in zip(e_c, e, strict=True)}
    symbolic = [float(x.subs(VELOCITY).subs(errors)) for x in derivation.backstepping.e_c_dot]
    assert max(abs(a - b) for a, b in zip(numeric, symbolic, strict=True)) < 1e-6


def test_e_c_dot_is_free_of_the_absolute_heading(derivation):
    assert psi not in set().union(*(x.free_symbols for x in derivation.backstepping.e_c_dot))


def test_V0_dot_is_negative_semidefinite_under_15(derivation):
    from trackslip_gen.derive.backstepping import VELOCITY_IS_COMMAND

    V0_dot = derivation.backstepping.V0_dot.subs(VELOCITY_IS_COMMAND.subs)
    for point in [(0.3, -2.0, 1.0), (-1.0, 0.5, -2.5), (0.0, 3.0, 0.1)]:
        value = V0_dot.subs(dict(zip((e1, e2, e3), point, strict=True)))
        assert float(value.subs({s: 1.3 for s in value.free_symbols})) <= 0


def test_V1_dot_has_cross_terms_of_either_sign(derivation):
    from trackslip_gen.derive.backstepping import NEGLECT_SLIP, TRUE_SLIP_IN_9

    V1_dot = derivation.backstepping.V1_dot.subs(TRUE_SLIP_IN_9.subs).subs(NEGLECT_SLIP.subs)
    sym = {s.name: s for s in V1_dot.free_symbols}
    point = {s: 1 for s in V1_dot.free_symbols}
    # e3 = 0, e1 = 1, k1 small, e4 = e5 = −0.1: the cross term −r e1 (e4 + e5)/2 wins.
    point.update({sym["e3"]: 0, sym["k1"]: 0.01, sym["e4"]: -0.1, sym["e5"]: -0.1})
    assert float(V1_dot.subs(point)) > 0
