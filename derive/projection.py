"""Projection of the corrected design's estimates (not in the paper): V̇_c ≤ 0 survives it.

The corrected design (``derive/correction.py``) proves V̇_c ≤ 0 but lets both estimates
wander: θ̂, an estimate of 1/a, can change sign, and the torque τ = B̄(0)⁻¹M̄(0)·θ̂ν with it.
Since i ∈ [0, 1), a = 1/(1 − i) ≥ 1; a designer who knows a ∈ [a_min, a_max] (a_min ≥ 1)
keeps

    â ∈ [a_min, a_max],   θ̂ ∈ [1/a_max, 1/a_min]

with the standard (discontinuous) projection operator of adaptive control (Ioannou & Sun,
*Robust Adaptive Control*, §4.6, where the smooth variant is also given): for an estimate
x̂ with bounds [lo, hi] and unprojected update y,

    Proj(x̂, y) = 0   if x̂ ≥ hi and y > 0, or x̂ ≤ lo and y < 0   (pointing outwards),
    Proj(x̂, y) = y   otherwise,

so â̇ = Proj(â, y_a) and θ̂̇ = Proj(θ̂, y_θ) with y_a, y_θ the laws the correction solves for
(the corrected (23) and θ̂̇ = −γ2e_dᵀν/k4). Started inside, the estimates then never leave
their intervals in continuous time. In discrete time (the microcontroller's explicit Euler
step) the update can step over a bound; the implementation clamps the estimate into its
interval after each Euler step, which is the projection's discrete counterpart but not what
the Lyapunov argument below covers (that argument is about the continuous-time laws).

V_c is affine in â̇ and θ̂̇ (checked: a step of the derivation), with ∂V̇_c/∂â̇ = ã/(γa) and
∂V̇_c/∂θ̂̇ = θ̃/γ2, so with the projected laws

    V̇_c = −k1e1² − (k3/k2)sin²e3 − |e_d|²/a + ã(Proj(â, y_a) − y_a)/(γa)
                                                + θ̃(Proj(θ̂, y_θ) − y_θ)/γ2

and the bound survives if each projection removes only a term of the helpful sign,
ã·(Proj(â, y) − y) ≤ 0 and θ̃·(Proj(θ̂, y) − y) ≤ 0, whenever the true a lies in
[a_min, a_max]. That is claim ``3.2-corrected-projection``: y_a and y_θ are kept as symbols
(the bound is shown for every value of the unprojected laws, hence for theirs), and the
claims core checks it case by case, the cases parametrising with symbols of known sign
where the true a and each estimate lie (inside, at/below the lower bound, at/above the
upper bound) and which way y points.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import sympy as sp

from trackslip_gen.claims import Assumption, Claim

from . import printed
from .algebra import DerivationError
from .correction import CONSTANT_A_HERE, SECTION, Correction, theta_hat, theta_hat_dot
from .symbols import DOMAIN, a, a_hat, a_hat_dot, a_tilde, e4, e5

a_min, a_max = sp.symbols("a_min a_max", positive=True)
y_a, y_theta = sp.symbols("y_a y_theta", real=True)  # the unprojected laws' values
THETA_BOUNDS = (1 / a_max, 1 / a_min)  # θ̂ estimates 1/a

# Symbols of known sign that parametrise the cases.
_g, _s_a, _s_t = sp.symbols("g s_a s_theta", nonnegative=True)
_h, _p_a, _p_t = sp.symbols("h p_a p_theta", positive=True)
_w_a, _w_t = sp.symbols("w_a w_theta", real=True)

TRUE_A_IN_BOUNDS = Assumption("the true a lies in [a_min, a_max], a_min < a_max (the design's "
                              "premise)", {}, stated=True)
ESTIMATES_KEPT = "â kept in [a_min, a_max] and θ̂ in [1/a_max, 1/a_min]"


def project(estimate: sp.Expr, y: sp.Expr, lo: sp.Expr, hi: sp.Expr) -> sp.Expr:
    """The discontinuous projection: 0 when ``estimate`` is at/outside a bound and ``y``
    points outwards, else ``y`` (Ioannou & Sun §4.6)."""
    outwards = ((estimate >= hi) & (y > 0)) | ((estimate <= lo) & (y < 0))
    return sp.Piecewise((0, outwards), (y, True))


@dataclass(frozen=True)
class Projection:
    """The projected laws of the corrected design and V̇_c under them."""

    a_hat_dot: sp.Expr  # Proj(â, y_a)
    theta_hat_dot: sp.Expr  # Proj(θ̂, y_θ)
    dV_da_hat_dot: sp.Expr  # ∂V̇_c/∂â̇ = ã/(γa), written with â
    dV_dtheta_hat_dot: sp.Expr  # ∂V̇_c/∂θ̂̇ = θ̃/γ2
    V_dot: sp.Expr  # V̇_c with â̇ = Proj(â, y_a), θ̂̇ = Proj(θ̂, y_θ), y = the laws


def derive(cor: Correction) -> Projection:
    """V̇_c under the projected laws, from V̇_c's affine dependence on â̇ and θ̂̇."""
    rates = (a_hat_dot, theta_hat_dot)
    for x, y in itertools.combinations_with_replacement(rates, 2):
        if sp.expand(cor.V_dot.diff(x, y)) != 0:
            raise DerivationError(f"projection: V̇_c is not affine in {x}, {y}")
    at_hat = {a_tilde: a_hat - a}
    d_a = sp.factor(cor.V_dot.diff(a_hat_dot).subs(at_hat))
    d_theta = sp.factor(cor.V_dot.diff(theta_hat_dot))
    if d_a.has(a_hat_dot, theta_hat_dot) or d_theta.has(a_hat_dot, theta_hat_dot):
        raise DerivationError("projection: ∂V̇_c/∂(â̇, θ̂̇) depends on the rates")
    a_law = project(a_hat, y_a, a_min, a_max)
    theta_law = project(theta_hat, y_theta, *THETA_BOUNDS)
    V_dot = cor.V_dot_closed + d_a * (a_law - y_a) + d_theta * (theta_law - y_theta)
    return Projection(a_law, theta_law, d_a, d_theta, V_dot)


def _estimate_cases(name: str, estimate: sp.Symbol, y: sp.Symbol, lo: sp.Expr, hi: sp.Expr,
                    s: sp.Symbol, p: sp.Symbol, w: sp.Symbol) -> list[tuple[str, dict]]:
    """Where one estimate lies and which way its update points; together: everything."""
    inside = lo + (hi - lo) * sp.exp(w) / (1 + sp.exp(w))  # onto (lo, hi) as w runs over R
    return [
        (f"{name} ≥ upper bound, {y} > 0", {estimate: hi + s, y: p}),
        (f"{name} ≥ upper bound, {y} < 0", {estimate: hi + s, y: -p}),
        (f"{name} ≤ lower bound, {y} < 0", {estimate: lo - s, y: -p}),
        (f"{name} ≤ lower bound, {y} > 0", {estimate: lo - s, y: p}),
        (f"{name} anywhere, {y} = 0", {y: 0}),
        (f"{name} inside, any {y}", {estimate: inside}),
    ]


def cases() -> tuple[Assumption, ...]:
    """The case split of ``3.2-corrected-projection``: where a, â and θ̂ lie, signs of y.

    The true a: a = a_min + g, a_max = a + h (g ≥ 0, h > 0), covering [a_min, a_max), or
    a = a_max = a_min + h. Each estimate: at/above its upper bound (hi + s, s ≥ 0),
    at/below its lower bound (lo − s), or inside (lo + (hi − lo)·eʷ/(1 + eʷ), w real);
    and y > 0, y < 0 or y = 0.
    """
    truths = [("a_min ≤ a < a_max", {a: a_min + _g, a_max: a_min + _g + _h}),
              ("a = a_max", {a: a_min + _h, a_max: a_min + _h})]
    out = []
    for (truth, t_subs), (ca, a_subs), (ct, th_subs) in itertools.product(
            truths,
            _estimate_cases("â", a_hat, y_a, a_min, a_max, _s_a, _p_a, _w_a),
            _estimate_cases("θ̂", theta_hat, y_theta, *THETA_BOUNDS, _s_t, _p_t, _w_t)):
        # The estimates' parametrisations use a_min, a_max; the truth's substitution
        # comes last, so that every bound is written in the same symbols.
        subs = {k: sp.sympify(v).subs(t_subs) for k, v in {**a_subs, **th_subs}.items()} | t_subs
        out.append(Assumption(f"{truth}; {ca}; {ct}", subs, stated=True))
    return tuple(out)


def claims(pr: Projection) -> list[Claim]:
    """The projected corrected design keeps V̇_c's bound (trackslip-gen's statement)."""
    bound = printed.V0_DOT_FINAL - (e4**2 + e5**2) / a
    domain = {**DOMAIN, a_hat: (0.5, 12.0), theta_hat: (-0.5, 1.5), a_min: (1.0, 5.0)}
    return [
        Claim("3.2-corrected-projection", "", SECTION,
              "(not in the paper) corrected design with both estimates projected, "
              f"{ESTIMATES_KEPT}: V̇_c ≤ −k1e1² − (k3/k2)sin²e3 − |e_d|²/a whenever the "
              "true a lies in [a_min, a_max]", bound, pr.V_dot,
              (CONSTANT_A_HERE, TRUE_A_IN_BOUNDS), domain=domain, relation="<=", cases=cases(),
              note="Projection Proj(x̂, y) = 0 when x̂ is at/outside [lo, hi] and y points "
                   "outwards, else y (Ioannou & Sun §4.6), for â on [a_min, a_max] and θ̂ on "
                   "[1/a_max, 1/a_min]; y_a, y_θ stand for the unprojected laws (the bound is "
                   "shown for every value). V̇_c is affine in (â̇, θ̂̇) with "
                   f"∂V̇_c/∂â̇ = {sp.sstr(pr.dV_da_hat_dot)} and "
                   f"∂V̇_c/∂θ̂̇ = {sp.sstr(pr.dV_dtheta_hat_dot)}, so projection adds "
                   "ã(Proj − y)/(γa) + θ̃(Proj − y)/γ2, each ≤ 0 in every case: a projection "
                   "only removes a term of the helpful sign. The microcontroller clamps the "
                   "estimates after each explicit Euler step (the discrete counterpart; the "
                   "proof is for the continuous-time laws). The 'printed' form here is the "
                   "statement trackslip-gen makes, not the paper's."),
    ]
