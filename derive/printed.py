"""The paper's statements transcribed exactly as printed, typos included.

Nothing here is used to generate code: these forms exist only to be compared with
the derivations in the section modules. Where the print uses a symbol the paper
never defines (``K_2`` in (25)) the transcription keeps it. In (20) and (23) the
print writes ``v`` and ``ω`` for the commanded velocities of (15); the
transcriptions below take them as arguments so the section modules can say which
velocity they mean.
"""

import sympy as sp

from .symbols import (
    Iz,
    X,
    X_r,
    Y,
    Y_r,
    a,
    a_hat_dot,
    a_tilde,
    b,
    e1,
    e2,
    e3,
    e4,
    e5,
    gamma,
    i,
    k1,
    k2,
    k3,
    k4,
    m,
    omega_L,
    omega_R,
    omega_r,
    psi,
    psi_r,
    r,
    v_r,
)

half = sp.Rational(1, 2)


def slip_ratio(wheel_speed: sp.Expr, ground_speed: sp.Expr) -> sp.Expr:
    """§2.1 the longitudinal slip ratio of a track, i = (rω − v)/(rω)."""
    return (r * wheel_speed - ground_speed) / (r * wheel_speed)


# §2.1 moving-frame model (unnumbered): v, v_y, ω in terms of the wheel speeds.
MOVING_FRAME = sp.Matrix([
    (r * omega_L * (1 - i) + r * omega_R * (1 - i)) / 2,
    0,
    (-r * omega_L * (1 - i) + r * omega_R * (1 - i)) / b,
])

# (1) S(q)
EQ1_S = sp.Matrix([
    [r * (1 - i) / 2 * sp.cos(psi), r * (1 - i) / 2 * sp.cos(psi)],
    [r * (1 - i) / 2 * sp.sin(psi), r * (1 - i) / 2 * sp.sin(psi)],
    [-r * (1 - i) / b, r * (1 - i) / b],
])

# (2) T
EQ2_T = r * sp.Matrix([[(1 - i) / 2, (1 - i) / 2], [-(1 - i) / b, (1 - i) / b]])

# (3) T^-1
EQ3_TINV = (1 / r) * sp.Matrix([
    [1 / (1 - i), -b / (2 * (1 - i))],
    [1 / (1 - i), b / (2 * (1 - i))],
])

# (4) S_a(q)
EQ4_SA = sp.Matrix([[sp.cos(psi), 0], [sp.sin(psi), 0], [0, 1]])

# (5) A(q)
EQ5_A = sp.Matrix([[-sp.sin(psi), sp.cos(psi), 0]])

# §2.2 inertia matrix M and the input matrix B(q) printed under (6).
M = sp.diag(m, m, Iz)
EQ6_B = (1 / r) * sp.Matrix([
    [sp.cos(psi), sp.cos(psi)],
    [sp.sin(psi), sp.sin(psi)],
    [b / 2, b / 2],
])

# (12) the reference model q̇_r = S_a(q_r) η_r
EQ12_SA_R = sp.Matrix([[sp.cos(psi_r), 0], [sp.sin(psi_r), 0], [0, 1]])

# (13) e_c = R(ψ) (q_r - q)
EQ13_ROTATION = sp.Matrix([
    [sp.cos(psi), sp.sin(psi), 0],
    [-sp.sin(psi), sp.cos(psi), 0],
    [0, 0, 1],
])
EQ13_EC = EQ13_ROTATION * sp.Matrix([X_r - X, Y_r - Y, psi_r - psi])


def eq14_ec_dot(v: sp.Expr, omega: sp.Expr) -> sp.Matrix:
    """(14) as printed, for the body velocity (v, ω)."""
    return sp.Matrix([
        omega * e2 + v_r * sp.cos(e3) - v,
        -omega * e1 + v_r * sp.sin(e3),
        omega_r - omega,
    ])


# (15) η_c
EQ15_ETA_C = sp.Matrix([v_r * sp.cos(e3) + k1 * e1, omega_r + v_r * k2 * e2 + k3 * sp.sin(e3)])

# §3.1 V0 and the printed V̇0 (first line: the chain rule; second line: its value).
V0 = half * (e1**2 + e2**2) + (1 - sp.cos(e3)) / k2
V0_DOT_FINAL = -k1 * e1**2 - k3 / k2 * sp.sin(e3) ** 2


def v0_dot_chain(e_dot: sp.Matrix) -> sp.Expr:
    """First line of V̇0 as printed: e1 ė1 + e2 ė2 + ė3 sin(e3)/k2."""
    return e1 * e_dot[0] + e2 * e_dot[1] + e_dot[2] * sp.sin(e3) / k2


# (16) ξ_d = (1/r) [[1, -b/2], [1, b/2]] η_c
EQ16_MATRIX = (1 / r) * sp.Matrix([[1, -b / 2], [1, b / 2]])

def eq18_u(xi_d_dot: sp.Matrix, xi_d: sp.Matrix, xi: sp.Matrix) -> sp.Matrix:
    """(18) u = ξ̇_d + k4(ξ_d − ξ)."""
    return xi_d_dot + sp.diag(k4, k4) * (xi_d - xi)


# (19) ė_d
EQ19_ED_DOT = -sp.diag(k4, k4) * sp.Matrix([e4, e5])

# §3.1 V1 and V̇1.
V1 = half * (e1**2 + e2**2) + (1 - sp.cos(e3)) / k2 + (e4**2 + e5**2) / (2 * k4)
V1_DOT_FINAL = -k1 * e1**2 - k3 / k2 * sp.sin(e3) ** 2 - e4**2 - e5**2

# §3.2 a = 1/(1-i) and the â form of (16).
A_OF_I = 1 / (1 - i)


def eq16_hat_matrix(a_hat: sp.Expr) -> sp.Matrix:
    """ξ_d with the estimate â (unnumbered, §3.2)."""
    return (1 / r) * sp.Matrix([[a_hat, -b / 2 * a_hat], [a_hat, b / 2 * a_hat]])


def eq20_ec_dot(v: sp.Expr, omega: sp.Expr) -> sp.Matrix:
    """(20) as printed, with v, ω the commanded velocities of (15)."""
    g = (a + a_tilde) / a
    gb = (a + a_tilde) / (b * a)
    return sp.Matrix([
        -g * (e2 / b + half) * (v - b / 2 * omega) + g * (e2 / b - half) * (v + b / 2 * omega)
        + v_r * sp.cos(e3),
        gb * (v - b / 2 * omega) * e1 - gb * (v + b / 2 * omega) * e1 + v_r * sp.sin(e3),
        omega_r + gb * (v - b / 2 * omega) - gb * (v - b / 2 * omega),
    ])


# (21) V
EQ21_V = V1 + a_tilde**2 / (2 * gamma * a)


def eq22_v_dot(e_dot: sp.Matrix) -> sp.Expr:
    """(22) as printed, for the error derivative ė = (ė1, …, ė5)."""
    return (e1 * e_dot[0] + e2 * e_dot[1] + e_dot[2] * sp.sin(e3) / k2
            + e4 / k4 * e_dot[3] + e5 / k4 * e_dot[4] + a_tilde / (gamma * a) * a_hat_dot)


def v_dot_substituted(v: sp.Expr, omega: sp.Expr) -> sp.Expr:
    """V̇ after substituting (19), (20) in (22), as printed (unnumbered)."""
    return V1_DOT_FINAL + a_tilde / a * (
        a_hat_dot / gamma - (v * e1 + b * omega * sp.sin(e3) / (2 * k2)))


def eq23_update(v: sp.Expr, omega: sp.Expr) -> sp.Expr:
    """(23) as printed: the update rule for â."""
    return gamma * (v * e1 + b * omega * sp.sin(e3) / (2 * k2))


# (24) V̇
EQ24_V_DOT = -k1 * e1**2 - k3 / k2 * sp.sin(e3) ** 2 - e4**2 - e5**2


def v_ddot(e_dot: sp.Matrix) -> sp.Expr:
    """V̈ as printed (§3.2, unnumbered), for ė = (ė1, …, ė5)."""
    return (-2 * k1 * e1 * e_dot[0] - 2 * k3 / k2 * sp.sin(e3) * sp.cos(e3) * e_dot[2]
            - 2 * e4 * e_dot[3] - 2 * e4 * e_dot[3])


# (25) with the print's capital K_2, K_3.
K2, K3 = sp.symbols("K_2 K_3", positive=True)
EQ25_E3_DOT = -v_r * K2 * e2 - K3 * sp.sin(e3)


def e3_ddot(e2_dot: sp.Expr, e3_dot: sp.Expr) -> sp.Expr:
    """ë3 as printed after (25)."""
    return -v_r * K2 * e2_dot - K3 * sp.cos(e3) * e3_dot

# §4: the robot (from Zhou et al. 2007) and the control parameters, as printed.
SECTION4_ROBOT = {b: sp.Rational("0.65"), r: sp.Rational("0.35"), m: sp.Rational("0.80"),
                  Iz: sp.Rational("0.0608")}
SECTION4_GAINS = {k1: 6, k2: 8, k3: 6, k4: 10, gamma: 10}
SECTION4_SLIPS = (0, sp.Rational(1, 4))  # i = 0, and i = 0.25 for 30 s ≤ t ≤ 60 s

# Statements no derivation can check, read off the text (reported as they are).
READING_NOTES = (
    "§2.1: v_L, v_R are called the track velocities 'in absence of the slip'; by the slip "
    "definition they are the ground speeds with slip, rω(1 − i).",
    "§2.1 and §3 call the slip time-varying, yet (8) and (22) drop the terms in di/dt "
    "(claims 8, 8-Sdot, 22): the analysis holds between slip changes only.",
    "§3.1: after V̇0 the text says 'Under the conditions V1 > 0, V̇1 ≤ 0', before V1 is "
    "defined; V0 is meant.",
    "§3.1: 'the entire error e = (e_c, e_d) goes to zero as t → 0'; t → ∞ is meant.",
    "§3.2: the domain is written D = {e ∈ R³ | −π < e3 < π} while e = (e_c, e_d) ∈ R⁵.",
    "§3.2: (20), (23) and (25) write v, ω without saying which; read as the commanded "
    "velocities of (15) (the substitution that makes (20) follow from (16) with â).",
    "§3.2: 'the estimates â = a + ã' fixes the sign convention ã = â − a, which (20)–(24) use.",
    "§3.2: (25) writes K_2, K_3 for the gains k_2, k_3.",
    "§3.2: the step 'e3 → 0 ⇒ v_r e2 → 0' uses ω = ω_c, i.e. ã → 0; the update law only "
    "keeps ã bounded, and convergence of â to a needs persistent excitation, not discussed.",
    "Theorem 1 uses the torque law (9), which needs the true slip; with M̄, B̄ at the "
    "estimate, (19) gains the term (a/â − 1)u (claim 19-unknown-slip).",
    "§4: the 'linear' trajectory is given ω_r = 0.3 rad/s (a circle), and the circular one "
    "'v_r = 0.3 rad/s' (no v_r, wrong unit); the simulation scenarios document the reading.",
)
