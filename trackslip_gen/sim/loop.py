"""The closed loop z = (X, Y, ψ, ω_L, ω_R, X_r, Y_r, ψ_r, â, θ̂) and its right-hand side.

`rhs` is the one Python definition of ż, written against a small kernel interface
(`Kernels`): the generated Python module (evaluated per stage), or the CasADi Functions
applied to symbols, which gives one closed-loop CasADi Function (the casadi backend) and
the ODE of the CVODES reference.
The C driver (templates/sim/driver.c.j2) is its one C counterpart.

Projection (controller.law = corrected). Each estimate x of the corrected design, â in
[a_min, a_max] and θ̂ in [1/a_max, 1/a_min], adapts at Proj(y) instead of its update law y:

    Proj(y) = 0   when x <= lower bound and y < 0, or x >= upper bound and y > 0,
    Proj(y) = y   otherwise

(the discontinuous projection of Ioannou & Sun, Robust Adaptive Control, §4.6; with the
true a inside the bounds it only removes terms of the helpful sign from V̇). The exact
solution never leaves the box; an explicit step that reaches a bound inside the step can
overshoot it by that step's increment, so the integrators (RK4 on every backend, DOPRI5 on
accepted steps) clamp the estimates onto their bounds after each step (`Loop.clamp`).
CVODES integrates the projected right-hand side as it is (no clamp: it overshoots by at
most its tolerance).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from types import ModuleType
from typing import Any, Protocol

import numpy as np

from trackslip_gen import committed
from trackslip_gen.sim.config import Scenario

NZ = 10  # X, Y, ψ, ω_L, ω_R, X_r, Y_r, ψ_r, â, θ̂ (θ̂ adapts in the corrected design only)
STATE = ("X", "Y", "psi", "omega_L", "omega_R", "X_r", "Y_r", "psi_r", "a_hat", "theta_hat")
LAWS = ("derived", "paper", "corrected")  # controller.law, by its code in Loop.law
ROW = ("t", *STATE, "i", "e1", "e2", "e3", "e4", "e5", "tau_L", "tau_R")  # a recorded sample


@dataclass(frozen=True)
class Loop:
    """The closed loop's constant inputs: p = (b, r, m, I), gains = (k1, k2, k3, k4, γ, γ2),
    η_r, η̇_r = 0 (constant references), the bounds (a_min, a_max, 1/a_max, 1/a_min) of
    â and θ̂, the design (an index of `LAWS`) and the measurement."""

    p: np.ndarray
    gains: np.ndarray
    eta_r: np.ndarray
    deta_r: np.ndarray
    bounds: np.ndarray
    law: int
    odometry: bool

    @classmethod
    def of(cls, s: Scenario) -> Loop:
        """The loop of a scenario."""
        r = s.robot
        c = s.controller
        return cls(np.array([r.b, r.r, r.m, r.I]), np.array([*c.k, c.gamma, c.gamma2]),
                   np.array([s.reference.v_r, s.reference.omega_r]), np.zeros(2),
                   np.array([c.a_min, c.a_max, 1 / c.a_max, 1 / c.a_min]),
                   LAWS.index(c.law), s.measurement.velocity == "wheel-odometry")

    @property
    def projected(self) -> bool:
        """Whether the estimates are projected onto their bounds (the corrected design)."""
        return LAWS[self.law] == "corrected"

    def constants(self) -> np.ndarray:
        """(p, gains, η_r, η̇_r, bounds) as one array, the C driver's layout."""
        return np.concatenate([self.p, self.gains, self.eta_r, self.deta_r, self.bounds])

    def clamp(self, z: np.ndarray) -> None:
        """Clamp â and θ̂ of z in place onto their bounds (after an integration step; the
        C driver's sim_clamp)."""
        if self.projected:
            for n, lo, hi in ((8, self.bounds[0], self.bounds[1]), (9, self.bounds[2], self.bounds[3])):
                z[n] = lo if z[n] < lo else (hi if z[n] > hi else z[n])


def initial_state(s: Scenario) -> np.ndarray:
    """z(0) = (q(0), ξ(0), q_r(0), â(0), θ̂(0))."""
    i = s.initial
    return np.array([*i.q, *i.xi, *i.q_r, i.a_hat, i.theta_hat], dtype=float)


class Kernels(Protocol):
    """The public functions (trackslip_gen.functions) plus the vector algebra ``rhs`` needs."""

    def plant_ode_slip_rate(self, x: Any, tau: Any, i: Any, di: Any, p: Any) -> Any: ...
    def controller(self, *args: Any) -> tuple[Any, Any, Any]: ...
    def controller_paper(self, *args: Any) -> tuple[Any, Any, Any]: ...
    def controller_corrected(self, *args: Any) -> tuple[Any, Any, Any, Any]: ...
    def reference_ode(self, qr: Any, eta_r: Any) -> Any: ...
    def body_velocity(self, xi: Any, i: Any, p: Any) -> Any: ...
    def wheel_odometry(self, xi: Any, a_hat: Any, p: Any) -> Any: ...
    def concat(self, *parts: Any) -> Any: ...
    def project(self, x: Any, y: Any, lo: Any, hi: Any) -> Any: ...


def rhs(k: Kernels, loop: Loop, slip: Any, slip_rate: Any, noise: np.ndarray | None,
        z: Any) -> tuple[Any, Any, Any]:
    """(ż, e, τ) at slip i changing at di/dt: η = T(·)ξ (2) (+ noise), the controller (the
    paper's design (9), (13)–(18) with either update law, or the corrected design with its
    θ̂), the plant (7) and the reduced Lagrange equations with their Ṡ term under τ, and
    the reference (12). θ̂ stays constant under the paper's design; under the corrected
    design both rates are projected (the module docstring)."""
    q, xi, qr, a_hat, theta_hat = z[0:3], z[3:5], z[5:8], z[8], z[9]
    eta = k.wheel_odometry(xi, a_hat, loop.p) if loop.odometry else k.body_velocity(xi, slip, loop.p)
    if noise is not None:
        eta = eta + noise
    measured = (q, xi, eta, qr, loop.eta_r, loop.deta_r, a_hat)
    if LAWS[loop.law] == "corrected":
        tau, a_hat_dot, theta_hat_dot, e = k.controller_corrected(
            *measured, theta_hat, loop.gains, loop.p)
        a_min, a_max, theta_min, theta_max = loop.bounds
        a_hat_dot = k.project(a_hat, a_hat_dot, a_min, a_max)
        theta_hat_dot = k.project(theta_hat, theta_hat_dot, theta_min, theta_max)
    else:
        controller = k.controller_paper if LAWS[loop.law] == "paper" else k.controller
        tau, a_hat_dot, e = controller(*measured, loop.gains[:5], loop.p)
        theta_hat_dot = 0.0
    xdot = k.plant_ode_slip_rate(z[0:5], tau, slip, slip_rate, loop.p)
    return k.concat(xdot, k.reference_ode(qr, loop.eta_r), a_hat_dot, theta_hat_dot), e, tau


class PythonKernels:
    """The generated module generated/python/trackslip_model.py."""

    def __init__(self, module: ModuleType) -> None:
        self.plant_ode_slip_rate = module.plant_ode_slip_rate
        self.controller = module.controller
        self.controller_paper = module.controller_paper
        self.controller_corrected = module.controller_corrected
        self.reference_ode = module.reference_ode
        self.body_velocity = module.body_velocity
        self.wheel_odometry = module.wheel_odometry

    @staticmethod
    def concat(xdot: np.ndarray, qr_dot: np.ndarray, a_hat_dot: float,
               theta_hat_dot: float) -> np.ndarray:
        return np.concatenate((xdot, qr_dot, (a_hat_dot, theta_hat_dot)))

    @staticmethod
    def project(x: float, y: float, lo: float, hi: float) -> float:
        """Proj(y) for the estimate x in [lo, hi]: 0 when y points out of a bound x is at."""
        return 0.0 if (x <= lo and y < 0) or (x >= hi and y > 0) else y


class CasadiKernels:
    """The CasADi Functions, applied to CasADi symbols (``rhs`` then builds one expression)."""

    def __init__(self) -> None:
        import casadi as ca

        from trackslip_gen.functions import PYTHON_NAMES, model_functions

        for name, function in model_functions().items():
            setattr(self, PYTHON_NAMES[name], function)
        self.concat = ca.vertcat

    @staticmethod
    def project(x: Any, y: Any, lo: float, hi: float) -> Any:
        """`PythonKernels.project` as an SX expression."""
        import casadi as ca

        outward = ca.logic_or(ca.logic_and(x <= lo, y < 0), ca.logic_and(x >= hi, y > 0))
        return ca.if_else(outward, 0, y)


ClosedLoop = Callable[[float, float, np.ndarray | None, np.ndarray],
                      tuple[np.ndarray, np.ndarray, np.ndarray]]


def python_closed_loop(loop: Loop) -> ClosedLoop:
    """(i, di/dt, noise, z) → (ż, e, τ) through the generated Python module."""
    return partial(rhs, PythonKernels(committed.python_module()), loop)


def casadi_closed_loop(loop: Loop, noisy: bool) -> ClosedLoop:
    """(i, di/dt, noise, z) → (ż, e, τ) as one CasADi Function built by ``rhs`` from the
    public Functions, called once per evaluation."""
    import casadi as ca

    slip, rate, z = ca.SX.sym("i"), ca.SX.sym("di"), ca.SX.sym("z", NZ)
    noise = [ca.SX.sym("noise", 2)] if noisy else []
    function = ca.Function("closed_loop", [slip, rate, z, *noise],
                           list(rhs(CasadiKernels(), loop, slip, rate, noise[0] if noisy else None, z)))

    def call(i: float, di: float, nk: np.ndarray | None, state: np.ndarray) -> tuple[np.ndarray, ...]:
        return tuple(o.full().ravel()
                     for o in function.call([i, di, state, *([nk] if noisy else [])]))
    return call
