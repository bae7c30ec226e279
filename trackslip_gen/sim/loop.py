"""The closed loop z = (X, Y, ψ, ω_L, ω_R, X_r, Y_r, ψ_r, â, θ̂) of a scenario, as the
generated function of its design.

ż is generated whole (derive/closed_loop.py → ``trackslip_closed_loop*`` in every
backend): plant, reference, measurement, controller and update laws, and under the
corrected design the projection of both estimates. This module only picks the function of
``controller.law`` (`CLOSED_LOOPS`), reads its inputs from the generated layout
(``KERNELS`` of the generated Python module) and fills the constant ones from the scenario
through the contract table (`trackslip_gen.contract`). The C driver
(templates/sim/driver.c.j2) is rendered from the same layout.

Projection (controller.law = corrected). The exact solution never leaves the box of the
bounds; an explicit step that reaches a bound inside the step can overshoot it by that
step's increment, so the integrators (RK4 on every backend, DOPRI5 on accepted steps)
clamp the estimates onto their bounds after each step (`Loop.clamp`). CVODES integrates
the projected right-hand side as it is (no clamp: it overshoots by at most its tolerance).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from trackslip_gen import committed, contract, laws
from trackslip_gen.sim.config import Scenario
from trackslip_gen.wiring import ports

STATE = ("X", "Y", "psi", "omega_L", "omega_R", "X_r", "Y_r", "psi_r", "a_hat", "theta_hat")
NZ = len(STATE)
LAWS = laws.CONTINUOUS  # controller.law, by its code in the C driver
CLOSED_LOOPS = {law.name: law.closed_loop for law in laws.LAWS if law.closed_loop}
# The projected estimates: state index and the offset of its (lower, upper) bounds in the
# closed loop's input "bounds" (contract: (a_min, a_max, 1/a_max, 1/a_min)).
ESTIMATES = ((STATE.index("a_hat"), 0), (STATE.index("theta_hat"), 2))
ROW = ("t", *STATE, "i", "e1", "e2", "e3", "e4", "e5", "tau_L", "tau_R")  # a recorded sample


@dataclass(frozen=True)
class Loop:
    """A scenario's closed loop: its design's generated function and that function's
    constant inputs (those after `contract.DRIVEN`), by name, in its order."""

    law: str
    kernel: str
    constants: tuple[tuple[str, tuple[float, ...]], ...]

    @classmethod
    def of(cls, s: Scenario) -> Loop:
        """The loop of a scenario."""
        kernel = CLOSED_LOOPS[s.controller.law]
        inputs, _ = ports(kernel)
        values = contract.scenario_values(s, kernel, inputs)
        return cls(s.controller.law, kernel, tuple((n, tuple(v)) for n, v in values))

    def array(self) -> np.ndarray:
        """The constant inputs as one array, in order: the C driver's layout."""
        return np.array([v for _, values in self.constants for v in values], dtype=float)

    def arguments(self) -> list[float | np.ndarray]:
        """The constant inputs as the generated Python function takes them."""
        return [values[0] if len(values) == 1 else np.array(values)
                for _, values in self.constants]

    @property
    def bounds(self) -> tuple[float, ...] | None:
        """The estimates' bounds when the design projects them, else None."""
        return dict(self.constants).get("bounds")

    def clamp(self, z: np.ndarray) -> None:
        """Clamp the estimates of z in place onto their bounds (after an integration step;
        the C driver's sim_clamp)."""
        bounds = self.bounds
        if bounds is not None:
            for n, at in ESTIMATES:
                lo, hi = bounds[at], bounds[at + 1]
                z[n] = lo if z[n] < lo else (hi if z[n] > hi else z[n])


def initial_state(s: Scenario) -> np.ndarray:
    """z(0) = (q(0), ξ(0), q_r(0), â(0), θ̂(0))."""
    i = s.initial
    return np.array([*i.q, *i.xi, *i.q_r, i.a_hat, i.theta_hat], dtype=float)


ClosedLoop = Callable[[float, float, np.ndarray | None, np.ndarray],
                      tuple[np.ndarray, np.ndarray, np.ndarray]]
NO_NOISE = np.zeros(2)


def python_closed_loop(loop: Loop) -> ClosedLoop:
    """(i, di/dt, noise, z) → (ż, e, τ) through the generated Python module."""
    module = committed.python_module()
    function = getattr(module, module.KERNELS[loop.kernel][0])
    constants = loop.arguments()

    def call(i: float, di: float, noise: np.ndarray | None, z: np.ndarray) -> Any:
        return function(z, i, di, NO_NOISE if noise is None else noise, *constants)
    return call


def casadi_function(loop: Loop):
    """The closed loop's CasADi Function (trackslip_gen.functions)."""
    from trackslip_gen.functions import model_functions

    return model_functions()[loop.kernel]


def casadi_closed_loop(loop: Loop) -> ClosedLoop:
    """(i, di/dt, noise, z) → (ż, e, τ) by CasADi's evaluation of the same Function, its
    constant inputs bound (one SX Function of the driven inputs, called once per stage)."""
    import casadi as ca

    inputs, constants = ports(loop.kernel)[0], dict(loop.constants)
    driven = {name: ca.SX.sym(name, size) for name, size in inputs if name in contract.DRIVEN}
    args = [driven[name] if name in driven else ca.DM(constants[name]) for name, _ in inputs]
    function = ca.Function("closed_loop", [driven[name] for name in contract.DRIVEN],
                           casadi_function(loop)(*args))

    def call(i: float, di: float, noise: np.ndarray | None, z: np.ndarray) -> tuple[np.ndarray, ...]:
        args = [z, i, di, NO_NOISE if noise is None else noise]
        return tuple(o.full().ravel() for o in function.call(args))
    return call
