"""The generated skid controller closing the loop on the generated skid plant (issue 20):
the Lyapunov function of derive/skid_control.py, with the true slips, ICR offset and turning
resistance, never increases along the run, as claim skid-V-dot-at-ICR says; e1, e3 and e_d
go to zero. e2 and the estimates need not: the loop rests at e1 = e3 = e_d = 0 for any e2
(claim skid-e2-equilibria: two track gains θ_kâ_k for the two equations) without the
prediction errors (κ = 0); with them (κ > 0) the slips go to the truth and e2 to zero
(claim skid-composite-rest). Run for 40 s with κ = 0,
this loop ends at e2 = 0.032 with â = (1.43, 1.35) against the true (1.25, 1.43), where that
claim's gains g_k(0.032) = (1.144, 0.949) are θ_kâ_k = (1.142, 0.947). Tracking the body's
origin (d = 0) instead of the ICR's point makes V grow: the unmatched term of claim
skid-unmatched."""

from __future__ import annotations

import math

import numpy as np
import sympy as sp
from trackslip_gen.derive import paper, skid, skid_control
from trackslip_gen.derive.symbols import Iz, b, e1, e2, e3, e4, e5, gamma, k2, k4, m, r

from trackslip_gen import committed, layout

P = [0.65, 0.35, 8.0, 0.6]  # b, r, m, I
SLIPS, X0, C_T = (0.2, 0.3), 0.1, 0.5
GAINS = [2.0, 8.0, 3.0, 10.0, 2.0, 20.0]  # k1..k4, gamma, gamma_p (then kappa)
KAPPA = 2.0
ETA_R = [0.5, 0.3]  # a circle


def _lyapunov():
    """V of the run's true parameters as a function of (e, a_hat, p_hat)."""
    sc = paper.derive_all().skid_control
    theta = skid_control.theta
    truth = {theta[0]: 1 - SLIPS[0], theta[1]: 1 - SLIPS[1], skid.x_0: X0, skid.c_t: C_T,
             b: P[0], r: P[1], m: P[2], Iz: P[3], k2: GAINS[1], k4: GAINS[3], gamma: GAINS[4],
             skid_control.gamma_p: GAINS[5]}
    p_hat = [x for row in sc.p_hat for x in row]
    arguments = [e1, e2, e3, e4, e5, *skid_control.a_hat, *p_hat]
    return sp.lambdify(arguments, sc.V.xreplace(truth), modules="math")


def _run(kappa: float, steps: int = 2000, dt: float = 5e-3):
    """The loop from (0, −0.5, 0) at rest, RK4 over ``steps``: V, e and z at each step."""
    lib = committed.c_library("double", basename=layout.MODEL_BASENAME)
    plant, controller, reference = (lib.function(name) for name in (
        "trackslip_plant_ode_skid", "trackslip_controller_skid", "trackslip_reference_ode"))
    skid_args = ([*SLIPS], [X0, C_T], P)
    gains = [*GAINS, kappa]

    def rates(z):
        q, xi, qr, a_hat, p_hat = z[:3], z[3:5], z[5:8], z[8:10], z[10:]
        q_dot = np.ravel(plant(z[:5], [0.0, 0.0], *skid_args))[:3]  # q̇ = S(q)ξ needs no τ
        eta = [q_dot[0] * math.cos(q[2]) + q_dot[1] * math.sin(q[2]), q_dot[2]]  # (v, ω) measured
        tau, a_dot, p_dot, e = controller(q, xi, eta, qr, ETA_R, [0.0, 0.0], a_hat, p_hat, gains, [*P, X0])
        x_dot = np.ravel(plant(z[:5], np.ravel(tau), *skid_args))
        return np.r_[x_dot, np.ravel(reference(qr, ETA_R)), np.ravel(a_dot), np.ravel(p_dot)], np.ravel(e)

    V = _lyapunov()
    z = np.r_[0.0, -0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, np.zeros(12)]
    values, errors = [], []
    for _ in range(steps):
        k1, e = rates(z)
        values.append(V(*e, *z[8:]))
        errors.append(e)
        k2_, _ = rates(z + dt / 2 * k1)
        k3_, _ = rates(z + dt / 2 * k2_)
        k4_, _ = rates(z + dt * k3_)
        z = z + dt / 6 * (k1 + 2 * k2_ + 2 * k3_ + k4_)
    return np.array(values), np.array(errors), z


def test_the_skid_loop_on_its_own_model_decreases_its_lyapunov_function():
    values, errors, _ = _run(kappa=0.0)
    steps = np.diff(values)
    assert steps.max() <= 1e-9 * values[0], f"V grows by {steps.max():.3g} in one step"
    assert values[-1] < 0.05 * values[0]
    last = np.abs(errors[-1])
    assert last[0] < 0.05 and last[2] < 0.02 and max(last[3:]) < 1e-3, last


def test_the_prediction_errors_drive_the_slips_to_the_truth_and_e2_to_zero():
    """Claims skid-V-dot-at-ICR (V̇ gains −κΣθ_kε_k²) and skid-composite-rest on the run."""
    values, errors, z = _run(kappa=KAPPA)
    steps = np.diff(values)
    assert steps.max() <= 1e-9 * values[0], f"V grows by {steps.max():.3g} in one step"
    truth = 1 / (1 - np.array(SLIPS))
    assert np.abs(z[8:10] / truth - 1).max() < 0.01, z[8:10]
    assert abs(errors[-1][1]) < 0.005, errors[-1]
