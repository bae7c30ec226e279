"""A slip-aware extended Kalman filter from encoders, gyro and pose fixes (not in the paper).

State s = (X, Y, ψ, θ, b_g): the pose, θ = 1 − i = 1/a (the factor the slip leaves on the
track speeds, derive/observability.py) and the gyro's bias. The encoder speeds ξ are the
filter's input, held over a step dt.

- Prediction: the kinematics (1)–(2) at the slip i = 1 − θ, η = (v, ω) = T(1 − θ)ξ,
  integrated over dt with the heading at the step's midpoint, X⁺ = X + dt·v·cos(ψ + dt·ω/2),
  Y⁺ likewise, ψ⁺ = ψ + dt·ω; θ and b_g are random walks. P⁺ = F P Fᵀ + dt·diag(q), F the
  Jacobian of that map (SymPy, not by hand).
- Gyro update: h = ω + b_g, variance σ_g².
- Pose update: h = (X, Y, ψ), variances σ²; the heading innovation is wrapped,
  atan2(sin(z_ψ − ψ), cos(z_ψ − ψ)), so a fix across ±π pulls the short way.
- Both updates use the Joseph form P⁺ = (I − KH) P (I − KH)ᵀ + K R Kᵀ, symmetric and
  positive semi-definite in any precision as long as P is; P travels as its 15
  upper-triangle entries (row by row), so it stays symmetric exactly.

Every intermediate (F P, S = H P Hᵀ + R, its inverse by the adjugate, K, …) is a named step,
so that the generated code computes each once. What the slip needs from the sensors to be
observable is derive/observability.py's.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from .backstepping import xi
from .kinematics import Kinematics
from .symbols import X, Y, i, psi

Steps = list[tuple[sp.Symbol, sp.Expr]]
N = 5
theta, b_g = sp.symbols("theta b_g", real=True)
STATE = sp.Matrix([X, Y, psi, theta, b_g])
UPPER = [(r, c) for r in range(N) for c in range(r, N)]  # P's stored entries, row by row
P_FLAT = sp.Matrix(sp.symbols(f"P_0:{len(UPPER)}", real=True))
dt = sp.Symbol("dt", positive=True)
Q = sp.Matrix(sp.symbols("q_X q_Y q_psi q_theta q_b", nonnegative=True))
Z_GYRO, SIGMA_GYRO = sp.symbols("z_gyro sigma_gyro", real=True)
Z_POSE = sp.Matrix(sp.symbols("z_X z_Y z_psi", real=True))
SIGMA_POSE = sp.Matrix(sp.symbols("sigma_X sigma_Y sigma_psi", real=True))


def symmetric(flat: sp.Matrix) -> sp.Matrix:
    """The symmetric matrix of its upper-triangle entries."""
    m = sp.zeros(N, N)
    for (r, c), value in zip(UPPER, flat, strict=True):
        m[r, c] = m[c, r] = value
    return m


def upper(m: sp.Matrix) -> sp.Matrix:
    """The upper-triangle entries of a symmetric matrix, row by row."""
    return sp.Matrix([m[r, c] for r, c in UPPER])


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


def _predict(eta: sp.Matrix) -> tuple[Steps, sp.Matrix, sp.Matrix]:
    v, w = eta
    heading = psi + dt * w / 2
    f = sp.Matrix([X + dt * v * sp.cos(heading), Y + dt * v * sp.sin(heading), psi + dt * w,
                   theta, b_g])
    steps: Steps = []
    F = bind("F", f.jacobian(STATE), steps)
    FP = bind("FP", F * symmetric(P_FLAT), steps)
    P_next = FP * F.T + dt * sp.diag(*Q)
    return steps, f, upper(P_next)


def _update(h: sp.Matrix, innovation: sp.Matrix, R: sp.Matrix) -> tuple[Steps, sp.Matrix, sp.Matrix]:
    """Kalman update for the measurement model h(s) with the given innovation z − h(s)
    (wrapped where it is an angle) and noise covariance R, Joseph form."""
    steps: Steps = []
    P = symmetric(P_FLAT)
    H = bind("H", h.jacobian(STATE), steps)
    PHt = bind("PHt", P * H.T, steps)
    S = bind("S", H * PHt + R, steps)
    if S.shape == (1, 1):
        S_inv = sp.Matrix([[1 / S[0, 0]]])
    else:
        det = bind("det", sp.Matrix([[S.det(method="berkowitz")]]), steps)[0, 0]
        S_inv = S.adjugate() / det
    K = bind("K", PHt * bind("Sinv", S_inv, steps), steps)
    nu = bind("nu", innovation, steps)
    A = bind("A", sp.eye(N) - K * H, steps)
    AP = bind("AP", A * P, steps)
    P_next = AP * A.T + K * R * K.T
    return steps, STATE + K * nu, upper(P_next)


def derive(k: Kinematics) -> Estimator:
    """The filter for the kinematics of §2.1."""
    eta = sp.simplify((k.T * xi).subs(i, 1 - theta))
    gyro = _update(sp.Matrix([eta[1] + b_g]), sp.Matrix([Z_GYRO - eta[1] - b_g]),
                   sp.Matrix([[SIGMA_GYRO**2]]))
    wrapped = sp.atan2(sp.sin(Z_POSE[2] - psi), sp.cos(Z_POSE[2] - psi))
    pose = _update(sp.Matrix([X, Y, psi]), sp.Matrix([Z_POSE[0] - X, Z_POSE[1] - Y, wrapped]),
                   sp.diag(*(s**2 for s in SIGMA_POSE)))
    return Estimator(eta, _predict(eta), gyro, pose)
