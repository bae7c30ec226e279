"""§2.2 Dynamic equations of the mobile robot, eqs (6)–(8).

The Lagrange equations with a constraint force: kinetic energy T = ½ q̇ᵀMq̇, the
generalised input force of the two track thrusts τ_k/r (from virtual work at the
contact points of Fig. 1), and the multiplier λ of the constraint A(q)q̇ = 0 (5),
entering as −Aᵀλ as in (6). Eliminating λ: differentiate q̇ = S(q, i)ξ (7) and
multiply by Sᵀ, which annihilates Aᵀ (SᵀAᵀ = 0), leaving M̄ξ̇ + SᵀMṠξ = B̄τ.
"""

from dataclasses import dataclass

import sympy as sp

from trackslip_gen.claims import Assumption, Claim

from . import printed
from .algebra import simplified, solve_unique, trig_reduced
from .kinematics import TRACK_OFFSET, Kinematics, rotation
from .symbols import (
    DOMAIN,
    Iz,
    Xt,
    Yt,
    di,
    i,
    it,
    lam,
    m,
    omega_L,
    omega_Lt,
    omega_R,
    omega_Rt,
    psi,
    psit,
    r,
    t,
    tau_L,
    tau_R,
)

SECTION = "2.2"
q_t = sp.Matrix([Xt, Yt, psit])
xi_t = sp.Matrix([omega_Lt, omega_Rt])
tau = sp.Matrix([tau_L, tau_R])
CONSTANT_SLIP = Assumption("needs i constant (di/dt = 0): the paper calls i time-varying",
                           {sp.Derivative(it, t): 0})


@dataclass(frozen=True)
class Dynamics:
    """The derived dynamic objects of §2.2."""

    M: sp.Matrix  # inertia matrix from T = ½ q̇ᵀMq̇
    B: sp.Matrix  # generalised input force per unit torque, from the geometry
    lagrange_lhs: sp.Matrix  # d/dt ∂T/∂q̇ − ∂T/∂q
    lagrange: sp.Matrix  # (6) as residual: lhs − Bτ + Aᵀλ
    S_dot_term: sp.Matrix  # SᵀMṠ for i = i(t)
    reduced: sp.Matrix  # Sᵀ·(6) with q̇ = Sξ: M̄ξ̇ + SᵀMṠξ − B̄τ
    M_bar: sp.Matrix  # SᵀMS
    B_bar: sp.Matrix  # SᵀB
    xi_dot: sp.Matrix  # ξ̇ solved from the reduced equations, i = i(t)
    xi_dot_constant_slip: sp.Matrix  # the same between slip changes, in plain symbols
    xi_dot_slip_rate: sp.Matrix  # the same for a slip changing at the rate di/dt = di


def _timed(expr: sp.Expr) -> sp.Expr:
    """The kinematic expressions with q and i as functions of time."""
    return expr.subs({psi: psit, i: it})


def _static(expr: sp.Expr) -> sp.Expr:
    """Back to plain symbols once time derivatives are taken."""
    return expr.subs({psit: psi, it: i, omega_Lt: omega_L, omega_Rt: omega_R})


def input_matrix() -> sp.Matrix:
    """B(q) from virtual work: thrust τ_k/r along x_m at each track's contact point."""
    Q = sp.zeros(3, 1)
    for side, torque in zip(("left", "right"), tau, strict=True):
        contact = (rotation(psit) * sp.Matrix([0, TRACK_OFFSET[side], 0]))[:2, 0] + q_t[:2, 0]
        thrust = (torque / r) * rotation(psit)[:2, 0]
        Q += contact.jacobian(q_t).T * thrust
    return sp.trigsimp(_static(Q.jacobian(tau)))


def derive(k: Kinematics) -> Dynamics:
    """Derive (6)–(8) from the kinetic energy, the input geometry and the constraint (5)."""
    q_dot = q_t.diff(t)
    M = sp.diag(m, m, Iz)
    kinetic = (q_dot.T * M * q_dot)[0] / 2
    lhs = sp.Matrix([kinetic.diff(qd).diff(t) - kinetic.diff(qc) for qd, qc in zip(q_dot, q_t, strict=True)])
    B = input_matrix()
    A = _timed(k.A)
    lagrange = lhs - _timed(B) * tau + A.T * lam
    S = _timed(k.S)
    q_ddot = (S * xi_t).diff(t)
    reduced = (S.T * lagrange.subs(dict(zip(q_dot.diff(t), q_ddot, strict=True)))).applyfunc(sp.expand)
    S_dot_term = simplified(S.T * M * S.diff(t))
    M_bar = simplified(k.S.T * M * k.S)
    B_bar = simplified(k.S.T * B)
    # sin²ψ + cos²ψ = 1 applied first: the same equations, and solve takes a third of the time
    solved = solve_unique([trig_reduced(e) for e in reduced], list(xi_t.diff(t)),
                          "(8): ξ̇ from the reduced equations")
    xi_dot = sp.Matrix([sp.factor(x) for x in solved])
    xi_dot_constant = _static(xi_dot.subs(CONSTANT_SLIP.subs))
    xi_dot_rate = simplified(_static(xi_dot.subs(sp.Derivative(it, t), di)))
    return Dynamics(M, B, lhs, lagrange, S_dot_term, reduced, M_bar, B_bar, xi_dot, xi_dot_constant,
                    xi_dot_rate)


def claims(k: Kinematics, d: Dynamics) -> list[Claim]:
    """The printed statements of §2.2 against the derivation."""
    printed_xi_dot = _timed(simplified(k.S.T * printed.M * k.S).inv() * d.B_bar * tau)
    return [
        Claim("2.2-kinetic-energy", "", SECTION, "T = ½ q̇ᵀMq̇ with M = diag(m, m, I)",
              printed.M, d.M, definition=True),
        Claim("6", "6", SECTION,
              "Lagrange's equations with constraint forces give M q̈ = B(q)τ − Aᵀ(q)λ",
              printed.M * q_t.diff(t, 2), d.lagrange_lhs,
              note="Structure of (6): the left side d/dt ∂T/∂q̇ − ∂T/∂q is M q̈. The input "
                   "matrix is checked separately (6-B)."),
        Claim("6-B", "6", SECTION, "B(q): the generalised force of the track torques",
              printed.EQ6_B, d.B,
              note="Thrust τ_L/r acts at the left track (y_m = +b/2), τ_R/r at the right "
                   "(y_m = −b/2); the yaw moment is (b/2r)(τ_R − τ_L). The printed third row "
                   "(b/2, b/2) would turn the robot with the sum of the torques.",
              domain=DOMAIN),
        Claim("7", "7", SECTION, "q̇ = S(q)ξ (7) is (1)", printed.EQ1_S, k.S, domain=DOMAIN,
              restates="1"),
        Claim("8-SA", "8", SECTION, "Sᵀ(q)Aᵀ(q) = 0 eliminates λ",
              sp.zeros(2, 1), k.S.T * k.A.T, domain=DOMAIN),
        Claim("8-Sdot", "8", SECTION, "the Ṡ term SᵀMṠξ vanishes",
              sp.zeros(2, 2), d.S_dot_term, (CONSTANT_SLIP,),
              note="The ψ̇ part of SᵀMṠ vanishes identically; the slip part is −(di/dt)/(1 − i)·M̄.",
              domain=DOMAIN),
        Claim("8", "8", SECTION, "M̄ξ̇ = B̄τ, M̄ = SᵀMS, B̄ = SᵀB (B as derived), solved for ξ̇",
              printed_xi_dot, d.xi_dot, (CONSTANT_SLIP,),
              note="For a time-varying slip the reduced equations are "
                   "M̄ξ̇ = B̄τ + (di/dt)/(1 − i)·M̄ξ; the plant uses (8) between slip changes.",
              domain=DOMAIN),
        Claim("8-Bbar", "8", SECTION, "B̄(q) = Sᵀ(q)B(q) with the printed B(q) is invertible, as (9) needs",
              simplified(k.S.T * printed.EQ6_B), d.B_bar,
              note="With the printed B, SᵀB = [[0, 0], [1 − i, 1 − i]] is singular and the torque "
                   "law (9) does not exist; with the derived B, B̄ = (1 − i)·I.",
              domain=DOMAIN),
    ]
