"""§3.2 Update law and Lyapunov analysis, eqs (20)–(25) and V̈.

With the slip unknown, ξ_d uses the estimate â of a = 1/(1 − i), i.e. T⁻¹ at the
estimated slip î = 1 − 1/â. The robot then moves with η = T(i)(ξ_d + e_d), which
gives the error dynamics (20). The update law is not taken from the print: it is
*solved for* as the â̇ that removes every ã term from V̇ (22), then compared with (23).
"""

from dataclasses import dataclass

import sympy as sp

from trackslip_gen.claims import Assumption, Claim

from . import printed
from .algebra import simplified, solve_unique
from .backstepping import Backstepping, e_c, e_d
from .kinematics import Kinematics
from .symbols import (
    DOMAIN,
    Delta_4,
    Delta_5,
    Delta_omega,
    Delta_v,
    a,
    a_dot,
    a_hat,
    a_hat_dot,
    a_tilde,
    domega_r,
    dv_r,
    e4,
    e5,
    e_dot,
    i,
    i_hat,
    k2,
    k3,
    k4,
    omega,
    omega_c,
    omega_r,
    v,
    v_c,
    v_r,
)

SECTION = "3.2"
eta_c = sp.Matrix([v_c, omega_c])
SLIP_OF_A = {i: 1 - 1 / a, i_hat: 1 - 1 / a_hat}
HAT_OF_TILDE = {a_hat: a + a_tilde}

COMMAND_15 = Assumption("v, ω in (20)–(25) are the commanded velocities (15) (stated)",
                        {v_c: printed.EQ15_ETA_C[0], omega_c: printed.EQ15_ETA_C[1]}, stated=True)
NOTATION_K = Assumption("K_2, K_3 in (25) are the gains k_2, k_3 (notation)",
                        {printed.K2: k2, printed.K3: k3}, stated=True)
CONSTANT_A = Assumption("needs a constant (da/dt = 0): the slip steps at t = 30 s and 60 s",
                        {a_dot: 0})
NO_COUPLING = Assumption("needs ξ = ξ_d in the kinematics (e_d = 0 in η = T(i)ξ), as (20) does",
                         {Delta_v: 0, Delta_omega: 0})
NO_COUPLING_ED = Assumption("needs e_d = 0 (ξ = ξ_d) in η = T(i)ξ", {e4: 0, e5: 0})
TRUE_SLIP_19 = Assumption("needs (9) at the true slip (â = a) for (19); the slip is unknown",
                          {Delta_4: 0, Delta_5: 0})
EXACT_ESTIMATE = Assumption("needs â = a (ã = 0): in closed loop ω = (â/a)ω_c + δω",
                            {a_tilde: 0})
TRUE_SLIP_HAT = Assumption("needs (9) evaluated at the true slip: â = a; the slip is unknown",
                           {a_hat: a})
CONSTANT_V_R = Assumption("needs v_r constant (dv_r/dt = 0); the paper assumes only η̇_r bounded",
                          {dv_r: 0, domega_r: 0})


@dataclass(frozen=True)
class Adaptation:
    """The derived objects of §3.2."""

    T_inv_hat: sp.Matrix  # T⁻¹ at the estimated slip: ξ_d = T_inv_hat η_c
    eta_robot: sp.Matrix  # η = T(i)(ξ_d + e_d) in terms of a, ã
    eta_uncoupled: sp.Matrix  # η − δη = (â/a)η_c: the velocity (20) uses
    e_c_dot: sp.Matrix  # (20) derived
    delta_eta: sp.Matrix  # T(i)e_d, the coupling (20) drops
    delta_d: sp.Matrix  # ė_d + k4e_d = (a/â − 1)u, what (19) drops
    e_d_dot: sp.Matrix  # ė_d with τ at the estimated slip
    V_dot_chain: sp.Expr  # dV/dt by the chain rule, ė symbolic
    V_dot: sp.Expr  # with ė from (20) (+ δη) and (19) (+ δ_d)
    a_tilde_coefficient: sp.Expr  # ∂V̇/∂ã (at da/dt = 0)
    update_law: sp.Expr  # the â̇ that makes the ã coefficient vanish
    V_ddot: sp.Expr  # d/dt of (24) by the chain rule
    e3_ddot: sp.Expr  # d/dt of ė3 = ω_r − ω_c(15) by the chain rule


def derive(k: Kinematics, s: Backstepping) -> Adaptation:
    """Derive (20)–(25): error dynamics with â, V̇, the update law, V̈."""
    T_inv_hat = simplified(k.T_inv.subs(i, SLIP_OF_A[i_hat]))
    eta_robot = (k.T * (T_inv_hat * eta_c + e_d)).subs(SLIP_OF_A).subs(HAT_OF_TILDE)
    eta_robot = eta_robot.applyfunc(sp.expand)
    velocity = {v: eta_robot[0], omega: eta_robot[1]}
    e_c_dot = s.e_c_dot.subs(velocity).applyfunc(sp.expand)
    delta_eta = simplified(eta_robot - eta_robot.subs({e_d[0]: 0, e_d[1]: 0}))
    e_d_dot = simplified(s.e_d_dot.subs(SLIP_OF_A))
    delta_d = (e_d_dot + k4 * e_d).applyfunc(sp.factor)
    V = printed.EQ21_V  # (21) adopted as printed
    a_tilde_dot = a_hat_dot - a_dot
    V_dot_chain = ((sp.Matrix([V]).jacobian(sp.Matrix([e_c, e_d])) * e_dot)[0]
                   + V.diff(a_tilde) * a_tilde_dot + V.diff(a) * a_dot)
    # (20) with the coupling δη named, and (19) with the mismatch δ_d named:
    eta_uncoupled = simplified(eta_robot - delta_eta)
    e_c_dot_paper = s.e_c_dot.subs({v: eta_uncoupled[0] + Delta_v, omega: eta_uncoupled[1] + Delta_omega})
    e_d_dot_paper = simplified(e_d_dot - delta_d) + sp.Matrix([Delta_4, Delta_5])
    V_dot = sp.expand(V_dot_chain.subs(dict(zip(e_dot, [*e_c_dot_paper, *e_d_dot_paper], strict=True))))
    coefficient = sp.expand(V_dot.diff(a_tilde).subs(CONSTANT_A.subs))
    (law,) = solve_unique([coefficient], [a_hat_dot], "(23): the â̇ that cancels the ã terms")
    V_ddot = (sp.Matrix([printed.EQ24_V_DOT]).jacobian(sp.Matrix([e_c, e_d])) * e_dot)[0]
    e3_dot = s.e_c_dot[2].subs(omega, printed.EQ15_ETA_C[1])
    e3_ddot = (sp.Matrix([e3_dot]).jacobian(sp.Matrix([*e_c, v_r, omega_r]))
               * sp.Matrix([*e_dot[:3], dv_r, domega_r]))[0]
    return Adaptation(T_inv_hat, eta_robot, eta_uncoupled, e_c_dot, delta_eta, delta_d, e_d_dot, V_dot_chain,
                      V_dot, coefficient, sp.factor(law), V_ddot, e3_ddot)


def claims(k: Kinematics, s: Backstepping, ad: Adaptation) -> list[Claim]:
    """The printed statements of §3.2 against the derivation."""
    printed_20 = printed.eq20_ec_dot(v_c, omega_c)
    rows = ("ė1", "ė2", "ė3")
    e3_dot_closed = s.e_c_dot[2].subs(omega, ad.eta_uncoupled[1] + Delta_omega)
    dV_printed_law = ad.V_dot.subs(a_hat_dot, printed.eq23_update(v_c, omega_c))
    dV_derived_law = ad.V_dot.subs(a_hat_dot, ad.update_law)
    unstated_v = (COMMAND_15, CONSTANT_A, NO_COUPLING, TRUE_SLIP_19)
    coupling_note = (f"δη = T(i)e_d = {sp.sstr(ad.delta_eta.T)}ᵀ and δ_d = ė_d + k4e_d = "
                     f"{sp.sstr(ad.delta_d.T)}ᵀ are what (20) and (19) drop.")
    return [
        Claim("3.2-a", "", SECTION, "a = 1/(1 − i): T(i) = T(0)/a", printed.A_OF_I,
              k.T[0, 0].subs(i, 0) / k.T[0, 0], definition=True, domain=DOMAIN),
        Claim("3.2-xi_d-hat", "16", SECTION,
              "ξ_d = (1/r)[[â, −bâ/2], [â, bâ/2]]η_c is T⁻¹η_c at the estimated slip î = 1 − 1/â",
              printed.eq16_hat_matrix(a_hat), ad.T_inv_hat, domain=DOMAIN),
        Claim("19-unknown-slip", "19", SECTION,
              "(19) ė_d = −k4e_d, used in §3.2 with the slip unknown", printed.EQ19_ED_DOT,
              ad.e_d_dot, (TRUE_SLIP_HAT,),
              note="With τ from (9) at the estimated slip, ξ̇ = (a/â)u and "
                   "ė_d = −k4e_d + (a/â − 1)u.", domain=DOMAIN),
        *[Claim(f"20-{name}", "20", SECTION, f"(20) {name} with the estimate â = a + ã",
                printed_20[row], ad.e_c_dot[row], (NO_COUPLING_ED,), domain=DOMAIN,
                note="The print's last factor of ė3 repeats (v − bω/2); (v + bω/2) is meant."
                if row == 2 else "")
          for row, name in enumerate(rows)],
        Claim("21", "21", SECTION, "V = V1 + ã²/(2γa)", printed.EQ21_V, printed.EQ21_V,
              definition=True, note="Adopted as printed; positive definite because a ≥ 1, γ > 0."),
        Claim("22", "22", SECTION, "V̇ = Σ ∂V/∂e_k ė_k + ã·â̇/(γa)", printed.eq22_v_dot(e_dot),
              ad.V_dot_chain, (CONSTANT_A,), domain=DOMAIN,
              note="dV/dt also has −(ã/(γa) + ã²/(2γa²))·da/dt when the slip changes."),
        Claim("3.2-V-dot-a-tilde", "", SECTION,
              "V̇ = V̇1 + (ã/a)[â̇/γ − (v e1 + bω sin e3/(2k2))]: the coefficient of ã",
              printed.v_dot_substituted(v_c, omega_c).diff(a_tilde), ad.V_dot.diff(a_tilde),
              (CONSTANT_A,), domain=DOMAIN,
              note="The derivation gives ω sin(e3)/k2: there is no factor b/2."),
        Claim("23", "23", SECTION, "the update law â̇ that cancels every ã term in V̇",
              printed.eq23_update(v_c, omega_c), ad.update_law, (CONSTANT_A,), domain=DOMAIN,
              note="Solved from ∂V̇/∂ã = 0. The printed law equals it only if b = 2."),
        Claim("24", "24", SECTION, "V̇ = −k1e1² − (k3/k2)sin²e3 − e4² − e5² under the derived law",
              printed.EQ24_V_DOT, dV_derived_law, unstated_v, domain=DOMAIN, note=coupling_note),
        Claim("24-printed-law", "24", SECTION, "(23) as printed makes V̇ equal (24)",
              printed.EQ24_V_DOT, dV_printed_law, unstated_v, domain=DOMAIN,
              note="With the printed law a term (ã/a)(b/2 − 1)ω sin(e3)/k2 of no fixed sign "
                   "remains, so V̇ ≤ 0 is not shown."),
        Claim("3.2-V-ddot", "", SECTION, "V̈ = −2k1e1ė1 − (2k3/k2)sin e3 cos e3 ė3 − 2e4ė4 − 2e5ė5",
              printed.v_ddot(e_dot), ad.V_ddot, domain=DOMAIN,
              note="The print repeats −2e4ė4 where −2e5ė5 belongs."),
        Claim("25", "25", SECTION, "ė3 = ω_r − ω = −v_r k2 e2 − k3 sin e3", printed.EQ25_E3_DOT,
              e3_dot_closed, (NOTATION_K, COMMAND_15, EXACT_ESTIMATE, NO_COUPLING), domain=DOMAIN,
              note="The step e_3 → 0 ⇒ v_r e_2 → 0 needs ω = ω_c, which the proof never shows "
                   "(it shows no convergence of ã)."),
        Claim("25-e3-ddot", "25", SECTION, "ë3 = −v_r k2 ė2 − k3 cos e3 ė3",
              printed.e3_ddot(e_dot[1], e_dot[2]), ad.e3_ddot, (NOTATION_K, CONSTANT_V_R),
              domain=DOMAIN),
    ]

