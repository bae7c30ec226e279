"""trackslip-gen's extension, not the paper's: two track slips, lateral skid, turning resistance.

The paper's model (§2) has one slip ratio for both tracks and no lateral velocity. A
skid-steered tracked robot turns by skidding: its instantaneous centre of rotation (ICR)
lies off the axle line, and the ground resists the turn. This module derives the model
with

- a slip ratio per track, i_L and i_R, each as the paper defines it (§2.1), so that a
  track's ground speed is (1 − i_side)·r·ω_side;
- lateral skid through the ICR's longitudinal offset x_0: the body-frame velocity obeys
  the virtual constraint v_y + x_0·ω = 0 (Kozłowski & Pazderski 2004, the x_ICR
  constraint; the ICR kinematics of Martínez et al., IJRR 2005). The point (x_0, 0) of the
  body then has no lateral velocity: it moves like a unicycle. x_0 is assumed constant;
- a turning-resistance moment −c_t·ω about the yaw axis. Wong's terramechanics gives a
  Coulomb-like moment of magnitude ≈ μ_t·W·L/4 (times the sign of ω). It is taken viscous
  here, c_t·ω with c_t ≥ 0 (≈ μ_t·W·L/(4|ω_0|) near a turning rate ω_0), because the
  controller (``derive/skid_control.py``) measures the wheel speeds, not ω: with the slips
  unknown, ω = r(θ_Rω_R − θ_Lω_L)/b, and only a resistance linear in ω keeps the model
  linear in (products of) the unknown constants. Rolling resistance is left out.

The derivation follows ``derive/kinematics.py`` and ``derive/dynamics.py``: S(q), T, A(q)
from the geometry by solve and jacobian, then Lagrange's equations with the multiplier of
A(q)q̇ = 0, reduced by S_aᵀ (q̇ = S_a(q)η, S_aᵀAᵀ = 0) to the body-velocity form and, since
S = S_aT with T constant, by Tᵀ to the wheel-speed form M̄ξ̇ + N = B̄τ. The centre of mass
is assumed at the body origin (the track centre), M = diag(m, m, I); the thrust of a track is
τ/r along x_m at y_m = ±b/2 (as the derived B of claim 6-B); the lateral ground force is the
constraint force.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from trackslip_gen.claims import Assumption, Claim

from . import printed
from .algebra import DerivationError, simplified, solve_unique, trig_reduced
from .dynamics import Dynamics, q_t, tau
from .kinematics import GROUND, TRACK_OFFSET, Kinematics, rotation
from .symbols import DOMAIN, Iz, b, i, m, omega_L, omega_R, psi, psit, r, t

SECTION = "skid"
EXTENSION = "(trackslip-gen's extension, not in the paper)"
i_L, i_R = sp.symbols("i_L i_R", nonnegative=True)  # slip ratio of each track
x_0 = sp.Symbol("x_0", real=True)  # longitudinal offset of the ICR (body frame)
c_t = sp.Symbol("c_t", nonnegative=True)  # turning-resistance coefficient
v_x, v_y, w_z = sp.symbols("v_x v_y w_z", real=True)  # body-frame velocity, solved for
q_dot_values = sp.Matrix(sp.symbols("Xd Yd psid", real=True))
xi = sp.Matrix([omega_L, omega_R])
xi_dot = sp.Matrix(sp.symbols("omega_L_dot omega_R_dot", real=True))
eta_dot = sp.Matrix(sp.symbols("v_dot w_dot", real=True))
LAMBDA = sp.Symbol("lambda", real=True)  # multiplier of A(q)q̇ = 0
PAPER_LIMIT = Assumption("the paper's model: i_L = i_R = i, x_0 = 0, c_t = 0",
                         {i_L: i, i_R: i, x_0: 0, c_t: 0}, stated=True)


@dataclass(frozen=True)
class Skid:
    """The derived skid-steering model."""

    track_speed: sp.Matrix  # ground speed of (left, right) track from its slip ratio
    body_velocity: sp.Matrix  # (v, v_y, ω) in F2 from the wheel speeds
    S: sp.Matrix  # q̇ = S(q)ξ
    T: sp.Matrix  # η = Tξ, η = (v, ω)
    S_a: sp.Matrix  # q̇ = S_a(q)η, S_a = S T⁻¹
    A: sp.Matrix  # A(q)q̇ = 0: v_y + x_0ω = 0
    reduced_eta: sp.Matrix  # S_aᵀ·(Lagrange): M̄_ηη̇ + C(η)η + R − B̄_ητ
    M_bar: sp.Matrix  # SᵀMS
    B_bar: sp.Matrix  # SᵀB
    N: sp.Matrix  # the rest of the reduced equations: M̄ξ̇ + N = B̄τ
    xi_dot: sp.Matrix  # ξ̇ solved from M̄ξ̇ + N = B̄τ
    eta_dot: sp.Matrix  # η̇ solved from the reduction by S_a


def _kinematics() -> tuple[sp.Matrix, sp.Matrix]:
    """Ground speed of each track (slip definition) and the body velocity (v, v_y, ω)."""
    slips = [printed.slip_ratio(w, g) - s for w, g, s in zip(xi, GROUND, (i_L, i_R), strict=True)]
    track_speed = sp.Matrix(solve_unique(slips, list(GROUND), "skid: ground speed of each track",
                                         simplify=False))
    # The point (0, y) of F2 moves along x_m at v − ωy; the ICR lies at x_m = x_0.
    equations = [v_x - w_z * TRACK_OFFSET[side] - g
                 for side, g in zip(("left", "right"), track_speed, strict=True)]
    body = solve_unique([*equations, v_y + x_0 * w_z], [v_x, v_y, w_z],
                        "skid: body velocity from the track speeds and the ICR constraint",
                        simplify=False)
    return track_speed, sp.Matrix(body)


def _lagrange_residual(B: sp.Matrix, A: sp.Matrix, resistance: sp.Matrix) -> sp.Matrix:
    """d/dt ∂T/∂q̇ − ∂T/∂q − Bτ − Q_res + Aᵀλ with T = ½q̇ᵀMq̇, q as functions of time."""
    q_dot = q_t.diff(t)
    kinetic = (q_dot.T * sp.diag(m, m, Iz) * q_dot)[0] / 2
    lhs = sp.Matrix([kinetic.diff(qd).diff(t) - kinetic.diff(qc) for qd, qc in zip(q_dot, q_t, strict=True)])
    timed = {psi: psit}
    return lhs - B.subs(timed) * tau - resistance + A.subs(timed).T * LAMBDA


def _body_velocity_form(B: sp.Matrix, S_a: sp.Matrix, A: sp.Matrix) -> tuple[sp.Matrix, sp.Matrix]:
    """The reduction by S_a (q̇ = S_aη, S_aᵀAᵀ = 0): Sᵀ_a·(Lagrange) with η = (v, ω) as
    functions of time, in plain symbols, and η̇ solved from it."""
    eta_t = sp.Matrix([sp.Function("v")(t), sp.Function("w")(t)])
    S_t = S_a.subs(psi, psit)
    q_dot = S_t * eta_t
    q_ddot = q_dot.diff(t).subs(psit.diff(t), q_dot[2])  # ψ̇ = ω
    resistance = sp.Matrix([0, 0, -c_t * eta_t[1]])  # the moment −c_tω on ψ (virtual work)
    residual = _lagrange_residual(B, A, resistance)
    reduced = S_t.T * residual.subs(dict(zip(q_t.diff(t, 2), q_ddot, strict=True)))
    static = {eta_t[0].diff(t): eta_dot[0], eta_t[1].diff(t): eta_dot[1], eta_t[0]: v_x,
              eta_t[1]: w_z, psit: psi}
    reduced = reduced.applyfunc(lambda e: trig_reduced(sp.expand(e.subs(static))))
    if reduced.has(LAMBDA, psi):
        raise DerivationError(f"skid: the reduction keeps the multiplier or the heading: {reduced}")
    solved = solve_unique(list(reduced), list(eta_dot), "skid: η̇ from the reduced equations",
                          simplify=False)
    return reduced, sp.Matrix(solved)


def derive(B: sp.Matrix) -> Skid:
    """Derive the skid-steering model: kinematics, constraint, reduced dynamics, for the
    generalised force B(q)τ of the track thrusts (§2.2's derived B: the same geometry)."""
    track_speed, body_velocity = _kinematics()
    S = (rotation(psi) * body_velocity).jacobian(xi)
    eta = sp.Matrix([body_velocity[0], body_velocity[2]])
    T = eta.jacobian(xi)
    S_a = rotation(psi) * simplified(body_velocity.jacobian(xi) * T.inv())  # S = R(ψ)·∂(v, v_y, ω)/∂ξ
    body_of_q_dot = rotation(psi).T * q_dot_values
    A = sp.Matrix([body_of_q_dot[1] + x_0 * body_of_q_dot[2]]).jacobian(q_dot_values)
    reduced_eta, eta_dot_solved = _body_velocity_form(B, S_a, A)
    # S = S_a·T with T constant: the reduction by S is Tᵀ times the one by S_a at η̇ = Tξ̇,
    # η = Tξ, so M̄ = TᵀM̄_ηT, B̄ = TᵀB̄_η and N = Tᵀ·(the rest at η = Tξ).
    at_xi = dict(zip((v_x, w_z), T * xi, strict=True))
    M_eta, B_eta = reduced_eta.jacobian(eta_dot), -reduced_eta.jacobian(tau)
    rest = reduced_eta.xreplace({eta_dot[0]: 0, eta_dot[1]: 0, tau[0]: 0, tau[1]: 0})
    M_bar = (T.T * M_eta * T).applyfunc(sp.factor)
    B_bar = (T.T * B_eta).applyfunc(sp.factor)
    N = (T.T * rest.xreplace(at_xi)).applyfunc(sp.expand)
    xi_dot_solved = T.inv() * eta_dot_solved.xreplace(at_xi)
    return Skid(track_speed, body_velocity, S, T, S_a, A, reduced_eta, M_bar, B_bar, N,
                xi_dot_solved, eta_dot_solved)


def claims(k: Kinematics, d: Dynamics, sk: Skid) -> list[Claim]:
    """The skid model derived, and that it is the paper's model when the extra parameters
    vanish (trackslip-gen's statements)."""
    domain = {**DOMAIN, i_L: (0.0, 0.9), i_R: (0.0, 0.9)}
    speeds = [(1 - s) * r * w for s, w in zip((i_L, i_R), xi, strict=True)]
    omega_body = (speeds[1] - speeds[0]) / b
    eta_dot_v, eta_dot_w = eta_dot
    kp_form = sp.Matrix([
        m * (eta_dot_v + x_0 * w_z**2) - (tau[0] + tau[1]) / r,
        (Iz + m * x_0**2) * eta_dot_w - m * x_0 * v_x * w_z + c_t * w_z + b * (tau[0] - tau[1]) / (2 * r)])
    limit = (PAPER_LIMIT,)
    note = "The 'printed' form here is the statement trackslip-gen makes, not the paper's."
    return [
        Claim("skid-slip-ratios", "", SECTION,
              f"{EXTENSION} a slip ratio per track, i_k = (rω_k − v_k)/(rω_k) as in §2.1: "
              "v_k = (1 − i_k)rω_k", sp.Matrix(speeds), sk.track_speed, definition=True,
              note="Solved from the paper's definition (§2.1) with i_L, i_R in place of i. " + note),
        Claim("skid-moving-frame", "", SECTION,
              f"{EXTENSION} body velocity with the ICR at x_m = x_0 (v_y + x_0ω = 0, "
              "Kozłowski & Pazderski 2004): v = (v_L + v_R)/2, v_y = −x_0ω, ω = (v_R − v_L)/b",
              sp.Matrix([(speeds[0] + speeds[1]) / 2, -x_0 * omega_body, omega_body]),
              sk.body_velocity, domain=domain,
              note="Solved from the tracks' longitudinal speeds v − ωy at y = ±b/2 and the "
                   "virtual constraint; the ICR is at (x_0, v/ω) (Martínez et al. 2005). " + note),
        Claim("skid-AS", "", SECTION, f"{EXTENSION} A(q)S(q) = 0 with A(q) = (−sin ψ, cos ψ, x_0)",
              sp.zeros(1, 2), sk.A * sk.S, domain=domain,
              note=f"A(q) is the Jacobian of v_y + x_0ω in q̇: {sp.sstr(sk.A.tolist())}. " + note),
        Claim("skid-S_a", "", SECTION,
              f"{EXTENSION} q̇ = S_a(q)η with S_a = ST⁻¹ = R(ψ)·[[1, 0], [0, −x_0], [0, 1]], "
              "free of both slips", rotation(psi) * sp.Matrix([[1, 0], [0, -x_0], [0, 1]]),
              sk.S_a, domain=domain,
              note="The point (x_0, 0) of the body moves like a unicycle with (v, ω). " + note),
        Claim("skid-dynamics", "", SECTION,
              f"{EXTENSION} S_aᵀ·(Lagrange with the multiplier of A(q)q̇ = 0): "
              "m(v̇ + x_0ω²) = (τ_L + τ_R)/r, (I + mx_0²)ω̇ − mx_0vω + c_tω = b(τ_R − τ_L)/(2r)",
              kp_form, sk.reduced_eta, domain=domain,
              note="M̄_ηη̇ + C(η)η + R(η) = B̄_ητ with M̄_η = diag(m, I + mx_0²), "
                   "C(η) = mx_0ω[[0, 1], [−1, 0]] (skew: ηᵀCη = 0), R = (0, c_tω), "
                   "B̄_η = [[1, 1], [−b/2, b/2]]/r: the form of Kozłowski & Pazderski (2004) for "
                   "the body origin at the centre of mass, linear in the unknowns (x_0, x_0², "
                   "c_t) with m, I known. The turning resistance is viscous (c_t ≥ 0): Wong's "
                   "moment μ_tWL/4·sign ω linearised, so that with the wheel speeds measured "
                   "and the slips unknown the model stays linear in products of the unknowns. "
                   "In wheel speeds: M̄ξ̇ + N(ξ) = B̄τ, M̄ = TᵀM̄_ηT, B̄ = TᵀB̄_η = "
                   f"{sp.sstr(sk.B_bar.tolist())}. " + note),
        Claim("skid-reduces-to-paper-S", "", SECTION,
              f"{EXTENSION} with i_L = i_R = i, x_0 = 0, c_t = 0 the skid S(q) is the derived (1)",
              k.S, sk.S, limit, domain=domain, note=note),
        Claim("skid-reduces-to-paper-A", "", SECTION,
              f"{EXTENSION} in the same limit the skid A(q) is the derived (5)",
              k.A, sk.A, limit, domain=domain, note=note),
        Claim("skid-reduces-to-paper-xi-dot", "", SECTION,
              f"{EXTENSION} in the same limit the skid ξ̇ is the derived (8) between slip changes",
              d.xi_dot_constant_slip, sk.xi_dot, limit, domain=domain,
              note="ξ̇ = T⁻¹η̇ of the reduction by S_a, against §2.2's reduction by S. " + note),
    ]
