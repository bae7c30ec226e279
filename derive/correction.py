"""A corrected design, not in the paper: the Lyapunov derivative with nothing dropped.

The paper's V̇ (24) needs three things its proof does not have (claims 3.1-V1-dot,
19-unknown-slip, 24): the coupling δη = T(i)e_d in the kinematics, and a torque law at the
true slip. Both can be handled. With the torque at zero slip, τ = B̄(0)⁻¹M̄(0)·θ̂ν, the plant
gives ξ̇ = a·θ̂ν (a = 1/(1 − i), since M̄(i)⁻¹B̄(i) = a·M̄(0)⁻¹B̄(0)); θ̂ estimates 1/a. Take

    V_c = V0 + ã²/(2γa) + |e_d|²/(2k4·a) + θ̃²/(2γ2),  θ̃ = θ̂ − 1/a,

and ν = ξ̇_d − k4e_d + k4·T(0)ᵀc, where c = −∂V̇0/∂η is the direction in which the body
velocity enters V̇0. The update laws are solved for as the â̇ and θ̂̇ that remove every ã
and θ̃ term; what remains is checked to be −k1e1² − (k3/k2)sin²e3 − |e_d|²/a ≤ 0.
Projecting both estimates onto known intervals keeps that bound (``derive/projection.py``).
"""

from dataclasses import dataclass

import sympy as sp

from trackslip_gen.claims import Assumption, Claim

from . import printed
from .adaptation import COMMAND_15, Adaptation
from .algebra import simplified, solve_unique
from .backstepping import Backstepping, e_c, e_d, eta, xi_d_dot
from .dynamics import Dynamics
from .kinematics import Kinematics
from .symbols import (
    DOMAIN,
    a,
    a_hat_dot,
    a_tilde,
    e4,
    e5,
    gamma,
    i,
    k4,
    omega,
    tau_L,
    tau_R,
    v,
)

SECTION = "3.2"
theta_hat, theta_hat_dot, theta_tilde = sp.symbols("theta_hat theta_hat_dot theta_tilde", real=True)
gamma2 = sp.Symbol("gamma_2", positive=True)
CONSTANT_A_HERE = Assumption("a constant between slip changes (the design's premise)", {},
                             stated=True)


@dataclass(frozen=True)
class Correction:
    """The derived objects of the corrected design."""

    c: sp.Matrix  # −∂V̇0/∂η: how the body velocity enters V̇0
    nu: sp.Matrix  # ν = ξ̇_d − k4e_d + k4T(0)ᵀc
    torque_gain: sp.Matrix  # B̄(0)⁻¹M̄(0): τ = torque_gain·θ̂ν
    xi_dot: sp.Matrix  # the plant's ξ̇ under τ = B̄(0)⁻¹M̄(0)θ̂ν
    V: sp.Expr  # V_c
    V_dot: sp.Expr  # dV_c/dt with the exact ė (nothing dropped), laws symbolic
    a_hat_law: sp.Expr  # the â̇ that removes the ã terms
    theta_hat_law: sp.Expr  # the θ̂̇ that removes the θ̃ terms
    V_dot_closed: sp.Expr  # V̇_c under both laws and (15)


def derive(k: Kinematics, d: Dynamics, s: Backstepping, ad: Adaptation) -> Correction:
    """Derive the corrected design's laws and its Lyapunov derivative."""
    V0_dot = s.V0_dot
    c = -sp.Matrix([V0_dot]).jacobian(eta).T
    T0 = k.T.subs(i, 0)
    nu = xi_d_dot - k4 * e_d + k4 * T0.T * c
    torque_gain = simplified((d.B_bar.inv() * d.M_bar).subs(i, 0))
    torque = torque_gain * theta_hat * nu
    tau = sp.Matrix([tau_L, tau_R])
    xi_dot = simplified(d.xi_dot_constant_slip.subs(dict(zip(tau, torque, strict=True)))
                        .subs(i, 1 - 1 / a))
    e_d_dot = xi_dot - xi_d_dot
    e_c_dot = s.e_c_dot.subs({v: ad.eta_robot[0], omega: ad.eta_robot[1]})
    V = (printed.V0 + a_tilde**2 / (2 * gamma * a) + (e4**2 + e5**2) / (2 * k4 * a)
         + (theta_hat - 1 / a)**2 / (2 * gamma2))
    errors = sp.Matrix([*e_c, *e_d])
    V_dot = ((sp.Matrix([V]).jacobian(errors) * sp.Matrix([*e_c_dot, *e_d_dot]))[0]
             + V.diff(a_tilde) * a_hat_dot + V.diff(theta_hat) * theta_hat_dot)
    V_dot = sp.expand(V_dot)
    (a_law,) = solve_unique([sp.expand(V_dot.diff(a_tilde))], [a_hat_dot],
                            "corrected design: the â̇ that cancels the ã terms")
    shifted = sp.expand(V_dot.subs(a_hat_dot, a_law).subs(theta_hat, theta_tilde + 1 / a))
    (theta_law,) = solve_unique([sp.expand(shifted.diff(theta_tilde))], [theta_hat_dot],
                                "corrected design: the θ̂̇ that cancels the θ̃ terms")
    closed = V_dot.subs({a_hat_dot: a_law, theta_hat_dot: theta_law}).subs(COMMAND_15.subs)
    return Correction(c, nu, torque_gain, xi_dot, V, V_dot, sp.factor(a_law), sp.factor(theta_law),
                      sp.expand(closed))


def claims(cor: Correction) -> list[Claim]:
    """What the corrected design achieves, as claims trackslip-gen makes (not printed)."""
    return [
        Claim("3.2-corrected-V-dot", "", SECTION,
              "(not in the paper) corrected design: V̇_c = −k1e1² − (k3/k2)sin²e3 − |e_d|²/a ≤ 0, "
              "nothing dropped", printed.V0_DOT_FINAL - (e4**2 + e5**2) / a, cor.V_dot_closed,
              (CONSTANT_A_HERE,), domain=DOMAIN,
              note=f"Torque τ = B̄(0)⁻¹M̄(0)·θ̂ν with ν = {sp.sstr(cor.nu.T)}ᵀ; update laws "
                   f"â̇ = {sp.sstr(cor.a_hat_law)} (the corrected (23)) and "
                   f"θ̂̇ = {sp.sstr(cor.theta_hat_law)}. The 'printed' form here is the "
                   "statement trackslip-gen makes, not the paper's."),
    ]
