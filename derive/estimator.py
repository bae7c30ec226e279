"""A slip-aware extended Kalman filter from encoders, gyro and pose fixes (not in the paper).

State s = (X, Y, ψ, θ, b_g): the pose, θ = 1 − i = 1/a (the factor the slip leaves on the
track speeds, derive/observability.py) and the gyro's bias. The encoder speeds ξ are the
filter's input, held over a step dt.

- Prediction: the kinematics (1)–(2) at the slip i = 1 − θ, η = (v, ω) = T(1 − θ)ξ,
  integrated over dt with the heading at the step's midpoint, X⁺ = X + dt·v·cos(ψ + dt·ω/2),
  Y⁺ likewise, ψ⁺ = ψ + dt·ω; θ and b_g are random walks. P⁺ = F P Fᵀ + dt·diag(q), F the
  Jacobian of that map (SymPy, not by hand).
- Gyro update: h = ω + b_g, variance σ_g².
- Pose update: h = (X, Y, ψ), variances σ², as three scalar updates in turn (ψ, X, Y;
  `_pose`): no 3×3 inverse. The heading innovation is wrapped into [−π, π) by whole
  turns (`wrapped_heading`), so a fix across ±π pulls the short way.
- Every scalar update uses the Joseph form P⁺ = (I − Kh) P (I − Kh)ᵀ + r K Kᵀ, symmetric
  and positive semi-definite in any precision as long as P is; P travels as its 15
  upper-triangle entries (row by row), so it stays symmetric exactly.

Every intermediate (F P, S = max(h P hᵀ + r, r), its inverse, K, …) is a named step,
so that the generated code computes each once. What the slip needs from the sensors to be
observable is derive/observability.py's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import sympy as sp

from trackslip_gen.claims import Claim

from .backstepping import xi
from .kinematics import Kinematics
from .symbols import X, Y, i, psi

Steps = list[tuple[sp.Symbol, sp.Expr]]


def upper_entries(n: int) -> list[tuple[int, int]]:
    """The (row, column) of an n × n symmetric matrix's stored entries, row by row."""
    return [(r, c) for r in range(n) for c in range(r, n)]


@dataclass(frozen=True)
class Layout:
    """A filter's state s (the pose first), the rates q of its random walks (one per
    entry), and its covariance P as the symbols P_k of its upper-triangle entries."""

    state: sp.Matrix
    Q: sp.Matrix

    @property
    def P_flat(self) -> sp.Matrix:
        return sp.Matrix(sp.symbols(f"P_0:{len(upper_entries(self.state.rows))}", real=True))


SECTION = "EKF"
N = 5
theta, b_g = sp.symbols("theta b_g", real=True)
STATE = sp.Matrix([X, Y, psi, theta, b_g])
UPPER = upper_entries(N)  # P's stored entries, row by row
dt = sp.Symbol("dt", positive=True)
Q = sp.Matrix(sp.symbols("q_X q_Y q_psi q_theta q_b", nonnegative=True))
LAYOUT = Layout(STATE, Q)
P_FLAT = LAYOUT.P_flat
Z_GYRO, SIGMA_GYRO = sp.symbols("z_gyro sigma_gyro", real=True)
SIGMA_XI = sp.Symbol("sigma_xi", real=True)  # each encoder speed's deviation (speed_noise)
Z_POSE = sp.Matrix(sp.symbols("z_X z_Y z_psi", real=True))
SIGMA_POSE = sp.Matrix(sp.symbols("sigma_X sigma_Y sigma_psi", real=True))


def symmetric(flat: sp.Matrix) -> sp.Matrix:
    """The symmetric matrix of its upper-triangle entries."""
    n = (math.isqrt(8 * len(flat) + 1) - 1) // 2
    m = sp.zeros(n, n)
    for (r, c), value in zip(upper_entries(n), flat, strict=True):
        m[r, c] = m[c, r] = value
    return m


def upper(m: sp.Matrix) -> sp.Matrix:
    """The upper-triangle entries of a symmetric matrix, row by row."""
    return sp.Matrix([m[r, c] for r, c in upper_entries(m.rows)])


def bind(name: str, m: sp.Matrix, steps: Steps) -> sp.Matrix:
    """``m`` with each entry bound to a new step symbol ``name_rc``: later steps use the
    symbol, so the code computes the entry once."""
    out = sp.zeros(*m.shape)
    for r in range(m.rows):
        for c in range(m.cols):
            if m[r, c].is_Atom:
                out[r, c] = m[r, c]
            else:
                out[r, c] = sp.Symbol(f"{name}_{r}{c}", real=True)
                steps.append((out[r, c], m[r, c]))
    return out


@dataclass(frozen=True)
class Estimator:
    """The filter's maps, each as (steps, outputs) over the symbols of this module."""

    eta: sp.Matrix  # η = T(1 − θ)ξ
    predict: tuple[Steps, sp.Matrix, sp.Matrix]  # steps, s⁺, P⁺ (upper)
    update_gyro: tuple[Steps, sp.Matrix, sp.Matrix]
    update_pose: tuple[Steps, sp.Matrix, sp.Matrix]


def predicted(layout: Layout, body: sp.Matrix) -> sp.Matrix:
    """s⁺ over dt for the body velocity (v, v_y, ω) of the pose (X, Y, ψ) that ``layout``'s
    state starts with, the heading at the step's midpoint; its other entries random walks."""
    v, v_y, w = body
    heading = psi + dt * w / 2
    return sp.Matrix([X + dt * (v * sp.cos(heading) - v_y * sp.sin(heading)),
                      Y + dt * (v * sp.sin(heading) + v_y * sp.cos(heading)), psi + dt * w,
                      *layout.state[3:]])


def _predict(layout: Layout, body: sp.Matrix) -> tuple[Steps, sp.Matrix, sp.Matrix]:
    """s⁺ (`predicted`) and P⁺ = F P Fᵀ + dt·diag(q) over dt."""
    f = predicted(layout, body)
    steps: Steps = []
    F = bind("F", f.jacobian(layout.state), steps)
    FP = bind("FP", F * symmetric(layout.P_flat), steps)
    P_next = FP * F.T + dt * sp.diag(*layout.Q)
    return steps, f, upper(P_next)


def _scalar_update(s: sp.Matrix, P: sp.Matrix, h: sp.Matrix, innovation: sp.Expr, r: sp.Expr,
                   tag: str, steps: Steps) -> tuple[sp.Matrix, sp.Matrix]:
    """One scalar Kalman update of (s, P) for the measurement row h (1 × N), with the
    given innovation z − h s (wrapped where it is an angle) and variance r, in Joseph form
    P⁺ = A P Aᵀ + r K Kᵀ, A = I − K h: symmetric and positive semi-definite whenever P
    is, for any gain K, in any precision. With Aᵀ = I − hᵀ Kᵀ it is computed as
    AP − (AP hᵀ − r K) Kᵀ (claim `estimator-joseph-factored`: the same polynomial in K),
    a product fewer per entry. The new state and P⁺ are expressions over steps (``tag``)."""
    PHt = bind(f"PHt{tag}", P * h.T, steps)
    S = bind(f"S{tag}", sp.Matrix([[innovation_variance((h * PHt)[0, 0], r)]]), steps)
    K = bind(f"K{tag}", PHt * bind(f"Sinv{tag}", sp.Matrix([[1 / S[0, 0]]]), steps), steps)
    nu = bind(f"nu{tag}", sp.Matrix([[innovation]]), steps)
    AP = bind(f"AP{tag}", bind(f"A{tag}", sp.eye(s.rows) - K * h, steps) * P, steps)
    return s + K * nu, joseph_factored(AP, h, K, r, tag, steps)


def innovation_variance(hPht: sp.Expr, r: sp.Expr) -> sp.Expr:
    """S = max(h P hᵀ + r, r): h P hᵀ + r itself whenever that is at least r, as it is for
    every positive semi-definite P (h P hᵀ >= 0; in floating point up to rounding when
    h P hᵀ is a few ulps from 0), so the filter's results are those of the plain form;
    the floor makes S >= r > 0 for any P, which a proof over intervals of P's entries
    (`make prove`) can use, whereas an interval of each entry cannot tell a positive
    semi-definite P from one whose S reaches 0."""
    return sp.Max(hPht + r, r)


def joseph_factored(AP: sp.Matrix, h: sp.Matrix, K: sp.Matrix, r: sp.Expr, tag: str,
                    steps: Steps) -> sp.Matrix:
    """A P Aᵀ + r K Kᵀ from AP = A P, A = I − K h: AP − d Kᵀ with d = AP hᵀ − r K a step."""
    return AP - bind(f"d{tag}", AP * h.T - r * K, steps) * K.T


def claims(n: int = 3) -> list[Claim]:
    """The factored Joseph form the scalar updates compute is the Joseph form: a matrix
    identity (distributivity, Aᵀ = I − hᵀKᵀ) for every dimension, checked symbolically on
    n × n (n = 3 keeps `make derive` within seconds; the filter's N = 5 is the same
    identity with longer sums)."""
    P = sp.Matrix(n, n, lambda a, c: sp.Symbol(f"P_{min(a, c)}{max(a, c)}", real=True))
    h = sp.Matrix(1, n, sp.symbols(f"h_0:{n}", real=True))
    K = sp.Matrix(n, 1, sp.symbols(f"K_0:{n}", real=True))
    r = sp.Symbol("r", positive=True)
    A = sp.eye(n) - K * h
    steps: Steps = []
    factored = inline(steps, joseph_factored(A * P, h, K, r, "", steps))
    return [Claim("estimator-joseph-factored", "", SECTION,
                  "(not in the paper) the EKF's scalar update computes the Joseph form "
                  "(I − Kh) P (I − Kh)ᵀ + r K Kᵀ as AP − (AP hᵀ − r K) Kᵀ, AP = (I − Kh) P, "
                  "for any gain K and row h",
                  A * P * A.T + r * K * K.T, factored,
                  note=f"Checked on {n} × {n} matrices. A polynomial identity in K, h and P, "
                       "so it holds for the gain as rounded too: the covariance stays the sum "
                       "of the positive semi-definite A P Aᵀ and r K Kᵀ. The 'printed' form is "
                       "trackslip-gen's statement, not the paper's.")]


def inline(steps: Steps, exprs: sp.Matrix) -> sp.Matrix:
    """``exprs`` with every step symbol replaced by its expression."""
    for symbol, value in reversed(steps):
        exprs = exprs.xreplace({symbol: value})
    return exprs


def _pose(layout: Layout) -> tuple[Steps, sp.Matrix, sp.Matrix]:
    """The pose-fix update: the heading first (its innovation wrapped at the prior
    heading, as the update of the fix as one vector wraps it: a linear pseudo-measurement
    ψ + ν_ψ), then X and Y, each a scalar update.  With the three noises independent
    (R diagonal) this is that vector update in exact arithmetic (tests/derive/
    test_estimator.py compares the two), without its 3×3 inverse."""
    steps: Steps = []
    s, P = layout.state, symmetric(layout.P_flat)
    order = (2, 0, 1)
    for j in order:
        h = sp.zeros(1, s.rows)
        h[0, j] = 1
        innovation = (wrapped_heading(s[2]) if j == 2 else Z_POSE[j] - s[j])
        s, P_next = _scalar_update(s, P, h, innovation, SIGMA_POSE[j] ** 2, f"{j}", steps)
        if j != order[-1]:  # the next update starts from these, computed once
            s = bind(f"s{j}", s, steps)
            P = symmetric(bind(f"P{j}", upper(P_next), steps))
    return steps, s, upper(P_next)


def wrapped_heading(psi_prior: sp.Expr) -> sp.Expr:
    """z_ψ − ψ wrapped into [−π, π) by whole turns, d − 2π·floor((d + π)/(2π)), so a fix
    across ±π pulls the short way: atan2(sin d, cos d) but for the end point −π, without a
    sine, a cosine or an arc tangent."""
    d = Z_POSE[2] - psi_prior
    return d - 2 * sp.pi * sp.floor((d + sp.pi) / (2 * sp.pi))


def gyro_variance(body: sp.Matrix, speed_noise: bool) -> sp.Expr:
    """The gyro update's variance: σ_g², and with ``speed_noise`` also what the encoder
    speeds' independent deviations σ_ξ carry into the predicted reading through ω(ξ),
    σ_ξ²·|∂ω/∂ξ|² (the belt speeds that h reads chatter about those that move the body)."""
    noise = sum(sp.diff(body[2], x) ** 2 for x in xi) * SIGMA_XI**2 if speed_noise else 0
    return SIGMA_GYRO**2 + noise


def maps(layout: Layout, body: sp.Matrix, bias: sp.Symbol, speed_noise: bool = False
         ) -> tuple[tuple[Steps, sp.Matrix, sp.Matrix], ...]:
    """The prediction, gyro update and pose update of a filter whose state (``layout``)
    starts with the pose and holds the gyro's ``bias``, for the body velocity ``body`` =
    (v, v_y, ω) of its state and the encoder speeds (`gyro_variance` for ``speed_noise``)."""
    steps: Steps = []
    w = body[2]
    h = sp.Matrix([w + bias]).jacobian(layout.state)
    s, P_next = _scalar_update(layout.state, symmetric(layout.P_flat), bind("H", h, steps),
                               Z_GYRO - w - bias, gyro_variance(body, speed_noise), "", steps)
    return _predict(layout, body), (steps, s, upper(P_next)), _pose(layout)


def body_velocity(k: Kinematics) -> sp.Matrix:
    """η = T(1 − θ)ξ of (2) at the slip state θ."""
    return (k.T * xi).subs(i, 1 - theta)


def derive(k: Kinematics) -> Estimator:
    """The filter for the kinematics of §2.1."""
    eta = sp.simplify(body_velocity(k))
    return Estimator(eta, *maps(LAYOUT, sp.Matrix([eta[0], 0, eta[1]]), b_g))
