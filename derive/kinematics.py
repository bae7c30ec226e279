"""§2.1 Kinematic equations under slip conditions, eqs (1)–(5).

The derivation starts from the geometry of Fig. 1: the tracks touch the ground on
the body's y_m axis at ±b/2 (left track at +b/2), the body moves with velocity v
along x_m and yaw rate ω, and the body has no lateral velocity (v_y = 0). The
longitudinal slip ratio i of both tracks relates the ground speed of a track to its
wheel speed. Everything else is computed.
"""

from dataclasses import dataclass

import sympy as sp

from trackslip_gen.claims import Claim

from . import printed
from .algebra import simplified, solve_unique
from .symbols import DOMAIN, b, i, omega, omega_L, omega_R, psi, v

SECTION = "2.1"
TRACK_OFFSET = {"left": b / 2, "right": -b / 2}  # y_m position of each track (Fig. 1)
GROUND = sp.symbols("v_L v_R", real=True)  # ground speed of each track


def rotation(angle: sp.Expr) -> sp.Matrix:
    """Rotation from the body frame F2 to the fixed frame F1 (planar pose, yaw ``angle``)."""
    return sp.Matrix([
        [sp.cos(angle), -sp.sin(angle), 0],
        [sp.sin(angle), sp.cos(angle), 0],
        [0, 0, 1],
    ])


@dataclass(frozen=True)
class Kinematics:
    """The derived kinematic objects of §2.1."""

    slip_ratios: sp.Matrix  # the slip definition the derivation solves, per track
    track_speed: sp.Matrix  # ground speed of (left, right) track from the slip ratio
    body_velocity: sp.Matrix  # (v, v_y, ω) in F2 from the wheel speeds, (i) inserted
    S: sp.Matrix  # (1)
    T: sp.Matrix  # (2)
    T_inv: sp.Matrix  # (3)
    S_a: sp.Matrix  # (4)
    A: sp.Matrix  # (5)


def derive() -> Kinematics:
    """Derive (1)–(5) from the track geometry and the slip definition."""
    wheels = (omega_L, omega_R)
    slip_ratios = sp.Matrix([printed.slip_ratio(w, g) for w, g in zip(wheels, GROUND, strict=True)])
    track_speed = sp.Matrix(solve_unique(list(slip_ratios - sp.Matrix([i, i])), list(GROUND),
                                         "slip ratio: ground speed of each track"))
    # A rigid body with v_y = 0: the point (0, y) of F2 moves along x_m at v − ω y.
    eta_of_ground = sp.Matrix(solve_unique(
        [v - omega * TRACK_OFFSET[side] - g for side, g in zip(("left", "right"), GROUND, strict=True)],
        [v, omega], "body velocity from the track speeds"))
    eta = eta_of_ground.subs(dict(zip(GROUND, track_speed, strict=True)))
    body_velocity = sp.Matrix([eta[0], 0, eta[1]])
    xi = sp.Matrix([omega_L, omega_R])
    q_dot = rotation(psi) * body_velocity
    S = q_dot.jacobian(xi)
    T = eta.jacobian(xi)
    T_inv = simplified(T.inv())
    S_a = simplified(S * T_inv)
    lateral = (rotation(psi).T * sp.Matrix(sp.symbols("Xd Yd psid", real=True)))[1]
    A = sp.Matrix([lateral]).jacobian(sp.Matrix(sp.symbols("Xd Yd psid", real=True)))
    return Kinematics(slip_ratios, track_speed, body_velocity, S, T, T_inv, S_a, A)


def claims(k: Kinematics) -> list[Claim]:
    """The printed statements of §2.1 against the derivation."""
    return [
        Claim("2.1-slip-ratio", "", SECTION,
              "slip ratio i = (rω_L − v_L)/(rω_L) = (rω_R − v_R)/(rω_R), 0 ≤ i < 1",
              sp.Matrix([printed.slip_ratio(w, g) for w, g in zip((omega_L, omega_R), GROUND, strict=True)]),
              k.slip_ratios, definition=True,
              note="Adopted as printed and solved for the ground speed of each track, v = rω(1 − i). "
                   "The text calls v_L, v_R the velocities 'in absence of the slip'; by this "
                   "definition they are the ground speeds with slip."),
        Claim("2.1-moving-frame", "", SECTION,
              "body velocity in F2: v = r(1−i)(ω_L+ω_R)/2, v_y = 0, ω = r(1−i)(ω_R−ω_L)/b",
              printed.MOVING_FRAME, k.body_velocity, domain=DOMAIN),
        Claim("1", "1", SECTION, "q̇ = S(q)ξ", printed.EQ1_S, k.S, domain=DOMAIN),
        Claim("2", "2", SECTION, "η = Tξ", printed.EQ2_T, k.T, domain=DOMAIN),
        Claim("3", "3", SECTION, "ξ = T⁻¹η", printed.EQ3_TINV, k.T_inv, domain=DOMAIN),
        Claim("4", "4", SECTION, "q̇ = S_a(q)η with S_a = S T⁻¹ free of the slip",
              printed.EQ4_SA, k.S_a, domain=DOMAIN),
        Claim("5", "5", SECTION, "A(q)q̇ = 0 is the lateral constraint v_y = 0",
              printed.EQ5_A, k.A, domain=DOMAIN),
        Claim("5-AS", "5", SECTION, "A(q)S(q) = 0: every q̇ = Sξ satisfies the constraint",
              sp.zeros(1, 2), k.A * k.S, domain=DOMAIN),
    ]
