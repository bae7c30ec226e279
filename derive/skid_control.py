"""trackslip-gen's extension, not the paper's: an adaptive controller for the skid model, proved.

The corrected design (``derive/correction.py``) carried over to ``derive/skid.py``'s model
with both slips, the ICR offset x_0 and the turning resistance c_t unknown. The robot
measures its pose and its wheel speeds ξ (not its body velocity: η = T(θ)ξ needs the
slips), as in the paper. Write θ_k = 1 − i_k = 1/a_k for each track k ∈ {L, R}; then
T(θ) = T(0)·D_θ with D_θ = diag(θ_L, θ_R).

Kinematics. The point P of the body at a design offset d on the x_m axis (d = x_0 would be
the ICR's point, which moves like a unicycle) has body-frame velocity (v, (d − x_0)ω). Its
tracking error e_c (13) and the Fierro–Lewis law (15) are the paper's; the wheel command is
ξ_d = T(î)⁻¹η_c at the estimated slips î_k = 1 − 1/â_k, so η = T(θ)(ξ_d + e_d).

Dynamics. The reduced equations M̄ξ̇ + N(ξ) = B̄τ have B̄ = D_θ·B̄(0) and
N + M̄ξ̇_d = D_θ·F with each row F_k a polynomial in the signals (ξ, ξ̇_d): F_k = Y_k·p_k,
Y_k the signals' monomials, p_k their coefficients (Slotine & Li's regressor, with ξ̇_d kept
symbolic as in the corrected design). The p_k are lumped parameters: constant functions of
the unknowns (θ_L, θ_R, x_0, c_t) and of the robot's (b, r, m, I), one per monomial of the
signals, so the regressor holds no constant to recompute at each step and monomials of the
unknowns that share a signal share an estimate. The torque at zero slip, τ = B̄(0)⁻¹w, with

    w_k = −k4·e_dk + k4·(T(0)ᵀc)_k + Y_k·p̂_k,   c = −∂V̇0/∂η at x_0 = d,

and the Lyapunov function (θ_k > 0 weighs each row: the unknown input gain of row k)

    V = V0 + Σ_k θ_k ã_k²/(2γ) + e_dᵀM̄e_d/(2k4) + Σ_k θ_k |p̂_k − p_k|²/(2γ_p),

M̄ = SᵀMS constant and positive definite. The update laws are solved for as the â̇_k and
p̂̇_k that remove every ã_k and p̃_k term; what remains is checked to be
−k1e1² − (k3/k2)sin²e3 − θ_Le4² − θ_Re5² + (x_0 − d)·e2·ω: the skid term (x_0 − d)e2ω of
the tracked point's lateral velocity cannot be matched (x_0 enters the kinematics through
the point the pose error refers to; the estimate's error would multiply e2ω, which neither
v nor ω can cancel without dividing by a quantity that vanishes), and vanishes when d = x_0.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import sympy as sp

from trackslip_gen.claims import Assumption, Claim

from . import printed
from .adaptation import COMMAND_15, eta_c
from .algebra import DerivationError, solve_unique
from .backstepping import e_c, e_d, eta, q, xi_d_dot
from .kinematics import TRACK_OFFSET, rotation
from .projection import project
from .skid import EXTENSION, SECTION, Skid, c_t, eta_dot, i_L, i_R, v_x, w_z, x_0, xi
from .symbols import DOMAIN, e2, e4, e5, gamma, k4, psi, psi_r, r, tau_L, tau_R

theta = sp.Matrix(sp.symbols("theta_L theta_R", positive=True))  # 1 − i of each track
a_hat = sp.Matrix(sp.symbols("a_hat_L a_hat_R", positive=True))  # estimates of 1/θ
a_hat_dot = sp.Matrix(sp.symbols("a_hat_dot_L a_hat_dot_R", real=True))
a_tilde = sp.Matrix(sp.symbols("a_tilde_L a_tilde_R", real=True))
d, delta = sp.symbols("d delta_x", real=True)  # tracked point's offset; x_0 − d
gamma_p = sp.Symbol("gamma_p", positive=True)
kappa = sp.Symbol("kappa", nonnegative=True)  # weight of the slips' prediction errors
epsilon = sp.Matrix(sp.symbols("epsilon_L epsilon_R", real=True))  # those errors, symbolic
speed = sp.Matrix(sp.symbols("s_L s_R", real=True))  # each track's ground speed, symbolic
rate_gain = sp.Matrix(sp.symbols("g_pL g_pR", real=True))  # p̂̇_kj = g_pk·Y_kj, symbolic
UNKNOWNS = (theta[0], theta[1], x_0, c_t)
SIGNALS = (*xi, *xi_d_dot)  # what the regressor is made of: known at every step
SLIP_OF_THETA = {i_L: 1 - theta[0], i_R: 1 - theta[1]}
NO_SLIP = {theta[0]: 1, theta[1]: 1}
SIDES = ("L", "R")
CONSTANT_PARAMETERS = Assumption("slips, x_0 and c_t constant (the design's premise)", {},
                                 stated=True)
ICR_TRACKED = Assumption("the tracked point is the ICR's: d = x_0 (x_0 known; the claim's premise)",
                         {d: x_0}, stated=True)


@dataclass(frozen=True)
class SkidControl:
    """The derived objects of the skid controller."""

    point: sp.Matrix  # the tracked point P = (X, Y) + R(ψ)(d, 0), with the heading ψ
    e_c_dot: sp.Matrix  # ė_c of the point P, for any η, with x_0 = d + δ
    c: sp.Matrix  # −∂V̇0/∂η at δ = 0
    xi_d: sp.Matrix  # the wheel command T(î)⁻¹η_c at the estimated slips
    eta_robot: sp.Matrix  # η = T(θ)(ξ_d + e_d), ξ_d at the estimates
    input_gain: sp.Matrix  # B̄ = D_θ·B̄(0): the diagonal D_θ
    F: sp.Matrix  # D_θ⁻¹(N + M̄ξ̇_d): what the torque must supply besides the feedback
    regressor: tuple[tuple[sp.Expr, ...], ...]  # Y_k, per row
    parameters: tuple[tuple[sp.Expr, ...], ...]  # p_k (the lumped parameters), per row
    p_hat: tuple[tuple[sp.Symbol, ...], ...]  # their estimates
    p_hat_dot: tuple[tuple[sp.Symbol, ...], ...]  # the estimates' rates, symbolic
    w: sp.Matrix  # τ = B̄(0)⁻¹w
    torque: sp.Matrix  # B̄(0)⁻¹w
    V: sp.Expr
    V_dot: sp.Expr  # dV/dt, nothing dropped, laws symbolic
    track_speed: sp.Matrix  # s_k = v − ω·y_k of the measured η
    prediction_error: sp.Matrix  # ε_k = â_k·s_k − rω_k, measured
    at_truth: dict  # the measured η, ξ at the robot's η = T(θ)ξ, ξ = ξ_d + e_d (the proof's)
    a_hat_laws: tuple[sp.Expr, ...]  # in measured signals (η, ξ, the errors, the estimates)
    p_hat_laws: tuple[tuple[sp.Expr, ...], ...]
    V_dot_closed: sp.Expr  # V̇ under the laws and (15)
    omega_robot: sp.Expr  # the true yaw rate under (15)
    equilibrium_gains: sp.Matrix  # θ_kâ_k at which e1 = e3 = e_d = 0 is at rest, for any e2
    equilibrium_rates: sp.Matrix  # ė_c there (zero: `_equilibria`)
    unit_gain_lateral: sp.Matrix  # the e2 at which each g_k(e2) is 1 (the true slip)


SIDE_OFFSETS = (TRACK_OFFSET["left"], TRACK_OFFSET["right"])
POINT = sp.Matrix([q[0] + d * sp.cos(psi), q[1] + d * sp.sin(psi), psi])  # P of the pose q


def _point_error_dynamics(sk: Skid) -> sp.Matrix:
    """ė_c (13) of P = (X, Y) + R(ψ)(d, 0) for the body velocity η, x_0 = d + δ.

    Ṗ follows from the body origin's q̇ = S_aη; with q_r − P = R(ψ)e_c,
    ė_c = (dRᵀ/dψ)ψ̇R(ψ)e_c + Rᵀ(ψ)(q̇_r − Ṗ), ψ_r = ψ + e3, and ψ cancels.
    """
    P_dot = POINT.jacobian(q) * (sk.S_a.subs(x_0, d + delta) * eta)
    q_r_dot = sk.S_a.subs({x_0: 0, psi: psi_r}) * sp.Matrix(sp.symbols("v_r omega_r", real=True))
    R = rotation(psi)
    e_dot = R.T.diff(psi) * P_dot[2] * R * e_c + R.T * (q_r_dot - P_dot)
    return e_dot.subs(psi_r, psi + e_c[2]).applyfunc(_free_of_heading)


def _free_of_heading(expr: sp.Expr) -> sp.Expr:
    """``expr`` with sin²ψ = 1 − cos²ψ applied; an error if ψ remains."""
    expanded = sp.expand(sp.expand_trig(expr))
    reduced = sp.expand(expanded.subs(sp.sin(psi) ** 2, 1 - sp.cos(psi) ** 2))
    if reduced.has(psi):
        raise DerivationError(f"skid control: the error dynamics depend on ψ: {reduced}")
    return reduced


def _regressor(F: sp.Matrix) -> tuple[tuple[tuple[sp.Expr, ...], tuple[sp.Expr, ...]], ...]:
    """Each row F_k as Y_k·p_k: Y_k the monomials of the signals, p_k their coefficients (the
    lumped parameters, free of the signals)."""
    rows = []
    for k, row in enumerate(F):
        try:
            poly = sp.Poly(sp.expand(row), *SIGNALS)
        except sp.PolynomialError as error:
            raise DerivationError(f"skid control: row {k} of F is not polynomial in the signals") from error
        monomials = [sp.Mul(*(s**n for s, n in zip(SIGNALS, powers, strict=True)))
                     for powers in poly.monoms()]
        rows.append((tuple(monomials), tuple(sp.factor(c) for c in poly.coeffs())))
    return tuple(rows)


def _estimates(parameters: tuple[tuple[sp.Expr, ...], ...], name: str) -> tuple[tuple[sp.Symbol, ...], ...]:
    """Symbols name_L0, name_L1, … and name_R0, … for the parameters of each row."""
    return tuple(tuple(sp.Symbol(f"{name}_{side}{j}", real=True) for j in range(len(row)))
                 for side, row in zip(SIDES, parameters, strict=True))


def _lyapunov(estimates: list[tuple[sp.Expr, ...]], M_bar: sp.Matrix) -> sp.Expr:
    """V = V0 + Σθ_kã_k²/(2γ) + e_dᵀM̄e_d/(2k4) + Σθ_k(p̂ − p)²/(2γ_p), ã_k = â_k − 1/θ_k."""
    slips = sum(th * (ah - 1 / th)**2 for th, ah in zip(theta, a_hat, strict=True)) / (2 * gamma)
    dynamic = sum(th * (ph - p)**2 for th, p, ph, _ in estimates) / (2 * gamma_p)
    return printed.V0 + slips + (e_d.T * M_bar * e_d)[0] / (2 * k4) + dynamic


def _plant(sk: Skid) -> tuple[sp.Matrix, sp.Matrix, sp.Matrix, sp.Matrix]:
    """M̄, N, B̄ in θ, and B̄(0), checked to give B̄ = D_θ·B̄(0)."""
    M_bar, B_bar, N = (x.xreplace(SLIP_OF_THETA) for x in (sk.M_bar, sk.B_bar, sk.N))
    B0 = B_bar.xreplace(NO_SLIP)
    gain = (B_bar * B0.inv()).applyfunc(sp.factor)
    if gain != sp.diag(*theta):
        raise DerivationError(f"skid control: B̄·B̄(0)⁻¹ = {gain} is not diag(θ_L, θ_R)")
    return M_bar, N, B_bar, B0


def derive(sk: Skid) -> SkidControl:
    """The skid controller's laws and its Lyapunov derivative, nothing dropped."""
    e_c_dot = _point_error_dynamics(sk)
    V0_dot = (sp.Matrix([printed.V0]).jacobian(e_c) * e_c_dot)[0]
    c = -sp.Matrix([V0_dot.xreplace({delta: 0})]).jacobian(eta).T
    T = sk.T.xreplace(SLIP_OF_THETA)
    xi_d = T.xreplace({theta[0]: 1 / a_hat[0], theta[1]: 1 / a_hat[1]}).inv() * eta_c
    eta_robot = (T * (xi_d + e_d)).applyfunc(sp.expand)
    M_bar, N, B_bar, B0 = _plant(sk)
    # N + M̄ξ̇_d = Tᵀ(C(η)η + R + M̄_ηTξ̇_d) = D_θ·F with F = T(0)ᵀ(…) at η = Tξ (S = S_aT)
    at_xi = {**dict(zip(eta_dot, T * xi_d_dot, strict=True)), **dict(zip((v_x, w_z), T * xi, strict=True))}
    F = T.xreplace(NO_SLIP).T * sk.reduced_eta.xreplace(SLIP_OF_THETA).xreplace(
        {tau_L: 0, tau_R: 0, **at_xi})
    regressor, parameters = zip(*_regressor(F), strict=True)
    p_hat, p_hat_dot = _estimates(parameters, "p_hat"), _estimates(parameters, "p_hat_dot")
    feedforward = sp.Matrix([sum(y * ph for y, ph in zip(*row, strict=True))
                             for row in zip(regressor, p_hat, strict=True)])  # Y_k·p̂_k
    w = -k4 * e_d + k4 * T.xreplace(NO_SLIP).T * c + feedforward
    M_e_d_dot = B_bar * B0.inv() * w - N - M_bar * xi_d_dot  # M̄ė_d by the reduced equations
    estimates = [(th, *x) for th, *rows in zip(theta, parameters, p_hat, p_hat_dot, strict=True)
                 for x in zip(*rows, strict=True)]
    V = _lyapunov(estimates, M_bar)
    velocity = dict(zip(eta, eta_robot, strict=True))
    kinematic = sp.expand(V0_dot.xreplace(velocity).xreplace({delta: x_0 - d})
                          + sum(V.diff(ah) * rate for ah, rate in zip(a_hat, a_hat_dot, strict=True)))
    dynamic = sp.expand((e_d.T * M_e_d_dot)[0] / k4 + sum(V.diff(ph) * rate for _, _, ph, rate in estimates))
    V_dot = kinematic + dynamic  # â enters only the first part, p̂ only the second
    speeds = sp.Matrix([eta[0] - eta[1] * y for y in SIDE_OFFSETS])  # of the measured η
    errors = sp.Matrix([ah * s - r * w for ah, s, w in zip(a_hat, speeds, xi, strict=True)])
    a_laws, p_laws = _update_laws(kinematic, dynamic, p_hat, p_hat_dot, speeds)
    a_laws = tuple(law.xreplace(dict(zip(epsilon, errors, strict=True))) for law in a_laws)
    at_truth = {**dict(zip(eta, eta_robot, strict=True)),
                **dict(zip(xi, xi_d + e_d, strict=True))}
    closed = close_loop(V_dot, a_laws, p_laws, p_hat_dot, at_truth)
    omega_robot = sp.expand(eta_robot[1].xreplace(COMMAND_15.subs))
    return SkidControl(POINT, e_c_dot, c, xi_d, eta_robot, sp.diag(*theta), F, regressor, parameters,
                       p_hat, p_hat_dot, w, B0.inv() * w, V, V_dot, speeds, errors, at_truth,
                       a_laws, p_laws, closed, omega_robot, *_equilibria(e_c_dot, eta_robot))


GAIN = sp.Matrix(sp.symbols("g_L g_R", positive=True))  # θ_kâ_k: each track's gain error


def _equilibria(e_c_dot: sp.Matrix, eta_robot: sp.Matrix) -> tuple[sp.Matrix, sp.Matrix, sp.Matrix]:
    """The gains θ_kâ_k at which the loop rests with e1 = e3 = e_d = 0 and any e2, ė_c
    there, and the e2 at which each gain is 1 (where the prediction errors vanish). At
    e_d = 0 the robot moves at η = T(0)·diag(θ_kâ_k)·T(0)⁻¹η_c; ė1 = ė3 = 0 are two
    equations linear in the two gains, so each e2 has its own (the estimates' tracking
    terms, ∝ e1 and sin e3, and the p̂ laws, ∝ e_d, are at rest there too; with κ = 0 so
    are the estimates)."""
    moving = eta_robot.xreplace({e_d[0]: 0, e_d[1]: 0}).xreplace(
        {a_hat[k]: GAIN[k] / theta[k] for k in range(2)})
    on_line = {e_c[0]: 0, e_c[2]: 0}
    rates = (e_c_dot.xreplace({delta: 0}).xreplace(dict(zip(eta, moving, strict=True)))
             .xreplace(COMMAND_15.subs).xreplace(on_line))
    gains = sp.Matrix(solve_unique([rates[0], rates[2]], list(GAIN),
                                   "skid control: the gains at rest with e1 = e3 = e_d = 0"))
    unit = sp.Matrix([solve_unique([sp.numer(sp.together(g - 1))], [e2],
                                   "skid control: the e2 at which a track gain is 1")[0]
                      for g in gains])
    return (gains.applyfunc(sp.factor), rates.xreplace(dict(zip(GAIN, gains, strict=True))), unit)


def close_loop(V_dot: sp.Expr, a_laws, p_laws, p_hat_dot, at_truth: dict) -> sp.Expr:
    """V̇ under the update laws, their measured signals at the robot's (``at_truth``: η =
    T(θ)ξ, ξ = ξ_d + e_d), and the velocity law (15)."""
    a_rates = [law.xreplace(at_truth) for law in a_laws]
    laws = dict(zip(a_hat_dot, a_rates, strict=True)) | dict(zip(itertools.chain(*p_hat_dot),
                                                                 itertools.chain(*p_laws), strict=True))
    return sp.expand(V_dot.xreplace(laws).xreplace(COMMAND_15.subs))


def _update_laws(kinematic: sp.Expr, dynamic: sp.Expr, p_hat, p_hat_dot, speeds: sp.Matrix):
    """The rates that turn the ã_k terms of V̇'s kinematic part (at d = x_0: the skid term
    is not matched) into −κθ_kε_k² (V̇ is affine in each ã_k: its coefficient must be
    −κθ_ks_kε_k, ε_k = s_kã_k by claim skid-prediction-error), in ε_k, and that remove every
    p̃ term of its dynamic part (∂V̇/∂p̂ is the coefficient of p̃ = p̂ − p)."""
    matched = kinematic.xreplace({d: x_0})
    shifted = sp.expand(matched.xreplace({ah: at + 1 / th
                                          for ah, at, th in zip(a_hat, a_tilde, theta, strict=True)}))
    a_laws = solve_unique([sp.expand(shifted.diff(at)) + kappa * th * s * eps
                           for at, th, s, eps in zip(a_tilde, theta, speeds, epsilon, strict=True)],
                          list(a_hat_dot), "skid control: the â̇ that leave −κθ_kε_k² of the ã terms",
                          simplify=False)
    estimates, rates = list(itertools.chain(*p_hat)), list(itertools.chain(*p_hat_dot))
    solved = iter(solve_unique([dynamic.diff(ph)], [rate],
                               f"skid control: the {rate} that cancels the error terms of {ph}",
                               simplify=False)[0]
                  for ph, rate in zip(estimates, rates, strict=True))
    p_laws = tuple(tuple(next(solved) for _ in row) for row in p_hat)
    laws = (_tracking_and_prediction(x, eps, s) for x, eps, s in zip(a_laws, epsilon, speeds, strict=True))
    return tuple(laws), p_laws


def _tracking_and_prediction(rate: sp.Expr, eps: sp.Symbol, speed: sp.Expr) -> sp.Expr:
    """An â̇_k as its tracking part, factored, plus −γκ·s_k·ε_k, checked to be its part in
    ε_k: the kernel then computes s_k and ε_k once."""
    rate = sp.expand(rate)
    prediction = -gamma * kappa * speed * eps
    if sp.expand(rate.diff(eps) * eps - prediction) != 0:
        raise DerivationError(f"skid control: the part of {rate} in {eps} is not {prediction}")
    return sp.factor(sp.expand(rate - prediction)) + prediction


# The projection of one estimate x̂ of x ∈ [lo, hi] whose rate enters V̇ as w·(x̂ − x)·x̂̇.
x_hat, x_true, y_x, lo, hi = sp.symbols("x_hat x y lo hi", real=True)
_w, _h, _p = sp.symbols("w h p", positive=True)
_g, _s = sp.symbols("g s", nonnegative=True)
_u = sp.Symbol("u", real=True)


def projection_cases() -> tuple[Assumption, ...]:
    """Where x and x̂ lie and which way y points (cf. ``derive/projection.py``): x = lo + g
    with hi = x + h, or x = hi = lo + h; x̂ at/above hi, at/below lo or inside; y ≷ 0."""
    truths = [("lo ≤ x < hi", {x_true: lo + _g, hi: lo + _g + _h}),
              ("x = hi", {x_true: lo + _h, hi: lo + _h})]
    inside = lo + (hi - lo) * sp.exp(_u) / (1 + sp.exp(_u))  # onto (lo, hi) as u runs over R
    estimates = [("x̂ ≥ hi, y > 0", {x_hat: hi + _s, y_x: _p}),
                 ("x̂ ≥ hi, y < 0", {x_hat: hi + _s, y_x: -_p}),
                 ("x̂ ≤ lo, y < 0", {x_hat: lo - _s, y_x: -_p}),
                 ("x̂ ≤ lo, y > 0", {x_hat: lo - _s, y_x: _p}),
                 ("y = 0", {y_x: 0}), ("x̂ inside, any y", {x_hat: inside})]
    out = []
    for (truth, t_subs), (where, subs) in itertools.product(truths, estimates):
        # the estimate's bounds first, the truth's substitution last (one set of symbols)
        case = {k: sp.sympify(v).subs(t_subs) for k, v in subs.items()} | t_subs
        out.append(Assumption(f"{truth}; {where}", case, stated=True))
    return tuple(out)


def _rates_and_errors(sc: SkidControl) -> list[tuple[sp.Symbol, sp.Expr]]:
    """Each estimate's rate and the weight × error its projection's term carries."""
    slips = [(rate, th * (ah - 1 / th) / gamma) for rate, th, ah in zip(a_hat_dot, theta, a_hat, strict=True)]
    dynamic = [(rate, th * (ph - p) / gamma_p)
               for th, r_h, r_p, r_dot in zip(theta, sc.p_hat, sc.parameters, sc.p_hat_dot, strict=True)
               for ph, p, rate in zip(r_h, r_p, r_dot, strict=True)]
    return slips + dynamic


def claims(sc: SkidControl) -> list[Claim]:
    """The skid controller's Lyapunov derivative, what stays unmatched, and its projection."""
    decay = printed.V0_DOT_FINAL - theta[0] * e4**2 - theta[1] * e5**2
    # each track's ground speed θ_krω_k (the slip ratio of §2.1) at ξ = ξ_d + e_d, and the
    # prediction error it gives: ε_k = ã_ks_k
    wheel = sc.xi_d + e_d
    truth = sp.Matrix([(ah - 1 / th) * th * r * w for ah, th, w in zip(a_hat, theta, wheel, strict=True)])
    composite = -kappa * sum(th * x**2 for th, x in zip(theta, truth.xreplace(COMMAND_15.subs), strict=True))
    domain = {**DOMAIN, x_hat: (-3.0, 3.0)}
    stated = "The 'printed' form here is the statement trackslip-gen makes, not the paper's."
    laws = (f"Torque τ = B̄(0)⁻¹w, w = {sp.sstr(list(sc.w))}; update laws (solved) "
            f"â̇_L = {sp.sstr(sc.a_hat_laws[0])}, â̇_R = {sp.sstr(sc.a_hat_laws[1])} (in the "
            "measured η = (v, ω) and ξ), "
            f"p̂̇_kj = −γ_p·e_dk·Y_kj/k4 for the regressor Y_L = {sp.sstr(sc.regressor[0])}, "
            f"Y_R = {sp.sstr(sc.regressor[1])} of the signals (ξ, ξ̇_d) and their coefficients "
            f"in D_θ⁻¹(N + M̄ξ̇_d), the lumped parameters p_L = {sp.sstr(sc.parameters[0])}, "
            f"p_R = {sp.sstr(sc.parameters[1])} (B̄ = D_θ·B̄(0), "
            f"D_θ = {sp.sstr(sc.input_gain.tolist())}).")
    rates = _rates_and_errors(sc)
    return [
        Claim("skid-V-dot-at-ICR", "", SECTION,
              f"{EXTENSION} skid controller tracking the ICR's point (d = x_0): "
              "V̇ = −k1e1² − (k3/k2)sin²e3 − θ_Le4² − θ_Re5² − κΣθ_kε_k² ≤ 0, nothing dropped",
              decay + composite, sc.V_dot_closed, (CONSTANT_PARAMETERS, ICR_TRACKED), domain=domain,
              note=laws + " V = V0 + Σθ_kã_k²/(2γ) + e_dᵀM̄e_d/(2k4) + Σθ_k|p̃_k|²/(2γ_p) with "
                   "M̄ = SᵀMS; θ_k = 1 − i_k > 0 weighs each row (its unknown input gain). ξ̇_d is "
                   "kept symbolic as in the corrected design. ε_k = ã_kθ_krω_k is each track's "
                   "prediction error at the true η (skid-prediction-error). " + stated),
        Claim("skid-prediction-error", "", SECTION,
              f"{EXTENSION} each track's prediction error ε_k = â_ks_k − rω_k, s_k = v − ωy_k "
              "of the measured η, is ã_k·θ_krω_k at the robot's η = T(θ)ξ",
              truth, sc.prediction_error.xreplace(sc.at_truth), domain=domain,
              note="θ_krω_k = (1 − i_k)rω_k is the track's ground speed by the slip's definition "
                   "(§2.1) and a_k = 1/θ_k, so a_k·s_k = rω_k: the error is measurable (η and ξ "
                   "measured, or η from the estimator) and proportional to ã_k. The â̇_k carry "
                   "−γκs_kε_k, the gradient of ε_k²/2: composite adaptation (Slotine & Li 1989). "
                   + stated),
        Claim("skid-unmatched", "", SECTION,
              f"{EXTENSION} with the tracked point at d ≠ x_0, all that V̇ keeps besides that "
              "decay and the prediction errors' −κΣθ_kε_k² is the skid term (x_0 − d)·e2·ω",
              (x_0 - d) * e2 * sc.omega_robot,
              sp.expand(sc.V_dot_closed - decay - composite), (CONSTANT_PARAMETERS,), domain=domain,
              note="ω = the true yaw rate "
                   f"{sp.sstr(sp.factor(sc.omega_robot))} (under (15)). The point P at d has the "
                   "lateral velocity (d − x_0)ω, so ė2 gains (x_0 − d)ω and V̇0 gains "
                   "(x_0 − d)e2ω. It cannot be matched: an estimate x̂_0 would leave "
                   "(x̂_0 − x_0)e2ω, which no update law cancels unless the inputs can produce "
                   "an e2ω term, and v enters V̇ only through e1, ω only through "
                   "sin e3/k2 + (x_0 − d)e2 (the lateral direction is not actuated). Bound: "
                   "with x_0 ∈ [x_min, x_max] and d their midpoint, |(x_0 − d)e2ω| ≤ "
                   "(x_max − x_min)|e2||ω|/2, so V̇ ≤ −k1e1² − (k3/k2)sin²e3 − θ_Le4² − θ_Re5² "
                   "+ (x_max − x_min)|e2||ω|/2: no sign, e2 is not in the decay; the errors are "
                   "not shown to converge unless x_0 is known (d = x_0). " + stated),
        Claim("skid-e2-equilibria", "", SECTION,
              f"{EXTENSION} with a slip estimate per track the loop rests at e1 = e3 = e_d = 0 "
              "for any e2: ė_c = 0 at the track gains θ_kâ_k = g_k(e2)",
              sp.zeros(3, 1), sc.equilibrium_rates, (CONSTANT_PARAMETERS, ICR_TRACKED),
              domain=domain,
              note=f"g_L(e2) = {sp.sstr(sc.equilibrium_gains[0])}, g_R(e2) = "
                   f"{sp.sstr(sc.equilibrium_gains[1])}, both 1 (the true slips) at e2 = 0 only. "
                   "V̇ ≤ 0 (skid-V-dot-at-ICR) gives e1, e3, e_d → 0; with κ = 0 not e2 → 0: the "
                   "single-slip design has one gain for the two equations, this one two. "
                   "tests/test_skid_closed_loop.py runs the generated loop into such a rest. "
                   "With κ > 0 the prediction errors rule these rests out: skid-composite-rest. "
                   + stated),
        Claim("skid-composite-rest", "", SECTION,
              f"{EXTENSION} with κ > 0 the loop rests only at e2 = 0: the prediction errors "
              "vanish at rest only at the true slips, θ_kâ_k = 1, and g_k(e2) = 1 only at e2 = 0",
              sp.zeros(2, 1), sc.unit_gain_lateral, (CONSTANT_PARAMETERS, ICR_TRACKED),
              domain=domain,
              note="At a rest of skid-e2-equilibria the â̇_k are −γκs_kε_k (their tracking "
                   "terms ∝ e1, sin e3 vanish), so they are at rest only where ε_k = ã_ks_k = 0: "
                   "â_k = 1/θ_k wherever the track moves (s_k ≠ 0). The e2 solved from "
                   "g_k(e2) = 1 (skid-e2-equilibria's gains) is 0 for both tracks, a single root "
                   "while 2ω_r ± bk2v_r ≠ 0. " + stated),
        Claim("skid-projection-weights", "", SECTION,
              f"{EXTENSION} V̇ is affine in every estimate's rate, with ∂V̇/∂â̇_k = θ_kã_k/γ "
              "and ∂V̇/∂p̂̇_kj = θ_kp̃_kj/γ_p", sp.Matrix([e for _, e in rates]),
              sp.Matrix([sc.V_dot.diff(rate) for rate, _ in rates]), domain=domain,
              note="So projecting the rates adds Σ(weight·error)·(Proj − y) to V̇, each term an "
                   "instance of skid-projection with w = θ_k/γ or θ_k/γ_p > 0. " + stated),
        Claim("skid-projection", "", SECTION,
              f"{EXTENSION} projecting an estimate onto an interval that holds the true value "
              "does not increase V̇: w(x̂ − x)(Proj(x̂, y) − y) ≤ 0 for x ∈ [lo, hi], w > 0",
              sp.S.Zero, _w * (x_hat - x_true) * (project(x_hat, y_x, lo, hi) - y_x),
              (CONSTANT_PARAMETERS,), domain=domain, relation="<=", cases=projection_cases(),
              note="With skid-projection-weights, the projected laws keep V̇ ≤ the unprojected "
                   "V̇. Intervals: â_k on [a_min, a_max] (i_k ∈ [0, 1): a_k = 1/θ_k ≥ 1), each "
                   "lumped parameter p_kj on its range over the box θ_k ∈ [1/a_max, 1/a_min], "
                   "x_0 ∈ [x_min, x_max], c_t ∈ [0, c_max] (resistance ≥ 0) at the robot's "
                   "(b, r, m, I). Proj as in "
                   "derive/projection.py (Ioannou & Sun §4.6), continuous time. " + stated),
    ]
