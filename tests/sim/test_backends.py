"""Backends and integrators agree: python and c bit for bit, casadi to 1e-12; c_f32 and RK4 to
documented bounds."""

from __future__ import annotations

import numpy as np
import pytest

from trackslip_gen.sim import config
from trackslip_gen.sim.errors import ConfigError, DivergenceError
from trackslip_gen.sim.loop import ROW, Loop, initial_state, python_closed_loop
from trackslip_gen.sim.run import E, simulate

SHORT = ["sim.t_end=2"]
# Variants that reach every branch of the loop: the printed law, odometry, noise, slip shapes.
VARIANTS = {
    "paper-linear": [],
    "paper-circular": [],
    "law+odometry": ["controller.law=paper", "measurement.velocity=wheel-odometry"],
    "noise+ramp": ["measurement.noise_v=0.01", "measurement.noise_omega=0.02", "measurement.seed=7",
                   "slip.profile=ramp", "slip.t_on=0.5", "slip.t_off=1.2", "slip.rise=0.3"],
    "sinusoid+odd-grid": ["slip.profile=sinusoid", "slip.t_on=0.2", "slip.t_off=1.7",
                          "slip.level=0.2", "slip.amplitude=0.1", "slip.period=0.5",
                          "sim.dt=0.0007", "sim.output_dt=0.003"],
}
# c_f32 against c over the paper's 80 s: the float32 kernels see X, X_r ≈ 40 m with a
# resolution of 3.8e-6 m, which k1/r turns into ~1e-4 rad/s in e4, e5 (measured 7e-5).
F32 = {"e": 2e-4, "a_hat": 5e-6, "q": 1e-5, "tau": 1e-4}
# RK4 at 1 ms against CVODES at rtol = atol = 1e-12 over 80 s (measured 1e-9 on the
# line, 2e-8 on the circle, both in e4, e5 during the first second).
RK4 = 1e-7


def _scenario(variant: str, extra: list[str] = SHORT) -> config.Scenario:
    name = variant if variant.startswith("paper") else "paper-circular"
    return config.load(name, [*VARIANTS[variant], *extra])


@pytest.mark.slow
@pytest.mark.parametrize("variant", VARIANTS)
def test_python_equals_c_and_casadi_agrees_to_1e_12(variant, match_c):
    c = match_c(_scenario(variant))
    assert c.shape[0] > 100 and np.isfinite(c).all()


def test_noise_is_reproducible_from_its_seed_and_changes_with_it():
    s = _scenario("noise+ramp")
    again = config.load("paper-circular", [*VARIANTS["noise+ramp"], *SHORT])
    other = config.load("paper-circular", [*VARIANTS["noise+ramp"], *SHORT, "measurement.seed=8"])
    assert np.array_equal(simulate(s, "c").rows, simulate(again, "c").rows)
    assert not np.array_equal(simulate(s, "c").rows, simulate(other, "c").rows)
    quiet = config.load("paper-circular", [*VARIANTS["noise+ramp"][3:], *SHORT])
    assert 1e-6 < np.abs(simulate(s, "c").rows[:, E] - simulate(quiet, "c").rows[:, E]).max() < 1


@pytest.mark.parametrize("name", ["paper-linear", "paper-circular"])
def test_c_f32_is_within_the_documented_tolerance_over_80_s(paper_runs, name):
    c = paper_runs[name].rows
    f32 = simulate(config.load(name), "c_f32").rows
    d = np.abs(f32 - c)
    q = [ROW.index(n) for n in ("X", "Y", "psi")]
    tau = [ROW.index(n) for n in ("tau_L", "tau_R")]
    assert d[:, E].max() < F32["e"] and d[:, ROW.index("a_hat")].max() < F32["a_hat"]
    assert d[:, q].max() < F32["q"] and d[:, tau].max() < F32["tau"]
    assert d[:, E].max() > 1e-9  # it is float32 arithmetic


@pytest.mark.parametrize("name", ["paper-linear", "paper-circular"])
def test_rk4_at_1_ms_is_within_the_documented_tolerance_of_cvodes(paper_runs, cvodes_runs, name):
    rk4, reference = paper_runs[name].rows, cvodes_runs[name].rows
    assert rk4.shape == reference.shape and np.array_equal(rk4[:, 0], reference[:, 0])
    assert np.abs(rk4 - reference).max() < RK4


def test_cvodes_runs_on_the_casadi_backend_only():
    with pytest.raises(ConfigError, match="use --backend casadi"):
        simulate(config.load("paper-linear", ["sim.integrator=cvodes"]), "c")
    with pytest.raises(ConfigError, match="unknown backend 'fortran'"):
        simulate(config.load("paper-linear"), "fortran")


@pytest.mark.parametrize("backend", ["c", "c_f32", "python", "casadi"])
def test_a_diverging_run_stops_and_names_the_time(backend):
    with pytest.raises(DivergenceError, match=r"diverged at t = \d"):
        simulate(config.load("paper-linear", ["sim.dt=0.5", "sim.t_end=10"]), backend)


def test_the_plant_of_the_loop_sees_the_slip_rate():
    """A slip rising at di/dt speeds the wheels by di/(1 − i)·ξ at equal torque, so that
    the body keeps its momentum (the Ṡ term of the reduced Lagrange equations)."""
    s = config.load("paper-linear")
    f = python_closed_loop(Loop.of(s))
    z = initial_state(s)
    z[3:5] = [1.0, 2.0]
    steady, _, _ = f(0.2, 0.0, None, z)
    rising, _, _ = f(0.2, 0.5, None, z)
    np.testing.assert_allclose(rising[3:5] - steady[3:5], 0.5 / 0.8 * z[3:5], rtol=1e-12)
    others = [0, 1, 2, 5, 6, 7, 8]
    np.testing.assert_array_equal(rising[others], steady[others])
