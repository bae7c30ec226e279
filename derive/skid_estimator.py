"""trackslip-gen's extension, not the paper's: an EKF of the two track slips and the ICR offset.

derive/estimator.py's filter knows one slip and no lateral skid: on a skid-steered turn its
θ absorbs two different slips and the sideways motion, and its η is biased. This filter
carries what derive/skid.py's model has in their place:

    s = (X, Y, ψ, θ_L, θ_R, x_0, b_g),  θ_j = 1 − i_j = 1/a_j,

with the body velocity (v, v_y, ω) of the skid kinematics (claim skid-moving-frame) at
i_j = 1 − θ_j. Prediction, gyro and pose updates are derive/estimator.py's maps for this
state (heading at the step's midpoint, Joseph form, P as its 28 upper-triangle entries);
θ_L, θ_R, x_0 and b_g are random walks.

What pose fixes tell (claims skid-ekf-observable-*): the first-order observability matrix
of (θ_L, θ_R, x_0) from (X, Y, ψ) has the determinant r²ω_Lω_Rω/b, so on a turn with both
tracks driven all three are locally observable, whereas on a straight line (ω = 0) x_0 is
not at any order: the lateral skid v_y = −x_0ω vanishes with the turn.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from trackslip_gen.claims import Assumption, Claim

from . import estimator
from .algebra import trig_reduced
from .estimator import Layout, Steps, b_g, theta
from .kinematics import Kinematics
from .observability import lie
from .skid import EXTENSION, Skid, i_L, i_R, x_0
from .symbols import DOMAIN, X, Y, b, omega_L, omega_R, psi, r

SECTION = "skid"
theta_L, theta_R = sp.symbols("theta_L theta_R", real=True)
STATE = sp.Matrix([X, Y, psi, theta_L, theta_R, x_0, b_g])
LAYOUT = Layout(STATE, sp.Matrix(sp.symbols("q_X q_Y q_psi q_theta_L q_theta_R q_x_0 q_b",
                                             nonnegative=True)))
UNKNOWNS = sp.Matrix([theta_L, theta_R, x_0])  # the constants that the pose fixes reveal
SAME_SLIP = Assumption("θ_L = θ_R = θ, x_0 = 0 (derive/estimator.py's filter)",
                       {theta_L: theta, theta_R: theta, x_0: 0}, stated=True)


@dataclass(frozen=True)
class SkidEstimator:
    """The filter's body velocity and what the pose fixes tell (its maps: `maps`)."""

    body: sp.Matrix  # (v, v_y, ω) of the state and the encoder speeds
    observability: sp.Matrix  # ∂(L_f X, L_f Y, L_f ψ)/∂(θ_L, θ_R, x_0)
    determinant: sp.Expr  # its determinant, free of ψ
    straight: sp.Matrix  # ∂f/∂x_0 at ω = 0


def derive(sk: Skid) -> SkidEstimator:
    """The body velocity of derive/skid.py's kinematics at the slip states, and the
    observability of (θ_L, θ_R, x_0) from pose fixes."""
    body = sk.body_velocity.subs({i_L: 1 - theta_L, i_R: 1 - theta_R}).applyfunc(
        lambda x: sp.factor(sp.expand(x)))
    v, v_y, w = body
    # q̇ in the world frame; the constants do not move
    f = sp.Matrix([v * sp.cos(psi) - v_y * sp.sin(psi), v * sp.sin(psi) + v_y * sp.cos(psi), w,
                   0, 0, 0, 0])
    first = sp.Matrix([lie(h, f, STATE) for h in (X, Y, psi)]).jacobian(UNKNOWNS)
    straight = {theta_R: theta_L * omega_L / omega_R}  # ω = 0 with both tracks driven
    return SkidEstimator(body, first, sp.factor(trig_reduced(sp.expand(first.det()))),
                         f.subs(straight).diff(x_0))


def maps(e: SkidEstimator) -> tuple[tuple[Steps, sp.Matrix, sp.Matrix], ...]:
    """Prediction, gyro update and pose update (derive/estimator.py's maps for this state,
    the gyro's variance with the encoder speeds' deviation σ_ξ), each as (steps, s⁺, P⁺
    upper)."""
    return estimator.maps(LAYOUT, e.body, b_g, speed_noise=True)


def claims(e: SkidEstimator, k: Kinematics) -> list[Claim]:
    """The reduction to derive/estimator.py's filter and what the pose fixes tell."""
    stated = "The 'printed' form is trackslip-gen's statement, not the paper's."
    w = r * (theta_R * omega_R - theta_L * omega_L) / b
    eta = estimator.body_velocity(k)
    eta = sp.Matrix([eta[0], 0, eta[1]])
    domain = {**DOMAIN, theta_L: (0.3, 1.5), theta_R: (0.3, 1.5)}
    return [
        Claim("skid-ekf-reduces-to-paper", "", SECTION,
              f"{EXTENSION} with θ_L = θ_R = θ and x_0 = 0 the skid EKF's body velocity "
              "(v, v_y, ω) is (v, 0, ω) of derive/estimator.py's η = T(1 − θ)ξ, and its "
              "predicted pose is that filter's",
              sp.Matrix([*eta, *estimator.predicted(estimator.LAYOUT, eta)[:3]]),
              sp.Matrix([*e.body, *estimator.predicted(LAYOUT, e.body)[:3]]), (SAME_SLIP,),
              domain=domain,
              note="The covariances differ in size (28 against 15 entries); both filters' "
                   "maps are derive/estimator.py's for their state. " + stated),
        Claim("skid-ekf-observable-turning", "", SECTION,
              f"{EXTENSION} from pose fixes the two slips and the ICR offset are locally "
              "observable iff both tracks are driven and the robot turns: the first-order "
              "observability matrix of (θ_L, θ_R, x_0) has the determinant r²ω_Lω_Rω/b, "
              "ω = r(θ_Rω_R − θ_Lω_L)/b",
              r**2 * omega_L * omega_R * w / b, e.determinant, domain=domain,
              note="The Jacobian of (L_f X, L_f Y, L_f ψ) = (v cos ψ − v_y sin ψ, "
                   "v sin ψ + v_y cos ψ, ω) in (θ_L, θ_R, x_0): "
                   f"{sp.sstr(e.observability.tolist())}. " + stated),
        Claim("skid-ekf-gyro-variance", "", SECTION,
              f"{EXTENSION} the skid EKF's gyro update takes the variance "
              "σ_g² + σ_ξ²r²(θ_L² + θ_R²)/b²: its reading ω + b_g of the belt speeds ξ carries "
              "their deviation σ_ξ (each, independent)",
              estimator.SIGMA_GYRO**2 + estimator.SIGMA_XI**2 * r**2 * (theta_L**2 + theta_R**2) / b**2,
              estimator.gyro_variance(e.body, speed_noise=True), domain=domain,
              note="On the MuJoCo plant the belt speeds chatter under the 1 kHz torque while the "
                   "body's yaw rate does not; with σ_g alone the filter takes that chatter for "
                   "information (bench.skid_identification). " + stated),
        Claim("skid-ekf-unobservable-straight", "", SECTION,
              f"{EXTENSION} on a straight line (ω = 0, θ_Rω_R = θ_Lω_L) the ICR offset is "
              "unobservable from pose fixes at every order: there ∂f/∂x_0 = 0 for ẋ = f",
              sp.zeros(len(STATE), 1), e.straight, domain=domain,
              note="f moves only X, Y and ψ, so every Lie derivative L_f^k h differentiates "
                   "in those alone and setting ω = 0 commutes with it: L_f^k h at ω = 0 is "
                   "the Lie derivative along f at ω = 0, which has no x_0. The slips stay "
                   "observable there (the first two columns of the matrix above keep rank 2 "
                   "while ω_Lω_R ≠ 0). " + stated),
    ]
