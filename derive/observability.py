"""Observability of the slip from the sensors a tracked robot has (not in the paper).

The paper's controller assumes the body velocity η measured. A real robot has wheel
encoders (ξ, the known input), a gyro (ψ̇) and pose fixes (X, Y, ψ). With θ = 1 − i = 1/a
as a constant state, the kinematics (1) read q̇ = S(q, 1 − θ)ξ, θ̇ = 0, for x = (X, Y, ψ, θ)
and ξ piecewise constant. θ is locally observable from outputs h when some Lie derivative
L_f^k h depends on it (the observability rank condition, Hermann & Krener 1977, for the
one state not measured: X, Y, ψ are outputs themselves or do not enter). The measure

    m = Σ_h Σ_{k=0,1} (∂ L_f^k h / ∂θ)²

is positive exactly where the first-order condition holds. Where it vanishes, f ≡ 0 in
the directions that would carry θ, so every higher Lie derivative's θ-derivative vanishes
too: claim ``observability-unobservable-cases`` checks that to order n − 1, so m = 0 there
means unobservable, not merely undecided.

The three sensor sets (claims ``observability-*``; trackslip-gen's statements):
encoders + pose fixes need the robot to move (v ≠ 0 or ω ≠ 0); encoders + gyro need it
to turn (ω_R ≠ ω_L); encoders alone never tell the slip (their reading is the input).
A gyro bias as a second constant state is not separable from θ on a constant turn (one
equation θ r(ω_R − ω_L)/b + b_g for two unknowns): it needs pose fixes or a change of
the turning rate, which the estimator (issue 12) must provide.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from trackslip_gen.claims import Assumption, Claim

from .algebra import simplified, trig_reduced
from .kinematics import Kinematics
from .symbols import X, Y, b, i, omega_L, omega_R, psi, r

SECTION = "obs"
theta = sp.Symbol("theta", positive=True)  # 1 − i = 1/a, the slip state
STATE = sp.Matrix([X, Y, psi, theta])
XI = sp.Matrix([omega_L, omega_R])
STRAIGHT = Assumption("ω_R = ω_L (no turning)", {omega_R: omega_L})
AT_REST = Assumption("ω_L = ω_R = 0 (the robot stands still)", {omega_L: 0, omega_R: 0})


@dataclass(frozen=True)
class Observability:
    """The measure m for each sensor set, and the same to order n − 1."""

    f: sp.Matrix  # ẋ for x = (X, Y, ψ, θ)
    outputs: dict[str, tuple[sp.Expr, ...]]
    measure: dict[str, sp.Expr]
    full_order: dict[str, sp.Expr]


def lie(h: sp.Expr, f: sp.Matrix, state: sp.Matrix = STATE) -> sp.Expr:
    """The Lie derivative L_f h = (∂h/∂x)·f of h along ẋ = f(x), x = ``state``."""
    return sp.expand((sp.Matrix([h]).jacobian(state) * f)[0])


def _measure(outputs: tuple[sp.Expr, ...], f: sp.Matrix, orders: int) -> sp.Expr:
    """Σ_h Σ_{k < orders} (∂ L_f^k h / ∂θ)²."""
    total = sp.Integer(0)
    for h in outputs:
        for _ in range(orders):
            total += sp.diff(h, theta) ** 2
            h = lie(h, f)
    return sp.factor(trig_reduced(sp.expand(total)))


def derive(k: Kinematics) -> Observability:
    """m for encoders + pose, encoders + gyro and encoders alone."""
    q_dot = simplified((k.S * XI).subs(i, 1 - theta))
    f = sp.Matrix([*q_dot, 0])
    outputs = {"pose": (X, Y, psi), "gyro": (q_dot[2],), "encoders": tuple(XI)}
    return Observability(f, outputs,
                         {name: _measure(h, f, 2) for name, h in outputs.items()},
                         {name: _measure(h, f, len(STATE)) for name, h in outputs.items()})


def claims(ob: Observability) -> list[Claim]:
    """The three sensor sets, and that m = 0 means unobservable at every order."""
    stated = " The 'printed' form is trackslip-gen's statement, not the paper's."
    v2 = r**2 * (omega_L + omega_R) ** 2 / 4  # v² at θ = 1, from (2)
    w2 = r**2 * (omega_R - omega_L) ** 2 / b**2  # ω² at θ = 1
    return [
        Claim("observability-encoders-pose", "", SECTION,
              "(not in the paper) from encoders and pose fixes (X, Y, ψ) the slip is locally "
              "observable iff the robot moves: m = v² + ω² at θ = 1 (v, ω from (2))",
              v2 + w2, ob.measure["pose"],
              note="m from the θ-derivatives of L_f X = θr(ω_L + ω_R)cos ψ/2, L_f Y, L_f ψ = "
                   f"θr(ω_R − ω_L)/b: {sp.sstr(ob.measure['pose'])}; zero only at rest." + stated),
        Claim("observability-encoders-gyro", "", SECTION,
              "(not in the paper) from encoders and a gyro (ψ̇, no bias) the slip is locally "
              "observable iff the robot turns, ω_R ≠ ω_L: m = ω² at θ = 1",
              w2, ob.measure["gyro"],
              note=f"h = ψ̇ = θr(ω_R − ω_L)/b, m = {sp.sstr(ob.measure['gyro'])}; a straight "
                   "line at any speed gives the gyro nothing. With a constant gyro bias as a "
                   "state a constant turn does not separate it from θ." + stated),
        Claim("observability-encoders-only", "", SECTION,
              "(not in the paper) from the encoders alone the slip is not observable: m = 0 "
              "for every motion (the reading ξ is the input, T(î)ξ an assumption, not a "
              "measurement)", sp.Integer(0), ob.measure["encoders"],
              note="The harness shows the consequence: with measurement.velocity = "
                   "wheel-odometry, â drifts without bound." + stated),
        Claim("observability-unobservable-cases", "", SECTION,
              "(not in the paper) where m = 0 the slip is unobservable at every order: the "
              "θ-derivatives of L_f^k h, k < 4, all vanish for pose fixes at rest and for the "
              "gyro on a straight line",
              sp.Integer(0),
              ob.full_order["pose"].subs(AT_REST.subs) + ob.full_order["gyro"].subs(STRAIGHT.subs),
              note="Evaluated under the two conditions; both sums are of squares, so each "
                   "vanishes." + stated),
    ]
