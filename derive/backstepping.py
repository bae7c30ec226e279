"""§3.1 Backstepping controller design, eqs (9)–(19) with V0, V̇0, V1, V̇1.

The paper's design choices are adopted as printed: the error (13), the Fierro–Lewis
velocity law (15), the auxiliary input (18) and the Lyapunov functions V0, V1. What
follows from them (the torque law that makes ξ̇ = u, the error dynamics (14), the
Lyapunov derivatives) is derived and compared with the print.
"""

from dataclasses import dataclass

import sympy as sp

from trackslip_gen.claims import Assumption, Claim

from . import printed
from .algebra import simplified, solve_unique
from .dynamics import Dynamics
from .kinematics import Kinematics, rotation
from .symbols import (
    DOMAIN,
    X,
    X_r,
    Y,
    Y_r,
    e1,
    e2,
    e3,
    e4,
    e5,
    i,
    i_hat,
    k4,
    omega,
    omega_L,
    omega_R,
    omega_r,
    psi,
    psi_r,
    tau_L,
    tau_R,
    u1,
    u2,
    v,
    v_r,
    xi_d_dot_L,
    xi_d_dot_R,
)

SECTION = "3.1"
q = sp.Matrix([X, Y, psi])
q_r = sp.Matrix([X_r, Y_r, psi_r])
e_c = sp.Matrix([e1, e2, e3])
e_d = sp.Matrix([e4, e5])
eta = sp.Matrix([v, omega])
eta_r = sp.Matrix([v_r, omega_r])
xi = sp.Matrix([omega_L, omega_R])
u = sp.Matrix([u1, u2])
xi_d_dot = sp.Matrix([xi_d_dot_L, xi_d_dot_R])

NEGLECT_SLIP = Assumption("slip neglected in §3.1: i = 0 (stated)", {i: 0}, stated=True)
TRUE_SLIP_IN_9 = Assumption("(9) evaluated at the plant's true slip (stated in §3.1)", {i_hat: i},
                            stated=True)
VELOCITY_IS_COMMAND = Assumption("the body velocity is the command (15): η = η_c (stated)",
                                 {v: printed.EQ15_ETA_C[0], omega: printed.EQ15_ETA_C[1]},
                                 stated=True)


@dataclass(frozen=True)
class Backstepping:
    """The derived objects of §3.1."""

    e_c_of_q: sp.Matrix  # (13) from the rotation
    e_c_dot: sp.Matrix  # (14) in error coordinates, for any body velocity η
    torque: sp.Matrix  # (9) solved: the τ with ξ̇ = u, at the controller's slip î
    u_law: sp.Matrix  # (18) adopted as printed, written with e_d = ξ − ξ_d
    xi_dot_closed: sp.Matrix  # ξ̇ of the plant (8) under that τ
    e_d_dot: sp.Matrix  # (19) derived: ξ̇ − ξ̇_d with u from (18)
    V0_dot: sp.Expr  # ∇V0 · ė for any η
    V1_dot: sp.Expr  # ∇V1 · ė with η = T(i)ξ and ė_d from (19)


def tracking_error(pose: sp.Matrix, reference: sp.Matrix) -> sp.Matrix:
    """(13): the pose error in the robot frame, Rᵀ(ψ)(q_r − q)."""
    return rotation(pose[2]).T * (reference - pose)


def to_error_coordinates(expr: sp.Matrix) -> sp.Matrix:
    """Rewrite an expression of (q, q_r) in (q, e_c) by q_r = q + R(ψ)e_c; ψ cancels."""
    offset = rotation(psi) * e_c
    subs = {X_r: X + offset[0], Y_r: Y + offset[1], psi_r: psi + e3}
    return expr.subs(subs).applyfunc(lambda x: sp.trigsimp(sp.expand(sp.expand_trig(x))))


def derive(k: Kinematics, d: Dynamics) -> Backstepping:
    """Derive (9), (11), (14), (19) and the Lyapunov derivatives of §3.1."""
    e = tracking_error(q, q_r)
    q_r_dot = k.S_a.subs(psi, psi_r) * eta_r  # (12): the reference obeys (4)
    e_dot_q = e.jacobian(q) * (k.S_a * eta) + e.jacobian(q_r) * q_r_dot
    e_c_dot = to_error_coordinates(e_dot_q)
    tau = sp.Matrix([tau_L, tau_R])
    at_hat = {i: i_hat}
    solved = solve_unique(list(d.M_bar.subs(at_hat) * u - d.B_bar.subs(at_hat) * tau), list(tau),
                          "(9): the torque that gives ξ̇ = u")
    torque = sp.Matrix([sp.factor(x) for x in solved])
    xi_dot_closed = simplified(d.xi_dot_constant_slip.subs(dict(zip(tau, torque, strict=True))))
    u_law = printed.eq18_u(xi_d_dot, xi - e_d, xi)  # ξ_d = ξ − e_d
    e_d_dot = simplified(xi_dot_closed.subs(dict(zip(u, u_law, strict=True))) - xi_d_dot)
    grad_V0 = sp.Matrix([printed.V0]).jacobian(e_c)
    V0_dot = (grad_V0 * e_c_dot)[0]
    xi_d = k.T_inv * printed.EQ15_ETA_C  # (16) with the slip the design assumes
    eta_robot = k.T * (xi_d + e_d)
    grad_V1 = sp.Matrix([printed.V1]).jacobian(sp.Matrix([e_c, e_d]))
    e_dot_all = sp.Matrix([e_c_dot.subs({v: eta_robot[0], omega: eta_robot[1]}), e_d_dot])
    V1_dot = (grad_V1 * e_dot_all)[0]
    return Backstepping(e, e_c_dot, torque, u_law, xi_dot_closed, e_d_dot, V0_dot, V1_dot)



def claims(k: Kinematics, d: Dynamics, s: Backstepping) -> list[Claim]:
    """The printed statements of §3.1 against the derivation."""
    tau_printed = (d.B_bar.inv() * d.M_bar * u).subs(i, i_hat)  # (9) with the derived B
    e_dot_printed = printed.eq14_ec_dot(v, omega)
    e_dot_all = sp.Matrix([s.e_c_dot, s.e_d_dot])
    grad_V1 = sp.Matrix([printed.V1]).jacobian(sp.Matrix([e_c, e_d]))
    return [
        Claim("9", "9", SECTION, "τ = B̄⁻¹M̄u is the torque that gives ξ̇ = u in (8)",
              tau_printed, s.torque, definition=True, domain=DOMAIN),
        Claim("10", "10", SECTION, "q̇ = S(q)ξ", printed.EQ1_S, k.S, domain=DOMAIN, restates="1"),
        Claim("11", "11", SECTION, "ξ̇ = u: (8) under the torque (9)", u, s.xi_dot_closed,
              (TRUE_SLIP_IN_9,),
              note="With M̄, B̄ evaluated at a slip î ≠ i the plant gives ξ̇ = (1 − î)/(1 − i)·u.",
              domain=DOMAIN),
        Claim("12", "12", SECTION, "q̇_r = S_a(q_r)η_r: the reference obeys (4)",
              printed.EQ12_SA_R, k.S_a.subs(psi, psi_r), definition=True),
        Claim("13", "13", SECTION, "e_c = R(ψ)(q_r − q), the error in the robot frame",
              printed.EQ13_EC, s.e_c_of_q, definition=True),
        Claim("14", "14", SECTION, "ė_c from (4) and (13), for the body velocity η = (v, ω)",
              e_dot_printed, s.e_c_dot, domain=DOMAIN),
        Claim("15", "15", SECTION, "η_c = (v_r cos e3 + k1e1, ω_r + v_r k2 e2 + k3 sin e3)",
              printed.EQ15_ETA_C, printed.EQ15_ETA_C, definition=True,
              note="The Fierro–Lewis velocity law, adopted as printed."),
        Claim("3.1-V0-dot-chain", "", SECTION, "V̇0 = e1ė1 + e2ė2 + ė3 sin(e3)/k2",
              printed.v0_dot_chain(s.e_c_dot), s.V0_dot, domain=DOMAIN),
        Claim("3.1-V0-dot", "", SECTION, "V̇0 = −k1e1² − (k3/k2)sin²e3 ≤ 0 under (15)",
              printed.V0_DOT_FINAL, s.V0_dot, (VELOCITY_IS_COMMAND,), domain=DOMAIN),
        Claim("16", "16", SECTION, "ξ_d = (1/r)[[1, −b/2], [1, b/2]]η_c is T⁻¹η_c without slip",
              printed.EQ16_MATRIX, k.T_inv, (NEGLECT_SLIP,), domain=DOMAIN),
        Claim("17", "17", SECTION, "e_d = ξ − ξ_d", e_d, e_d, definition=True),
        Claim("18", "18", SECTION, "u = ξ̇_d + k4(ξ_d − ξ)", printed.eq18_u(xi_d_dot, xi - e_d, xi),
              s.u_law, definition=True, note="Adopted as printed."),
        Claim("19", "19", SECTION, "ė_d = −k4 e_d from (11), (17), (18)",
              printed.EQ19_ED_DOT, s.e_d_dot, (TRUE_SLIP_IN_9,), domain=DOMAIN),
        Claim("3.1-V1", "", SECTION, "V1 = V0 + (e4² + e5²)/(2k4), as expanded in the print",
              printed.V1, printed.V0 + (e4**2 + e5**2) / (2 * k4), definition=True),
        Claim("3.1-V1-dot-chain", "", SECTION,
              "V̇1 = e1ė1 + e2ė2 + ė3 sin(e3)/k2 + e4ė4/k4 + e5ė5/k4",
              printed.v0_dot_chain(e_dot_all) + (e4 * e_dot_all[3] + e5 * e_dot_all[4]) / k4,
              (grad_V1 * e_dot_all)[0], domain=DOMAIN),
        Claim("3.1-V1-dot", "", SECTION,
              "V̇1 = −k1e1² − (k3/k2)sin²e3 − e4² − e5² ≤ 0 with ξ = ξ_d + e_d",
              printed.V1_DOT_FINAL, s.V1_dot, (TRUE_SLIP_IN_9, NEGLECT_SLIP), domain=DOMAIN,
              note="The robot moves with η = T(ξ_d + e_d) = η_c + T e_d, so V̇1 keeps the "
                   "interconnection terms −e1·δv − sin(e3)·δω/k2 with δη = T e_d, of no fixed "
                   "sign; and e_d/k4·ė_d = −(e4² + e5²) only because ė_d = −k4e_d. The printed "
                   "form holds only for e_d = 0. Adding k4·Tᵀ(e1, sin(e3)/k2) to u cancels the "
                   "cross terms (standard backstepping)."),
    ]
