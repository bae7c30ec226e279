"""The corrected design (derive/correction.py) in the harness: `controller.law=corrected`."""

import numpy as np
import pytest
import sympy as sp
from trackslip_gen.derive.projection import project

from trackslip_gen import committed
from trackslip_gen.report.page import outcome
from trackslip_gen.sim import config
from trackslip_gen.sim.loop import ROW, Loop, initial_state, python_closed_loop
from trackslip_gen.sim.run import simulate, summary


@pytest.mark.parametrize("name", ["paper-linear", "paper-circular"])
def test_corrected_design_meets_the_section_4_claims(name):
    result = simulate(config.load(name, ["controller.law=corrected"]), "c")
    assert outcome(result)["ok"]
    theta_hat = result.column("theta_hat")
    # With the default γ2 = 0.1 the estimate of 1 − i adapts and stays inside its bounds
    # without the projection acting (γ2 = 10: below).
    assert theta_hat[0] == 1.0 and np.ptp(theta_hat) > 0.1 and np.all(theta_hat > 0)


def test_corrected_design_agrees_across_backends(match_c):
    s = config.load("paper-circular", ["controller.law=corrected", "sim.t_end=1"])
    assert np.isfinite(match_c(s)).all()


def test_the_paper_design_keeps_theta_hat_constant():
    result = simulate(config.load("paper-linear", ["sim.t_end=1"]), "c")
    assert np.all(result.column("theta_hat") == 1.0)


GAMMA2_10 = ["controller.law=corrected", "controller.gamma2=10"]


def test_projection_keeps_theta_hat_in_its_bounds_and_the_torque_moderate():
    """The must-show run: γ2 = 10 on the circle. Without the projection θ̂ turns negative in
    the first 0.1 s and the torque peaks near 80 N·m; with it θ̂ rests on 1/a_max instead,
    and the Section 4 criteria still hold."""
    s = config.load("paper-circular", [*GAMMA2_10, "sim.output_dt=0.001"])  # every step
    result = simulate(s, "c")
    theta_hat, a_hat = result.column("theta_hat"), result.column("a_hat")
    c = s.controller
    assert np.all((1 / c.a_max <= theta_hat) & (theta_hat <= 1 / c.a_min))
    assert np.all((c.a_min <= a_hat) & (a_hat <= c.a_max))
    assert np.any(theta_hat == 1 / c.a_max)  # the projection acted: θ̂ rested on its bound
    peak = summary(result)["peak_abs_tau"]
    assert peak <= 20.0
    tau = np.abs(result.rows[:, ROW.index("tau_L"):ROW.index("tau_R") + 1])
    assert peak == tau.max()
    assert outcome(result)["ok"]


@pytest.mark.parametrize("x, y, expected", [
    (0.5, -3.0, -3.0), (0.5, 3.0, 3.0),        # inside: the update law as it is
    (0.1, -3.0, 0.0), (0.1, 3.0, 3.0),         # at the lower bound: only inward
    (0.05, -3.0, 0.0), (0.05, 3.0, 3.0),       # beyond it
    (1.0, 3.0, 0.0), (1.0, -3.0, -3.0),        # at the upper bound
    (1.2, 3.0, 0.0), (1.2, -3.0, -3.0),
    (0.1, 0.0, 0.0),
])
def test_projection_operator(x, y, expected):
    """derive/projection.py's Proj, which the generated closed loop computes."""
    assert float(project(sp.Float(x), sp.Float(y), sp.Float(0.1), sp.Float(1.0))) == expected


def test_the_generated_closed_loop_projects_the_controller_rates():
    """ż[8:10] of trackslip_closed_loop_corrected is Proj of the controller kernel's rates,
    at random states with the estimates inside, on and beyond their bounds."""
    module = committed.python_module()
    s = config.load("paper-circular", GAMMA2_10)
    constants = dict(Loop.of(s).constants)
    lo_hi = np.reshape(constants["bounds"], (2, 2))
    rng = np.random.default_rng(3)
    for trial in range(400):
        z = initial_state(s) + rng.normal(scale=0.3, size=10)
        z[8], z[9] = (rng.choice([lo, hi, rng.uniform(lo - 0.1, hi + 0.1)]) for lo, hi in lo_hi)
        eta = module.body_velocity(z[3:5], 0.2, constants["p"])
        raw = module.controller_corrected(z[0:3], z[3:5], eta, z[5:8], constants["eta_r"],
                                          constants["deta_r"], z[8], z[9], constants["gains"],
                                          constants["p"])
        zdot = python_closed_loop(Loop.of(s))(0.2, 0.0, None, z)[0]
        for n, rate, (lo, hi) in ((8, raw[1], lo_hi[0]), (9, raw[2], lo_hi[1])):
            outward = (z[n] <= lo and rate < 0) or (z[n] >= hi and rate > 0)
            assert zdot[n] == (0.0 if outward else rate), (trial, n)


def test_an_estimate_at_its_bound_with_an_outward_rate_does_not_move():
    """θ̂(0) = 1/a_min = 1 and a rate pointing outwards: RK4 keeps it exactly on the bound
    (Proj = 0 at every stage) on every backend; without the projection it would leave."""
    s = config.load("paper-circular", [*GAMMA2_10, "sim.t_end=0.01", "sim.output_dt=0.001"])
    z0 = initial_state(s)
    raw = committed.python_module().controller_corrected(
        z0[0:3], z0[3:5], np.array([0.0, 0.0]), z0[5:8], np.array([s.reference.v_r, s.reference.omega_r]),
        np.zeros(2), z0[8], z0[9], dict(Loop.of(s).constants)["gains"],
        dict(Loop.of(s).constants)["p"])
    assert raw[2] > 0 and z0[9] == 1.0  # the update law alone would push θ̂ above 1
    for backend in ("c", "python", "casadi"):
        theta_hat = simulate(s, backend).column("theta_hat")
        assert theta_hat[1] == 1.0, backend


def test_rk4_clamps_an_overshoot_onto_the_bound():
    z = np.array([0.0] * 8 + [0.5, 0.05])
    loop = Loop.of(config.load("paper-circular", ["controller.law=corrected", "controller.a_max=4"]))
    loop.clamp(z)
    assert z[8] == 1.0 and z[9] == 0.25
    derived = Loop.of(config.load("paper-circular"))
    z = np.array([0.0] * 8 + [0.5, 0.05])
    derived.clamp(z)
    assert z[8] == 0.5 and z[9] == 0.05  # the paper's design has no projection


def test_projected_backends_agree_where_the_projection_acts(match_c):
    s = config.load("paper-circular", [*GAMMA2_10, "sim.t_end=1"])
    c, c_f32 = (simulate(s, b) for b in ("c", "c_f32"))
    assert np.any(c.column("theta_hat") == 0.1)
    match_c(s)
    assert np.all(c_f32.column("theta_hat") >= 0.1)


def test_dopri5_keeps_the_estimates_in_their_bounds():
    s = config.load("paper-circular", [*GAMMA2_10, "sim.integrator=dopri5", "sim.t_end=5"])
    result = simulate(s, "c")
    assert 0.1 <= result.column("theta_hat").min() and result.column("theta_hat").max() <= 1.0


@pytest.mark.parametrize("law", ["derived", "paper", "corrected"])
def test_summary_reports_the_peak_torque_for_every_law(law):
    result = simulate(config.load("paper-linear", [f"controller.law={law}", "sim.t_end=1"]), "c")
    tau = result.rows[:, ROW.index("tau_L"):ROW.index("tau_R") + 1]
    assert summary(result)["peak_abs_tau"] == np.abs(tau).max() > 0
