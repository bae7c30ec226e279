"""The paper's own proof repaired where it can be (§3.1 and §3.2; not in the paper).

§3.1. With the torque (9) at the true slip, ė_d = −k4e_d (claim 19), but the robot moves
with η = T(i)(ξ_d + e_d) = η_c + T(i)e_d, so V̇1 keeps the interconnection terms
−e1·δv − sin(e3)·δω/k2, δη = T(i)e_d, that the printed V̇1 drops (claim 3.1-V1-dot).
They are bilinear in (e1, sin e3) and e_d and can be dominated by weighting the e_d block:

    V_λ = V0 + λ|e_d|²/(2k4),   λ > 0.

The derivation computes V̇_λ with nothing dropped, writes it (with s3 = sin e3) as the
quadratic form −zᵀPz in z = (e1, s3, e4, e5), reading P off its Hessian, and finds the
condition on λ from the Schur complement of the (diagonal, positive) (e1, s3) block:
P ≻ 0 ⇔ λI − CᵀA⁻¹C ≻ 0 ⇔ λ > λ* = the largest eigenvalue of CᵀA⁻¹C (claim
``3.1-V1-dot-rescaled``); Sylvester's leading minors give the same condition.

§3.2. With the slip unknown (ξ_d and (9) at the estimate î = 1 − 1/â, the update law
solved for in ``derive/adaptation.py``), the same V_λ + ã²/(2γa) leaves, besides the
rescaled quadratic form, exactly the terms in the feedforward ξ̇_d that the torque
mismatch ξ̇ = (a/â)u carries (claim ``3.2-unknown-slip-unmatched``).
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from trackslip_gen.claims import Assumption, Claim

from . import printed
from .adaptation import COMMAND_15, HAT_OF_TILDE, Adaptation
from .algebra import DerivationError
from .backstepping import TRUE_SLIP_IN_9, Backstepping, e_c, e_d, xi_d_dot
from .correction import CONSTANT_A_HERE
from .kinematics import Kinematics
from .symbols import (
    DOMAIN,
    a,
    a_hat,
    a_hat_dot,
    a_tilde,
    b,
    e1,
    e3,
    e4,
    e5,
    gamma,
    i,
    k1,
    k2,
    k3,
    k4,
    omega,
    r,
    v,
)

lam = sp.Symbol("lambda", positive=True)  # the weight of the e_d block in V_λ
s3 = sp.Symbol("s_3", real=True)  # stands for sin(e3) in the quadratic form
z = sp.Matrix([e1, s3, e4, e5])
SLIP_KNOWN = Assumption("(9) and ξ_d = T(i)⁻¹η_c at the true slip: the slip is known",
                        {}, stated=True)


@dataclass(frozen=True)
class Repair:
    """The rescaled Lyapunov function of §3.1 and what §3.2 leaves unmatched."""

    V: sp.Expr  # V_λ = V0 + λ|e_d|²/(2k4)
    V_dot: sp.Expr  # V̇_λ, known slip, nothing dropped
    P: sp.Matrix  # V̇_λ = −zᵀPz, z = (e1, sin e3, e4, e5)
    schur: sp.Matrix  # λI − CᵀA⁻¹C: the Schur complement of the (e1, sin e3) block
    thresholds: tuple[sp.Expr, ...]  # eigenvalues of CᵀA⁻¹C
    lam_min: sp.Expr  # λ* = max(thresholds): P ≻ 0 ⇔ λ > λ*
    minors: tuple[sp.Expr, ...]  # Sylvester's leading principal minors of P
    V_dot_unknown: sp.Expr  # V̇ of V_λ + ã²/(2γa), slip unknown, derived update law
    unmatched: sp.Expr  # the terms of V_dot_unknown linear in ξ̇_d
    matched: sp.Expr  # the rest: a quadratic form in z


def _quadratic_form(expr: sp.Expr, what: str) -> sp.Matrix:
    """P with expr = −zᵀPz (sin e3 read as s3); an error if expr is not such a form."""
    q = sp.expand(expr).subs(sp.sin(e3), s3)
    if not q.free_symbols.isdisjoint({*e_c[1:], *xi_d_dot}) or q.has(sp.sin, sp.cos):
        raise DerivationError(f"{what}: not a form in (e1, sin e3, e4, e5): {sp.sstr(q)}")
    P = (-sp.hessian(q, z) / 2).applyfunc(sp.factor)
    if sp.expand(q + (z.T * P * z)[0]) != 0:
        raise DerivationError(f"{what}: not a homogeneous quadratic form in (e1, sin e3, e4, e5)")
    return P


def derive(k: Kinematics, s: Backstepping, ad: Adaptation) -> Repair:
    """V̇_λ with the slip known, its matrix and the λ condition; the unknown-slip remainder."""
    V = printed.V0 + lam * (e4**2 + e5**2) / (2 * k4)
    errors = sp.Matrix([*e_c, *e_d])
    grad = sp.Matrix([V]).jacobian(errors)
    # Known slip: ξ_d = T(i)⁻¹η_c (16), η = T(i)(ξ_d + e_d), (19) from (9) at the true slip.
    eta_robot = k.T * (k.T_inv * printed.EQ15_ETA_C + e_d)
    e_dot = sp.Matrix([*s.e_c_dot.subs({v: eta_robot[0], omega: eta_robot[1]}),
                       *s.e_d_dot.subs(TRUE_SLIP_IN_9.subs)])
    V_dot = sp.expand(sp.cancel(sp.expand((grad * e_dot)[0].subs(i, 1 - 1 / a))))
    P = _quadratic_form(V_dot, "V̇_λ with the slip known")
    A, C, D = P[:2, :2], P[:2, 2:], P[2:, 2:]
    if not (A.is_diagonal() and all(x.is_positive for x in A.diagonal())):
        raise DerivationError("V̇_λ: the (e1, sin e3) block of P is not diagonal and positive")
    if D != lam * sp.eye(2):
        raise DerivationError("V̇_λ: the e_d block of P is not λI")
    M = (C.T * A.inv() * C).applyfunc(sp.factor)
    thresholds = tuple(sorted((sp.factor(x) for x in M.eigenvals(multiple=True)),
                              key=sp.default_sort_key))
    schur = (D - M).applyfunc(sp.factor)
    minors = tuple(sp.factor(P[:n, :n].det()) for n in range(1, 5))
    # Unknown slip: the paper's design (ξ_d, (9) at î = 1 − 1/â, the derived update law).
    V_unknown = V + a_tilde**2 / (2 * gamma * a)
    e_dot_unknown = sp.Matrix([*ad.e_c_dot, *ad.e_d_dot.subs(HAT_OF_TILDE)])
    V_dot_unknown = ((sp.Matrix([V_unknown]).jacobian(errors) * e_dot_unknown)[0]
                     + V_unknown.diff(a_tilde) * a_hat_dot)
    V_dot_unknown = sp.expand(sp.cancel(sp.expand(
        V_dot_unknown.subs(a_hat_dot, ad.update_law).subs(COMMAND_15.subs))))
    if any(sp.expand(V_dot_unknown.diff(x, y)) != 0 for x in xi_d_dot for y in xi_d_dot):
        raise DerivationError("V̇ with the slip unknown is not affine in ξ̇_d")
    matched = V_dot_unknown.subs({x: 0 for x in xi_d_dot})
    unmatched = sp.factor(sp.expand(V_dot_unknown - matched))
    return Repair(V, V_dot, P, schur, thresholds, sp.Max(*thresholds), minors, V_dot_unknown,
                  unmatched, matched)


def _section4(expr: sp.Expr, slip: sp.Expr) -> sp.Expr:
    values = {**printed.SECTION4_ROBOT, **printed.SECTION4_GAINS, a: 1 / (1 - slip)}
    return expr.subs(values)


def section4_reading(rp: Repair) -> str:
    """What the λ condition means for the paper's gains and robot (§4), in words."""
    no_slip, slip = printed.SECTION4_SLIPS
    worst = _section4(rp.lam_min, no_slip)  # λ* ∝ 1/a², largest at a = 1 (i = 0)
    margins = ", ".join(f"{sp.N(_section4(x, no_slip), 3)}" for x in rp.thresholds)
    decay = {sl: min(sp.N(x, 30) for x in _section4(rp.P.subs(lam, 1), sl).eigenvals(multiple=True))
             for sl in (no_slip, slip)}
    return (f"For §4 (b = {float(printed.SECTION4_ROBOT[b]):g} m, "
            f"r = {float(printed.SECTION4_ROBOT[r]):g} m, "
            f"k1, k2, k3 = {printed.SECTION4_GAINS[k1]}, {printed.SECTION4_GAINS[k2]}, "
            f"{printed.SECTION4_GAINS[k3]}) the two thresholds at a = 1 are {margins}, so "
            f"λ* ≤ {sp.N(worst, 3)} for every slip 0 ≤ i < 1 (λ* ∝ 1/a², a ≥ 1). The paper's own "
            f"V1 (λ = 1) satisfies it {sp.N(1 / worst, 3)} times over: with (9) at the true slip, "
            "V̇1 is negative definite in (e1, sin e3, e4, e5) with the paper's gains although "
            "the printed V̇1 is wrong; V̇1 ≤ −μ(e1² + sin²e3 + |e_d|²) with μ = λ_min(P) = "
            f"{sp.N(decay[no_slip], 3)} at i = 0 and {sp.N(decay[slip], 3)} at i = {float(slip):g}. "
            "k4 and γ do not enter (λ|e_d|²/(2k4) contributes −λ|e_d|² whatever k4; with the "
            "slip known nothing adapts). For λ = 1 in general the condition reads "
            "k1 > r²/(8a²) and k2k3 > r²/(2a²b²).")


def _row_list(M: sp.Matrix) -> str:
    """A matrix on one line, row by row."""
    return sp.sstr(M.tolist())


def claims(rp: Repair) -> list[Claim]:
    """The repaired §3.1 argument and the §3.2 remainder (trackslip-gen's statements)."""
    stated = ("The 'printed' form here is the statement trackslip-gen makes, not the paper's.")
    lam_stated = sp.Max(r**2 / (8 * k1 * a**2), r**2 / (2 * k2 * k3 * b**2 * a**2))
    rescaled_P = rp.P.subs(lam, lam * a / a_hat).subs(HAT_OF_TILDE)
    quadratic = (-(z.T * rescaled_P * z)[0]).subs(s3, sp.sin(e3))
    remainder = (lam * (a / a_hat - 1) * (e_d.T * xi_d_dot)[0] / k4).subs(HAT_OF_TILDE)
    minors = "; ".join(sp.sstr(m) for m in rp.minors)
    return [
        Claim("3.1-V1-dot-rescaled", "", "3.1",
              "(not in the paper) with the slip known, V_λ = V0 + λ|e_d|²/(2k4) has V̇_λ "
              "negative definite in (e1, sin e3, e4, e5) iff λ > λ* = "
              "max(r²/(8k1a²), r²/(2k2k3b²a²))", lam_stated, rp.lam_min, (SLIP_KNOWN,),
              domain=DOMAIN,
              note=f"V̇_λ = −zᵀPz, z = (e1, sin e3, e4, e5), with P = {_row_list(rp.P)} read "
                   "off the Hessian of the derived V̇_λ. Its (e1, sin e3) block A is diagonal "
                   "and positive and its e_d block is λI, so P ≻ 0 ⇔ the Schur complement "
                   f"λI − CᵀA⁻¹C ≻ 0, CᵀA⁻¹C = {_row_list(rp.schur.subs(lam, 0) * -1)}, ⇔ λ "
                   "exceeds both eigenvalues of CᵀA⁻¹C, "
                   f"{', '.join(sp.sstr(x) for x in rp.thresholds)} (along e4 + e5 and "
                   "e5 − e4). Sylvester's leading minors of P say the same: "
                   f"{minors}. " + section4_reading(rp) + " " + stated),
        Claim("3.2-unknown-slip-unmatched", "", "3.2",
              "(not in the paper) with the slip unknown (ξ_d and (9) at î = 1 − 1/â, the "
              "derived (23)), V̇ of V_λ + ã²/(2γa) is −zᵀP(λa/â)z + λ(a/â − 1)e_dᵀξ̇_d/k4: "
              "the last term, V̇ + zᵀP(λa/â)z, is all that stays unmatched", remainder,
              sp.expand(rp.V_dot_unknown - quadratic),
              (CONSTANT_A_HERE,), domain=DOMAIN,
              note="Derived: the ã terms of (20) cancel against the derived (23) and the "
                   "coupling T(i)e_d is the same as with the slip known, but ξ̇ = (a/â)u makes "
                   f"ė_d = −(a/â)k4e_d + (a/â − 1)ξ̇_d. The terms of V̇ in ξ̇_d are "
                   f"{sp.sstr(rp.unmatched)} (ã = â − a). They are what the paper's design "
                   "cannot match: they vanish only for â = a; the weight λ cannot dominate them "
                   "(they are not a form in z: the feedforward ξ̇_d does not vanish with the "
                   "errors); and no update law cancels them, since their ã dependence is "
                   "ã/(a + ã) with the unknown a, so the â̇ that would remove them, "
                   "γλ(a/â)e_dᵀξ̇_d/k4 added to (23), needs the true slip. The quadratic part "
                   "is negative definite if λa/â > λ*. The corrected design "
                   "(derive/correction.py) avoids the mismatch by computing the torque at zero "
                   "slip, so that ξ̇ = aθ̂ν is linear in the new estimate θ̂ of 1/a. With (23) as "
                   "printed, (ã/a)(b/2 − 1)ω sin e3/k2 also remains (claim 24-printed-law); with "
                   "a changing slip, the terms in da/dt of claims 8 and 22. " + stated),
    ]
