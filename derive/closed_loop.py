"""The closed loop as one function per design: ż = f(z, i, di/dt, noise, constants).

z = (X, Y, ψ, ω_L, ω_R, X_r, Y_r, ψ_r, â, θ̂) collects the plant's state (7)–(8), the
reference's (12) and the estimates. `compose` wires the model's functions together by
their own symbols, so nothing here names a controller input:

- every controller input whose symbols are entries of z is read from z;
- the measured body velocity η is a step: η = T(i)ξ (2) at the true slip, or the wheel
  odometry T(î)ξ at î = 1 − 1/â when the input ``odometry`` is nonzero, plus ``noise``;
- the torque τ is the controller's, saturated to [−tau_max, tau_max] when the input
  ``tau_max`` is positive (`saturate`); the rates are the controller's; the plant with its
  slip-rate term integrates under τ, the reference under η_r;
- the plant and the body-velocity sensor take the true robot (``p_plant``), the controller
  and the wheel odometry the robot it believes (``p``): a model mismatch is a difference
  of the two (`TRUE_INPUTS`);
- every other input of the controller, the plant or the reference (p, gains, η_r, η̇_r, …)
  becomes an input of the closed loop, with its name and symbols (one input per name).

With ``projected`` the estimates adapt at Proj(x̂, y) (`projection.project`, proved in
claim ``3.2-corrected-projection``) onto the bounds given by the input ``bounds`` =
(a_min, a_max, θ_min, θ_max); without it θ̂ does not adapt (θ̂̇ = 0) and â̇ is the law's.
"""

from __future__ import annotations

from typing import Protocol

import sympy as sp

from .backstepping import eta, q, q_r, xi
from .correction import theta_hat
from .projection import a_max, a_min, project
from .symbols import a_hat, di, i, tau_L, tau_R

Ports = tuple[tuple[str, sp.Matrix], ...]
Parts = tuple[Ports, tuple[tuple[sp.Symbol, sp.Expr], ...], Ports]


class Function(Protocol):
    """What `compose` reads of a `model.SymbolicFunction`."""

    name: str
    inputs: Ports
    steps: tuple[tuple[sp.Symbol, sp.Expr], ...]
    outputs: Ports


STATE = sp.Matrix([*q, *xi, *q_r, a_hat, theta_hat])
NOISE = sp.Matrix(sp.symbols("noise_v noise_omega", real=True))
ODOMETRY = sp.Symbol("odometry", real=True)  # nonzero: η from wheel odometry
THETA_MIN, THETA_MAX = sp.symbols("theta_min theta_max", positive=True)
BOUNDS = sp.Matrix([a_min, a_max, THETA_MIN, THETA_MAX])
TAU = sp.Matrix([tau_L, tau_R])
TAU_C = sp.Matrix(sp.symbols("tau_L_c tau_R_c", real=True))  # the controller's, unsaturated
TAU_MAX = sp.Symbol("tau_max", nonnegative=True)
# Inputs of the plant and its sensor that take the true robot's values under their own
# symbols and the name <input>_plant, apart from what the controller believes.
TRUE_INPUTS = ("p",)
# Inputs every closed loop takes first: the state, the slip and its rate (time-varying),
# the measurement noise and the measurement's choice.
LEADING = (("z", STATE), ("i", sp.Matrix([i])), ("di", sp.Matrix([di])), ("noise", NOISE),
           ("odometry", sp.Matrix([ODOMETRY])))


def saturate(torque: sp.Expr, limit: sp.Expr) -> sp.Expr:
    """``torque`` clipped to [−limit, limit] when limit > 0, else ``torque`` as it is."""
    return sp.Piecewise((sp.Max(sp.Min(torque, limit), -limit), limit > 0), (torque, True))


def _true(fn: Function) -> tuple[Ports, Ports]:
    """``fn``'s inputs and outputs with each of `TRUE_INPUTS` renamed <input>_plant onto
    symbols of its own."""
    swap, inputs = {}, []
    for port, symbols in fn.inputs:
        if port in TRUE_INPUTS:
            own = sp.Matrix([sp.Symbol(f"{s.name}_plant", **s.assumptions0) for s in symbols])
            swap.update(zip(symbols, own, strict=True))
            port, symbols = f"{port}_plant", own
        inputs.append((port, symbols))
    return tuple(inputs), tuple((n, value.xreplace(swap)) for n, value in fn.outputs)


def compose(name: str, controller: Function, plant: Function, reference: Function,
            body_velocity: Function, wheel_odometry: Function, projected: bool) -> Parts:
    """The (inputs, steps, outputs) of the closed loop of ``controller`` (module docstring),
    from the (name, inputs, steps, outputs) of the model's functions."""
    plant_inputs, plant_outputs = _true(plant)
    sensor_inputs, sensor_outputs = _true(body_velocity)
    (_, measured), (_, odometry) = sensor_outputs[0], wheel_odometry.outputs[0]
    eta_step = [(s, sp.Piecewise((o, sp.Ne(ODOMETRY, 0)), (t, True)) + n)
                for s, o, t, n in zip(eta, odometry, measured, NOISE, strict=True)]
    outputs = dict(controller.outputs)
    rate = outputs["a_hat_dot"][0]
    theta_rate = outputs["theta_hat_dot"][0] if "theta_hat_dot" in outputs else sp.Integer(0)
    if projected:
        rate = project(a_hat, rate, a_min, a_max)
        theta_rate = project(theta_hat, theta_rate, THETA_MIN, THETA_MAX)
    elif "theta_hat_dot" in outputs:
        raise ValueError(f"{name}: a design that adapts theta_hat needs projected=True")
    steps = [*eta_step, *controller.steps, *zip(TAU_C, outputs["tau"], strict=True),
             *((t, saturate(c, TAU_MAX)) for t, c in zip(TAU, TAU_C, strict=True))]
    if (list(plant.inputs[0][1]), list(reference.inputs[0][1])) != (list(STATE[:5]), list(STATE[5:8])):
        raise ValueError(f"{name}: z must start with the plant's state and the reference's")
    zdot = sp.Matrix([*plant_outputs[0][1], *reference.outputs[0][1], rate, theta_rate])
    bound = {s for s, _ in steps}
    inputs = dict(LEADING)
    for fn, ports in ((controller, controller.inputs), (plant, plant_inputs),
                      (reference, reference.inputs), (body_velocity, sensor_inputs),
                      (wheel_odometry, wheel_odometry.inputs)):
        for port, symbols in ports:
            if set(symbols) <= set(STATE) | bound | set(TAU):
                continue
            if inputs.setdefault(port, symbols) != symbols:
                raise ValueError(f"{name}: input {port} of {fn.name} is {list(symbols)}, "
                                 f"elsewhere {list(inputs[port])}")
    inputs["tau_max"] = sp.Matrix([TAU_MAX])
    if projected:
        inputs["bounds"] = BOUNDS
    return (tuple(inputs.items()), tuple(steps),
            (("zdot", zdot), ("e", outputs["e"]), ("tau", TAU)))
