"""The derived model: the one source of truth that code generation translates.

Every expression here is taken from the section derivations; the only thing this
module adds is the order of evaluation, as a list of named steps, so that the
generated code computes e_c, η_c, ξ_d, … once each, as the paper does.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache

import sympy as sp

from . import closed_loop, estimator, printed, skid, skid_control, skid_estimator
from .adaptation import SLIP_OF_A, eta_c
from .algebra import DerivationError, simplified
from .backstepping import e_c, e_d, eta, eta_r, q, q_r, tracking_error, u, xi, xi_d_dot
from .correction import gamma2, theta_hat, theta_hat_dot
from .paper import Derivation, derive_all
from .symbols import (
    Iz,
    a_hat,
    a_hat_dot,
    b,
    di,
    domega_r,
    dv_r,
    e_dot,
    gamma,
    i,
    i_hat,
    k1,
    k2,
    k3,
    k4,
    m,
    r,
    tau_L,
    tau_R,
)

PARAMETERS = sp.Matrix([b, r, m, Iz])
GAINS = sp.Matrix([k1, k2, k3, k4, gamma])
xi_d = sp.Matrix(sp.symbols("xi_Ld xi_Rd", real=True))
eta_c_dot = sp.Matrix(sp.symbols("v_c_dot omega_c_dot", real=True))


@dataclass(frozen=True)
class SymbolicFunction:
    """A function of named column-vector inputs, computed by ordered assignments.

    ``steps`` binds intermediate symbols in order; outputs may use any of them. ``doc``, one
    paragraph in the paper's notation, is carried into the generated code's comments.
    """

    name: str
    inputs: tuple[tuple[str, sp.Matrix], ...]
    steps: tuple[tuple[sp.Symbol, sp.Expr], ...]
    outputs: tuple[tuple[str, sp.Matrix], ...]
    doc: str

    def expanded_outputs(self) -> list[sp.Matrix]:
        """The outputs as expressions of the inputs alone (steps substituted)."""
        result = []
        for _, out in self.outputs:
            expr = out
            for symbol, value in reversed(self.steps):
                expr = expr.subs(symbol, value)
            result.append(expr)
        return result

    def evaluate_steps(self, *args: Sequence[float] | float) -> dict[sp.Symbol, sp.Float]:
        """Every input and intermediate value, in 30 digits (a slow reference for tests)."""
        if len(args) != len(self.inputs):
            raise ValueError(f"{self.name} takes {len(self.inputs)} inputs, got {len(args)}")
        values: dict[sp.Symbol, sp.Expr] = {}
        for (name, symbols), arg in zip(self.inputs, args, strict=True):
            flat = [arg] if not isinstance(arg, Sequence) else list(arg)
            if len(flat) != len(symbols):
                raise ValueError(f"{self.name}: input {name} needs {len(symbols)} values, "
                                 f"got {len(flat)}")
            values.update({s: sp.Float(x, 30) for s, x in zip(symbols, flat, strict=True)})
        for symbol, expr in self.steps:
            values[symbol] = sp.N(expr.xreplace(values), 30)
        return values

    def evaluate(self, *args: Sequence[float] | float) -> list[list[float]]:
        """The outputs as lists of floats, evaluated by SymPy in 30 digits."""
        values = self.evaluate_steps(*args)
        return [[float(sp.N(x.xreplace(values), 30)) for x in out] for _, out in self.outputs]


@dataclass(frozen=True)
class DerivedModel:
    """Plant, reference and the two controller variants, plus the matrices they use."""

    plant_ode: SymbolicFunction
    plant_ode_slip_rate: SymbolicFunction  # the plant for a time-varying slip i(t)
    plant_ode_skid: SymbolicFunction  # the skid extension's plant (derive/skid.py)
    body_velocity: SymbolicFunction  # η = T(i)ξ: a body-velocity sensor
    wheel_odometry: SymbolicFunction  # η̂ = T(î)ξ at the estimate î = 1 − 1/â
    estimator_predict: SymbolicFunction  # the slip-aware EKF (derive/estimator.py)
    estimator_update_gyro: SymbolicFunction
    estimator_update_pose: SymbolicFunction
    estimator_output: SymbolicFunction
    skid_estimator_predict: SymbolicFunction  # the skid extension's EKF (derive/skid_estimator.py)
    skid_estimator_update_gyro: SymbolicFunction
    skid_estimator_update_pose: SymbolicFunction
    skid_estimator_output: SymbolicFunction
    reference_ode: SymbolicFunction
    tracking_error: SymbolicFunction  # (13) of a pose: the true error when q is estimated
    controller: SymbolicFunction  # update law solved for in §3.2
    controller_paper: SymbolicFunction  # update law (23) as printed
    controller_corrected: SymbolicFunction  # the corrected design (derive/correction.py)
    controller_skid: SymbolicFunction  # the skid extension (derive/skid_control.py)
    closed_loop: SymbolicFunction  # ż of the plant under `controller` (derive/closed_loop.py)
    closed_loop_paper: SymbolicFunction  # … under `controller_paper`
    closed_loop_corrected: SymbolicFunction  # … under `controller_corrected`, projected
    S: sp.Matrix
    M_bar: sp.Matrix
    B_bar: sp.Matrix


def _plant(p: Derivation) -> SymbolicFunction:
    x = sp.Matrix([*q, *xi])
    xdot = sp.Matrix([p.kinematics.S * xi, p.dynamics.xi_dot_constant_slip])
    return SymbolicFunction(
        "trackslip_plant_ode",
        (("x", x), ("tau", sp.Matrix([tau_L, tau_R])), ("i", sp.Matrix([i])), ("p", PARAMETERS)),
        (), (("xdot", xdot),),
        "(7)–(8): the plant ẋ = (S(q, i)ξ, M̄(i)⁻¹ B̄(i) τ) with the derived B, for the state "
        "x = (X, Y, ψ, ω_L, ω_R), the track torques τ = (τ_L, τ_R), the longitudinal slip i "
        "and p = (b, r, m, I); it holds while the slip is constant (claim 8).")


def _plant_slip_rate(p: Derivation) -> SymbolicFunction:
    x = sp.Matrix([*q, *xi])
    xdot = sp.Matrix([p.kinematics.S * xi, p.dynamics.xi_dot_slip_rate])
    return SymbolicFunction(
        "trackslip_plant_ode_slip_rate",
        (("x", x), ("tau", sp.Matrix([tau_L, tau_R])), ("i", sp.Matrix([i])),
         ("di", sp.Matrix([di])), ("p", PARAMETERS)),
        (), (("xdot", xdot),),
        "The plant for a slip changing at the rate di = di/dt: (7) and the reduced Lagrange "
        "equations with the Ṡ term the derivation finds, M̄ ξ̇ = B̄ τ + (di/dt)/(1 − i)·M̄ ξ; "
        "x, τ, i and p as for trackslip_plant_ode.")


def _plant_skid(p: Derivation) -> SymbolicFunction:
    sk = p.skid
    x = sp.Matrix([*q, *xi])
    return SymbolicFunction(
        "trackslip_plant_ode_skid",
        (("x", x), ("tau", sp.Matrix([tau_L, tau_R])), ("slips", sp.Matrix([skid.i_L, skid.i_R])),
         ("skid", sp.Matrix([skid.x_0, skid.c_t])), ("p", PARAMETERS)),
        (), (("xdot", sp.Matrix([sk.S * xi, sk.xi_dot])),),
        "trackslip-gen's skid-steering plant (derive/skid.py, not in the paper): ẋ = (S(q)ξ, ξ̇) "
        "for x = (X, Y, ψ, ω_L, ω_R) with a slip ratio per track, slips = (i_L, i_R), the lateral "
        "skid of the ICR's longitudinal offset and the turning resistance, skid = (x_0, c_t), "
        "torques τ and p = (b, r, m, I); with i_L = i_R = i and x_0 = c_t = 0 it is "
        "trackslip_plant_ode (claims skid-reduces-to-paper-*).")


def _body_velocity(p: Derivation) -> SymbolicFunction:
    return SymbolicFunction(
        "trackslip_body_velocity", (("xi", xi), ("i", sp.Matrix([i])), ("p", PARAMETERS)), (),
        (("eta", p.kinematics.T * xi),),
        "(2): the body velocity η = (v, ω) = T(i)ξ of the wheel speeds ξ = (ω_L, ω_R) at the "
        "true slip i (what a body-velocity sensor measures); p = (b, r, m, I).")


def _wheel_odometry(p: Derivation) -> SymbolicFunction:
    eta_hat = (p.kinematics.T * xi).subs(i, SLIP_OF_A[i_hat])
    return SymbolicFunction(
        "trackslip_wheel_odometry",
        (("xi", xi), ("a_hat", sp.Matrix([a_hat])), ("p", PARAMETERS)), (),
        (("eta", simplified(eta_hat)),),
        "The wheel odometry η̂ = T(î)ξ of (2) at the estimated slip î = 1 − 1/â: the body "
        "velocity that wheel encoders alone tell; p = (b, r, m, I).")


def _filter(key: str, layout: estimator.Layout, maps: tuple, motion: str, walks: str,
            rate: str, notation: str, output: SymbolicFunction, speed_noise: str = ""
            ) -> dict[str, SymbolicFunction]:
    """A filter's prediction, gyro and pose updates (derive/estimator.py's maps for the state
    of ``layout``) as the kernels trackslip_KEY_*, and its ``output``. When the maps' gyro
    update reads the encoder speeds' deviation sigma_xi (`estimator.gyro_variance`) its
    kernel takes it as an input, and ``speed_noise`` is the text of that variance."""
    predict, gyro, pose = maps
    reads_sigma_xi = any(estimator.SIGMA_XI in expr.free_symbols for _, expr in gyro[0])
    if reads_sigma_xi != bool(speed_noise):
        raise ValueError(f"trackslip_{key}_update_gyro: the text of its variance must be given "
                         "exactly when the update reads sigma_xi")
    noise = (("sigma_xi", sp.Matrix([estimator.SIGMA_XI])),) if reads_sigma_xi else ()
    variance = f", its variance {speed_noise}" if speed_noise else ""
    s, P = ("s", layout.state), ("P", layout.P_flat)
    return {
        f"{key}_predict": SymbolicFunction(
            f"trackslip_{key}_predict",
            (s, P, ("xi", xi), ("dt", sp.Matrix([estimator.dt])), ("q", layout.Q),
             ("p", PARAMETERS)), tuple(predict[0]),
            (("s_next", predict[1]), ("P_next", predict[2])),
            f"EKF prediction over dt from the encoder speeds ξ: {motion} with the heading at "
            f"the step's midpoint, {walks} random walks, P⁺ = F P Fᵀ + dt·diag(q), F its "
            f"Jacobian; {notation}."),
        f"{key}_update_gyro": SymbolicFunction(
            f"trackslip_{key}_update_gyro",
            (s, P, ("xi", xi), ("z_gyro", sp.Matrix([estimator.Z_GYRO])),
             ("sigma_gyro", sp.Matrix([estimator.SIGMA_GYRO])), *noise, ("p", PARAMETERS)),
            tuple(gyro[0]), (("s_next", gyro[1]), ("P_next", gyro[2])),
            "EKF update with a gyro reading z_gyro = ω + b_g + noise of deviation sigma_gyro, "
            f"ω = {rate}{variance}; Joseph form; {notation}."),
        f"{key}_update_pose": SymbolicFunction(
            f"trackslip_{key}_update_pose",
            (s, P, ("z_pose", estimator.Z_POSE), ("sigma_pose", estimator.SIGMA_POSE)),
            tuple(pose[0]), (("s_next", pose[1]), ("P_next", pose[2])),
            "EKF update with a pose fix z_pose = (X, Y, ψ) + noise of deviations sigma_pose, "
            "as three scalar updates (ψ, X, Y), the heading innovation wrapped into [−π, π) "
            "by whole turns; Joseph form; "
            f"{notation}."),
        f"{key}_output": output,
    }


def _estimator(p: Derivation) -> dict[str, SymbolicFunction]:
    """The EKF of derive/estimator.py: prediction, gyro and pose updates, its outputs."""
    ek = estimator.derive(p.kinematics)
    notation = ("s = (X, Y, ψ, θ, b_g) with θ = 1 − i = 1/a and b_g the gyro bias, P its "
                "covariance as the 15 upper-triangle entries row by row, p = (b, r, m, I)")
    output = SymbolicFunction(
        "trackslip_estimator_output", (("s", estimator.STATE), ("xi", xi), ("p", PARAMETERS)), (),
        (("q", sp.Matrix(estimator.STATE[:3])), ("eta", ek.eta),
         ("a_hat", sp.Matrix([1 / estimator.theta]))),
        "What the controller takes from the EKF state: the pose q, the body velocity "
        f"η = T(1 − θ)ξ of (2) and â = 1/θ; {notation}.")
    return _filter("estimator", estimator.LAYOUT, (ek.predict, ek.update_gyro, ek.update_pose),
                   "the kinematics (1)-(2) at the slip 1 − θ", "θ and b_g", "θ r(ω_R − ω_L)/b",
                   notation, output)


def _skid_estimator(p: Derivation) -> dict[str, SymbolicFunction]:
    """The skid extension's EKF (derive/skid_estimator.py): two slips and the ICR offset."""
    e = p.skid_estimator
    state = skid_estimator.STATE
    notation = ("s = (X, Y, ψ, θ_L, θ_R, x_0, b_g) with θ_j = 1 − i_j = 1/a_j the track "
                "slips' factors, x_0 the ICR's longitudinal offset and b_g the gyro bias, P "
                "its covariance as the 28 upper-triangle entries row by row, p = (b, r, m, I)")
    output = SymbolicFunction(
        "trackslip_skid_estimator_output", (("s", state), ("xi", xi), ("p", PARAMETERS)), (),
        (("q", sp.Matrix(state[:3])), ("eta", sp.Matrix([e.body[0], e.body[2]])),
         ("a_hat_lr", sp.Matrix([1 / skid_estimator.theta_L, 1 / skid_estimator.theta_R]))),
        "What the skid law takes from the skid EKF's state: the pose q, the body velocity "
        "η = (v, ω) of derive/skid.py's kinematics at the slips 1 − θ_L, 1 − θ_R, and "
        f"(â_L, â_R) = (1/θ_L, 1/θ_R); {notation}.")
    return _filter("skid_estimator", skid_estimator.LAYOUT, skid_estimator.maps(e),
                   "derive/skid.py's kinematics (v, v_y = −x_0ω, ω) at the slips 1 − θ_L, "
                   "1 − θ_R", "θ_L, θ_R, x_0 and b_g", "r(θ_Rω_R − θ_Lω_L)/b", notation, output,
                   speed_noise="sigma_gyro² + sigma_xi²·r²(θ_L² + θ_R²)/b² with the encoder "
                               "speeds' deviation sigma_xi (claim skid-ekf-gyro-variance)")


def _reference(p: Derivation) -> SymbolicFunction:
    qr_dot = p.kinematics.S_a.subs(q[2], q_r[2]) * eta_r
    return SymbolicFunction(
        "trackslip_reference_ode", (("qr", q_r), ("eta_r", eta_r)), (), (("qr_dot", qr_dot),),
        "(12): the reference robot q̇_r = S_a(q_r)η_r, q_r = (X_r, Y_r, ψ_r), driven by the "
        "reference velocity η_r = (v_r, ω_r).")


def _tracking_error(p: Derivation) -> SymbolicFunction:
    return SymbolicFunction(
        "trackslip_tracking_error", (("q", q), ("qr", q_r)), (),
        (("e", tracking_error(q, q_r)),),
        "(13): the pose error e = (e1, e2, e3) = Rᵀ(ψ)(q_r − q) in the robot frame, of the pose "
        "q against the reference q_r (the true error of a loop that feeds the controller an "
        "estimated pose).")


def _velocity_law() -> tuple[sp.Matrix, sp.Matrix]:
    """(15), adopted as printed, and its rate by the chain rule with ė_c kept symbolic."""
    law = printed.EQ15_ETA_C
    return law, law.jacobian(sp.Matrix([*e_c, *eta_r])) * sp.Matrix([*e_dot[:3], dv_r, domega_r])


def _desired_velocity_steps(p: Derivation, update_law: sp.Expr) -> list[tuple[sp.Symbol, sp.Expr]]:
    """(13), (15), the update law, ξ_d with â, (17), and ξ̇_d by the chain rule with ė from
    (14) at the measured body velocity η: the steps both designs share."""
    s, ad = p.backstepping, p.adaptation
    eta_c_law, eta_c_rate = _velocity_law()
    xi_d_law = ad.T_inv_hat * eta_c
    xi_d_rate = xi_d_law.jacobian(sp.Matrix([*eta_c, a_hat])) * sp.Matrix([*eta_c_dot, a_hat_dot])
    return [
        *zip(e_c, tracking_error(q, q_r), strict=True),
        *zip(eta_c, eta_c_law, strict=True),
        (a_hat_dot, update_law),
        *zip(xi_d, xi_d_law, strict=True),
        *zip(e_d, xi - xi_d, strict=True),
        *zip(e_dot[:3], s.e_c_dot, strict=True),
        *zip(eta_c_dot, eta_c_rate, strict=True),
        *zip(xi_d_dot, xi_d_rate, strict=True),
    ]


MEASUREMENTS = (("q", q), ("xi", xi), ("eta", eta), ("qr", q_r), ("eta_r", eta_r),
                ("deta_r", sp.Matrix([dv_r, domega_r])), ("a_hat", sp.Matrix([a_hat])))


def _controller(p: Derivation, name: str, update_law: sp.Expr, law: str) -> SymbolicFunction:
    """The paper's design with ``update_law`` (described by ``law``)."""
    s = p.backstepping
    steps = [*_desired_velocity_steps(p, update_law),
             *zip(u, s.u_law.subs(dict(zip(e_d, xi - xi_d, strict=True))), strict=True)]
    torque = s.torque.subs(i_hat, SLIP_OF_A[i_hat])
    inputs = (*MEASUREMENTS, ("gains", GAINS), ("p", PARAMETERS))
    outputs = (("tau", sp.factor(torque)), ("a_hat_dot", sp.Matrix([a_hat_dot])),
               ("e", sp.Matrix([*e_c, *e_d])))
    return SymbolicFunction(
        name, inputs, tuple(steps), outputs,
        f"The paper's design with {law}: from the pose q, the wheel speeds ξ, the measured "
        "body velocity η, the reference (q_r, η_r, η̇_r) and the estimate â it computes e_c "
        "(13), η_c (15), â̇, ξ_d = T(î)⁻¹η_c at the estimated slip î = 1 − 1/â, e_d (17), ξ̇_d "
        "by the chain rule with ė from (14) at η, u (18) and the torque τ (9) with M̄, B̄ at î; "
        "it returns τ, â̇ and e = (e_c, e_d). gains = (k1, k2, k3, k4, γ), p = (b, r, m, I).")


def _controller_corrected(p: Derivation) -> SymbolicFunction:
    cor = p.correction
    nu = sp.Matrix(sp.symbols("nu_L nu_R", real=True))
    steps = [*_desired_velocity_steps(p, cor.a_hat_law),
             *zip(nu, cor.nu.subs(dict(zip(e_d, xi - xi_d, strict=True))), strict=True),
             (theta_hat_dot, cor.theta_hat_law.subs(dict(zip(e_d, xi - xi_d, strict=True))))]
    inputs = (*MEASUREMENTS, ("theta_hat", sp.Matrix([theta_hat])),
              ("gains", sp.Matrix([*GAINS, gamma2])), ("p", PARAMETERS))
    outputs = (("tau", cor.torque_gain * theta_hat * nu), ("a_hat_dot", sp.Matrix([a_hat_dot])),
               ("theta_hat_dot", sp.Matrix([theta_hat_dot])), ("e", sp.Matrix([*e_c, *e_d])))
    return SymbolicFunction(
        "trackslip_controller_corrected", inputs, tuple(steps), outputs,
        "The corrected design of derive/correction.py (not in the paper): the steps it "
        "shares with trackslip_controller (e_c, η_c, ξ_d, e_d, ξ̇_d) with â̇ the corrected "
        "(23), the cross term ν = ξ̇_d − k4 e_d + k4 T(0)ᵀ(e1, sin e3/k2), the update law "
        "θ̂̇ = −γ2 e_dᵀν/k4 of θ̂, the estimate of 1/a = 1 − i, and the torque at zero slip "
        "τ = B̄(0)⁻¹ M̄(0) θ̂ ν; it returns τ, â̇, θ̂̇ and e = (e_c, e_d). "
        "gains = (k1, k2, k3, k4, γ, γ2), p = (b, r, m, I).")


def _in_steps(sc: skid_control.SkidControl) -> list[sp.Expr]:
    """The â̇_k in the steps s_k, ε_k (computed once): the laws with their track speeds and
    prediction errors replaced, checked to keep no other trace of η."""
    laws = []
    for law, s, e, s_k, e_k in zip(sc.a_hat_laws, sc.track_speed, sc.prediction_error,
                                   skid_control.speed, skid_control.epsilon, strict=True):
        law = law.xreplace({e: e_k}).xreplace({s: s_k})
        if law.has(*eta):
            raise DerivationError(f"skid controller: {law} keeps η outside s_k and ε_k")
        laws.append(law)
    return laws


def _parameter_rates(sc: skid_control.SkidControl) -> list[tuple[sp.Symbol, sp.Expr]]:
    """p̂̇_kj = g_pk·Y_kj: the solved laws, each row's common factor g_pk computed once
    (checked to be one factor for the whole row)."""
    steps = []
    for gain, laws, regressor, rates in zip(skid_control.rate_gain, sc.p_hat_laws, sc.regressor,
                                             sc.p_hat_dot, strict=True):
        factors = {sp.factor(law / y) for law, y in zip(laws, regressor, strict=True)}
        if len(factors) != 1:
            raise DerivationError(f"skid controller: the p̂ laws of a row have the factors {factors}")
        steps.append((gain, factors.pop()))
        steps += [(rate, gain * y) for rate, y in zip(rates, regressor, strict=True)]
    return steps


def _controller_skid(p: Derivation) -> SymbolicFunction:
    """The skid controller of derive/skid_control.py, with ξ̇_d by the chain rule as in
    `_desired_velocity_steps`, ė_c being that of the tracked point at x_0 = d."""
    sc = p.skid_control
    a_hat2, a_hat2_dot = skid_control.a_hat, skid_control.a_hat_dot
    p_hat, p_hat_dot = (sp.Matrix([*itertools.chain(*x)]) for x in (sc.p_hat, sc.p_hat_dot))
    eta_c_law, eta_c_rate = _velocity_law()
    xi_d_rate = sc.xi_d.jacobian(sp.Matrix([*eta_c, *a_hat2])) * sp.Matrix([*eta_c_dot, *a_hat2_dot])
    steps = [
        *zip(e_c, tracking_error(sc.point, q_r), strict=True),
        *zip(eta_c, eta_c_law, strict=True),
        *zip(skid_control.speed, sc.track_speed, strict=True),
        *zip(skid_control.epsilon, sc.prediction_error.xreplace(
            dict(zip(sc.track_speed, skid_control.speed, strict=True))), strict=True),
        *zip(a_hat2_dot, _in_steps(sc), strict=True),
        *zip(xi_d, sc.xi_d, strict=True),
        *zip(e_d, xi - xi_d, strict=True),
        *zip(e_dot[:3], sc.e_c_dot.xreplace({skid_control.delta: 0}), strict=True),
        *zip(eta_c_dot, eta_c_rate, strict=True),
        *zip(xi_d_dot, xi_d_rate, strict=True),
        *_parameter_rates(sc),
    ]
    measured = [(name, x) for name, x in MEASUREMENTS if name != "a_hat"]  # â: one per track
    inputs = (*measured, ("a_hat_lr", a_hat2), ("p_hat", p_hat),
              ("gains", sp.Matrix([*GAINS, skid_control.gamma_p, skid_control.kappa])),
              ("p", sp.Matrix([*PARAMETERS, skid_control.d])))
    outputs = (("tau", sc.torque), ("a_hat_lr_dot", a_hat2_dot), ("p_hat_dot", p_hat_dot),
               ("e", sp.Matrix([*e_c, *e_d])))
    return SymbolicFunction(
        "trackslip_controller_skid", inputs, tuple(steps), outputs,
        "trackslip-gen's skid controller (derive/skid_control.py, not in the paper): the pose "
        "error e_c (13) of the body point P at the offset d, η_c (15), â̇_L, â̇_R (composite: "
        "the tracking errors and each track's prediction error ε_k = â_ks_k − rω_k at the "
        "measured η weighted by κ), the wheel "
        "command ξ_d = T(î)⁻¹η_c at a slip estimate per track, e_d (17), ξ̇_d by the chain rule "
        "with ė_c of P at the measured body velocity η (exact when d is the ICR's offset x_0), "
        "and the torque at zero slip τ = B̄(0)⁻¹w, w = −k4 e_d + k4 T(0)ᵀc + Y p̂ with the "
        "regressor Y of the signals (ξ, ξ̇_d) and the 12 lumped parameters' estimates p̂, "
        "p̂̇ = −γ_p e_d Y/k4 row by row; it returns τ, (â̇_L, â̇_R), p̂̇ and e = (e_c, e_d). "
        "a_hat_lr = (â_L, â_R), gains = (k1, k2, k3, k4, γ, γ_p, κ), p = (b, r, m, I, d).")


def _closed_loop(name: str, controller: SymbolicFunction, plant: SymbolicFunction,
                 reference: SymbolicFunction, body_velocity: SymbolicFunction,
                 wheel_odometry: SymbolicFunction, projected: bool) -> SymbolicFunction:
    """The closed loop of derive/closed_loop.py around ``controller``."""
    adapt = ("â and θ̂ adapt at Proj(x̂, y) onto bounds = (a_min, a_max, θ_min, θ_max) "
             "(claim 3.2-corrected-projection)" if projected else "θ̂ does not adapt")
    return SymbolicFunction(
        name, *closed_loop.compose(
            name, controller, plant, reference, body_velocity, wheel_odometry, projected),
        f"The closed loop around {controller.name} (derive/closed_loop.py): ż for "
        "z = (X, Y, ψ, ω_L, ω_R, X_r, Y_r, ψ_r, â, θ̂) from the plant with its slip-rate term "
        "under the controller's τ, saturated to ±tau_max when tau_max > 0, the reference (12) "
        "and the update laws, with η measured as T(i)ξ (2), or by the wheel odometry T(î)ξ "
        "when odometry ≠ 0, plus noise; the plant and the sensor take the true robot p_plant, "
        "the controller and the odometry the believed p; the other inputs (η_r, η̇_r, gains, "
        f"…) go to the parts; {adapt}. It returns ż, e and τ (saturated).")


@cache
def derived_model() -> DerivedModel:
    """The model the code generator translates (see the module docstring)."""
    p = derive_all()
    paper_law = printed.eq23_update(*eta_c)
    parts = {
        "plant_ode": _plant(p),
        "plant_ode_slip_rate": _plant_slip_rate(p),
        "plant_ode_skid": _plant_skid(p),
        "body_velocity": _body_velocity(p),
        "wheel_odometry": _wheel_odometry(p),
        "reference_ode": _reference(p),
        "tracking_error": _tracking_error(p),
        "controller": _controller(p, "trackslip_controller", p.adaptation.update_law,
                                  "the update law that §3.2's derivation solves for"),
        "controller_paper": _controller(p, "trackslip_controller_paper", paper_law,
                                        "the update law (23) exactly as printed"),
        "controller_corrected": _controller_corrected(p),
        "controller_skid": _controller_skid(p),
        **_estimator(p),
        **_skid_estimator(p),
    }
    return assemble(parts, p.kinematics.S, p.dynamics.M_bar, p.dynamics.B_bar)


def assemble(parts: dict[str, SymbolicFunction], S: sp.Matrix, M_bar: sp.Matrix,
             B_bar: sp.Matrix) -> DerivedModel:
    """The model of these parts (`DerivedModel`'s fields up to the closed loops) with the
    closed loop of each controller composed around them (derive/closed_loop.py); also how
    a test builds a model with a changed part."""
    around = (parts["plant_ode_slip_rate"], parts["reference_ode"], parts["body_velocity"],
              parts["wheel_odometry"])
    return DerivedModel(
        **parts,
        closed_loop=_closed_loop("trackslip_closed_loop", parts["controller"], *around, False),
        closed_loop_paper=_closed_loop("trackslip_closed_loop_paper", parts["controller_paper"],
                                       *around, False),
        closed_loop_corrected=_closed_loop("trackslip_closed_loop_corrected",
                                           parts["controller_corrected"], *around, True),
        S=S, M_bar=M_bar, B_bar=B_bar)

