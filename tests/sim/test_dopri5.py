"""DOPRI5 in the C driver: the tableau, step for step equal to scipy's RK45, accurate against
CVODES, sampled on RK4's grid, restarted at every slip switch."""

from __future__ import annotations

import dataclasses
from fractions import Fraction

import numpy as np
import pytest
from scipy.integrate import RK45

from trackslip_gen.sim import config, profile
from trackslip_gen.sim.cdriver import CStepper
from trackslip_gen.sim.errors import ConfigError, DivergenceError
from trackslip_gen.sim.loop import NZ, ROW, Loop, initial_state, python_closed_loop
from trackslip_gen.sim.run import E, simulate
from trackslip_gen.tableau import DOPRI5

DOPRI5_SET = ["sim.integrator=dopri5"]  # at the default rtol = atol = 1e-10
VARIANTS = {
    "paper-linear, 80 s": ("paper-linear", []),
    "ramp": ("paper-circular", ["slip.profile=ramp", "slip.t_on=0.5", "slip.t_off=1.2",
                                "slip.rise=0.3", "sim.t_end=2"]),
    "sinusoid+odometry+law": ("paper-circular", [
        "slip.profile=sinusoid", "slip.t_on=0.2", "slip.t_off=1.7", "slip.level=0.2",
        "slip.amplitude=0.1", "slip.period=0.5", "sim.dt=0.0007", "sim.output_dt=0.003",
        "sim.t_end=2", "controller.law=paper", "measurement.velocity=wheel-odometry"]),
}
# DOPRI5 at 1e-10 against CVODES at 1e-12 over 80 s, every column of every sample (measured
# 6.0e-9 on the line, 5.3e-9 on the circle, in ω and τ during the first seconds, where the
# quartic dense output is least accurate), and e at the segment ends, which end steps
# (measured 9.8e-11, 1.7e-10).
SAMPLES, ENDS = 1e-8, 5e-10


def test_the_tableau_is_the_dormand_prince_pair_of_scipy():
    t = DOPRI5
    assert all(sum(row, Fraction(0)) == c for row, c in zip(t.a, t.c, strict=True))
    assert t.a[-1] == t.b[:-1] and t.b[-1] == 0 and t.c[-1] == 1  # first same as last

    def order(weights: tuple[Fraction, ...]) -> int:
        """The highest k with Σ w c^(m−1) = 1/m for m ≤ k (the bushy-tree conditions)."""
        k = 0
        while sum(w * c**k for w, c in zip(weights, t.c, strict=True)) == Fraction(1, k + 1):
            k += 1
        return k
    assert order(t.b) == 5
    assert order(tuple(b - e for b, e in zip(t.b, t.e, strict=True))) == t.error_order == 4
    assert tuple(sum(row, Fraction(0)) for row in t.p) == t.b  # the dense output at θ = 1
    stages = len(RK45.C)
    np.testing.assert_array_equal(np.array(t.c[:stages], float), RK45.C)
    np.testing.assert_array_equal(np.array(t.b[:stages], float), RK45.B)
    np.testing.assert_array_equal(np.array(t.e, float), RK45.E)
    np.testing.assert_array_equal(np.array(t.p, float), RK45.P)
    for s in range(1, stages):
        np.testing.assert_array_equal(np.array(t.a[s], float), RK45.A[s, :s])


def _scipy(s: config.Scenario) -> tuple[np.ndarray, int, int]:
    """States at the sample times, accepted and rejected steps of scipy's RK45 on the
    Python closed loop, restarted at every switch."""
    f = python_closed_loop(Loop.of(s))
    z, states, accepted, rejected = initial_state(s), [initial_state(s)], 0, 0
    for seg in profile.segments(s.slip, s.sim.t_end):
        times = profile.sample_times(seg, s.sim.dt, s.sim.output_dt)
        solver = RK45(lambda t, y, seg=seg: f(seg.slip(t), seg.slip_rate(t), None, y)[0], seg.t0, z,
                      times[-1], rtol=s.sim.rtol, atol=s.sim.atol)
        n = 0
        while solver.status == "running":
            solver.step()
            n += 1
            dense = solver.dense_output()
            states += [dense(t) for t in times[(times > solver.t_old) & (times <= solver.t)]]
        accepted, rejected = accepted + n, rejected + (solver.nfev - 2) // 6 - n
        z = solver.y
    return np.array(states), accepted, rejected


@pytest.mark.slow
@pytest.mark.parametrize("variant", VARIANTS)
def test_steps_and_samples_match_scipy_rk45(variant):
    name, overrides = VARIANTS[variant]
    s = config.load(name, [*overrides, *DOPRI5_SET])
    states, accepted, rejected = _scipy(s)
    result = simulate(s, "c")
    assert (result.steps, result.rejected_steps) == (accepted, rejected)
    if name == "paper-linear":  # its start rejects steps: the rejection path is compared too
        assert rejected > 0
    assert np.abs(result.rows[:, 1:1 + NZ] - states).max() < 1e-10


@pytest.mark.parametrize("name", ["paper-linear", "paper-circular"])
def test_dopri5_agrees_with_cvodes_on_the_same_sample_times(cvodes_runs, name):
    result, reference = simulate(config.load(name, DOPRI5_SET), "c"), cvodes_runs[name]
    rows, ref = result.rows, reference.rows
    assert rows.shape == ref.shape and np.array_equal(rows[:, 0], ref[:, 0])
    assert np.abs(rows - ref).max() < SAMPLES
    ends = [r.stop - 1 for r in result.segment_rows]
    assert rows[ends, 0].tolist() == [30, 60, 80]
    assert np.abs(rows[ends][:, E] - ref[ends][:, E]).max() < ENDS
    loose = simulate(config.load(name, [*DOPRI5_SET, "sim.rtol=1e-6", "sim.atol=1e-6"]), "c")
    assert loose.steps < result.steps / 3 and np.abs(loose.rows - ref).max() > 10 * SAMPLES


def test_no_step_straddles_a_slip_switch():
    # The run up to a switch is the same whether or not it goes on past it: each segment
    # ends on its own last step (a step across 0.3737 s would change the rows before it).
    switch = ["slip.t_on=0.3737", "slip.t_off=1.1", "slip.level=0.5", *DOPRI5_SET]
    whole = simulate(config.load("paper-circular", [*switch, "sim.t_end=1.5"]), "c")
    prefix = simulate(config.load("paper-circular", [*switch, "sim.t_end=0.3737"]), "c")
    assert prefix.rows[-1, 0] == 0.3737 and prefix.rows[-1, ROW.index("i")] == 0
    assert np.array_equal(whole.rows[: len(prefix.rows)], prefix.rows)
    assert whole.rows[len(prefix.rows), ROW.index("i")] == 0.5


def test_c_f32_runs_dopri5_at_float32_tolerances():
    s = config.load("paper-linear", [*DOPRI5_SET, "sim.rtol=1e-6", "sim.atol=1e-6", "sim.t_end=35"])
    c, f32 = simulate(s, "c"), simulate(s, "c_f32")
    assert c.rows.shape == f32.rows.shape and np.array_equal(c.rows[:, 0], f32.rows[:, 0])
    assert 1e-9 < np.abs(f32.rows[:, E] - c.rows[:, E]).max() < 2e-4


def test_dopri5_runs_in_the_c_driver_only():
    for backend in ("python", "casadi"):
        with pytest.raises(ConfigError, match=f"use --backend c or c_f32 \\(got {backend}\\)"):
            simulate(config.load("paper-linear", DOPRI5_SET), backend)


def test_a_non_finite_loop_stops_naming_the_time():
    s = config.load("paper-linear")
    broken = dataclasses.replace(s, robot=dataclasses.replace(s.robot, r=0.0))
    # r = 0: T(i) and its inverse are not finite
    seg = profile.Segment(2.0, 3.0, 0.0)
    z, rows = np.ones(NZ), np.empty((1, len(ROW)))
    with pytest.raises(DivergenceError, match=r"stopped at t = 2 s: the DOPRI5 step size fell"):
        CStepper("c", broken).dopri5(seg, np.array([3.0]), np.full(NZ, 1e-10), np.full(NZ, 1e-10),
                                     z, rows)
