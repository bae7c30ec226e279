"""The sampled loop: the generated MCU API at controller.period (trackslip_gen.sim.sil)."""

from __future__ import annotations

import shutil
import subprocess
import sys

import numpy as np
import pytest

from trackslip_gen.sim import config
from trackslip_gen.sim.errors import DivergenceError
from trackslip_gen.sim.loop import ROW
from trackslip_gen.sim.run import simulate

TIMES = (29.0, 59.0, 79.0)
POSE_AND_A_HAT = [ROW.index(n) for n in ("X", "Y", "psi", "a_hat")]


def at(result, t: float) -> np.ndarray:
    row = result.rows[np.argmin(np.abs(result.column("t") - t))]
    assert abs(row[0] - t) < 1e-9
    return row


# The 1 kHz loop (hold, Euler step of the estimates, RK4 of the plant over the period)
# against the continuous one (RK4 at the same 1 ms): measured 2e-8 to 9e-7 at 29, 59, 79 s.
SAMPLED_TO_CONTINUOUS = 1e-5


@pytest.mark.parametrize("law", ["derived", "corrected"])
def test_the_1khz_loop_stays_within_1e_5_of_the_continuous_one(law):
    continuous = simulate(config.load("paper-linear", [f"controller.law={law}"]), "c")
    sampled = simulate(config.load("paper-linear", [f"controller.law={law}",
                                                    "controller.period=0.001"]), "c")
    for t in TIMES:
        d = np.abs(at(sampled, t)[POSE_AND_A_HAT] - at(continuous, t)[POSE_AND_A_HAT])
        assert d.max() <= SAMPLED_TO_CONTINUOUS, (t, d)
    # and the loop is not the continuous one in disguise: the hold and the Euler step show
    assert not np.array_equal(sampled.rows[:, POSE_AND_A_HAT], continuous.rows[:, POSE_AND_A_HAT])


def test_the_estimates_evolve_through_the_api_only():
    """â moves by the API's Euler step: over the first period exactly dt·â̇ of the kernel
    at t = 0 (the continuous run moves by RK4's average instead)."""
    s = config.load("paper-linear", ["controller.period=0.01", "sim.output_dt=0.01", "sim.t_end=1"])
    rows = simulate(s, "c").rows
    from trackslip_gen import committed
    from trackslip_gen.sim.loop import Loop, initial_state, python_closed_loop

    z0 = initial_state(s)
    rate = python_closed_loop(Loop.of(s))(0.0, 0.0, None, z0)[0][8]
    assert rows[1, ROW.index("a_hat")] == pytest.approx(z0[8] + 0.01 * rate, rel=1e-14)
    assert committed.python_module() is not None


def test_a_delay_hands_the_controller_old_samples():
    """With a 5-period delay the controller's error at periods 0..5 is that of the t = 0
    sample (q(0), ξ(0)) against the current reference; from period 6 on it is not."""
    from trackslip_gen.sim.loop import Loop, initial_state, python_closed_loop

    s = config.load("paper-linear", ["controller.period=0.01", "sim.output_dt=0.01", "sim.t_end=1",
                                     "measurement.delay=0.05"])
    rows = simulate(s, "c").rows
    f, z0 = python_closed_loop(Loop.of(s)), initial_state(s)
    e = slice(ROW.index("e1"), ROW.index("e5") + 1)

    def error_of_first_sample(row: np.ndarray) -> np.ndarray:
        z = np.concatenate((z0[:5], row[1 + 5:1 + 10]))  # q(0), ξ(0); q_r, â, θ̂ of now
        return f(0.0, 0.0, None, z)[1]

    for n in range(6):
        np.testing.assert_allclose(rows[n, e], error_of_first_sample(rows[n]), rtol=1e-12, atol=1e-14)
    assert np.abs(rows[8, e] - error_of_first_sample(rows[8])).max() > 1e-6


def test_a_delay_with_wheel_odometry_and_a_ramp_hands_the_controller_old_samples():
    """All three at once. For periods 0..5 the torque is the controller's on the t = 0 sample:
    q(0), ξ(0) ≠ 0 and the odometry η̂ = T(î)ξ(0) at the â of t = 0 (1.5, so that it is not the
    body velocity T(i)ξ(0)), against the current reference and â; the ramp moves the plant."""
    from trackslip_gen import committed
    from trackslip_gen.sim.loop import initial_state

    sets = ["controller.period=0.01", "sim.output_dt=0.01", "sim.t_end=1", "measurement.delay=0.05",
            "measurement.velocity=wheel-odometry", "initial.a_hat=1.5", "initial.xi=[2.0, 2.5]"]
    ramp = ["slip.profile=ramp", "slip.t_on=0.02", "slip.t_off=0.6", "slip.rise=0.1"]
    s = config.load("paper-linear", [*sets, *ramp])
    rows, z0 = simulate(s, "c").rows, initial_state(s)
    model = committed.python_module()
    p, gains = [s.robot.b, s.robot.r, s.robot.m, s.robot.I], [*s.controller.k, s.controller.gamma]
    eta_r = [s.reference.v_r, s.reference.omega_r]
    sample = (z0[:3], z0[3:5], model.wheel_odometry(z0[3:5], z0[8], p))
    tau = [ROW.index("tau_L"), ROW.index("tau_R")]

    def torque_on_first_sample(row: np.ndarray) -> np.ndarray:
        return model.controller(*sample, row[6:9], eta_r, [0, 0], row[ROW.index("a_hat")], gains, p)[0]

    for n in range(6):
        np.testing.assert_array_equal(rows[n, tau], torque_on_first_sample(rows[n]))
    assert np.abs(rows[8, tau] - torque_on_first_sample(rows[8])).max() > 1e-3
    slip = rows[:12, ROW.index("i")]
    assert np.all(slip[:3] == 0) and np.all(np.diff(slip[2:12]) > 0)  # the ramp from t = 0.02
    no_ramp = simulate(config.load("paper-linear", sets), "c").rows
    assert np.abs(rows[12:, 1:4] - no_ramp[12:, 1:4]).max() > 1e-6


def test_a_period_or_delay_that_destabilises_the_loop_is_reported_as_diverged():
    for sets in (["controller.period=0.2"], ["controller.period=0.01", "measurement.delay=0.2"]):
        with pytest.raises(DivergenceError, match=r"diverged at t = [0-9.]+ s.*controller.period"):
            simulate(config.load("paper-linear", sets), "c")


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "trackslip_gen.cli", "simulate", "--scenario",
                           "paper-linear", "--no-figures", "--quiet", *args],
                          capture_output=True, text=True, check=False)


@pytest.mark.parametrize(("sets", "message"), [
    (["controller.period=-0.001"], "controller.period must be non-negative"),
    (["controller.period=nan"], "controller.period must be finite"),
    (["controller.period=0.001", "measurement.delay=0.0015"], "must be a multiple of controller.period"),
    (["measurement.delay=0.01"], "needs a sampled controller"),
    (["measurement.delay=-1"], "measurement.delay must be non-negative"),
    (["controller.period=0.0015"], "must be a multiple of sim.dt"),
    (["controller.period=0.001", "sim.integrator=dopri5"], "integrates the plant by RK4"),
    (["controller.period=0.001", "controller.law=paper"], "implements the laws derived, corrected, skid"),
    (["controller.period=0.001", "initial.a_hat=0.5"], "initial.a_hat"),
])
def test_bad_periods_and_delays_are_one_line_and_exit_2(sets, message, tmp_path):
    done = _cli("--out", str(tmp_path / "run"), *(a for s in sets for a in ("--set", s)))
    assert done.returncode == 2 and message in done.stderr, done.stderr
    assert len(done.stderr.strip().splitlines()) == 1 and "Traceback" not in done.stderr
    assert not (tmp_path / "run").exists()


def test_python_refuses_a_sampled_controller(tmp_path):
    done = _cli("--backend", "python", "--set", "controller.period=0.001", "--out", str(tmp_path / "r"))
    assert done.returncode == 2 and "use --backend c or c_f32" in done.stderr


def test_a_destabilising_period_exits_1_naming_the_time(tmp_path):
    done = _cli("--set", "controller.period=0.2", "--out", str(tmp_path / "r"))
    assert done.returncode == 1 and "diverged at t = " in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1


@pytest.mark.mcu
@pytest.mark.skipif(shutil.which("qemu-system-arm") is None or shutil.which("arm-none-eabi-gcc") is None,
                    reason="no ARM toolchain or QEMU")
@pytest.mark.parametrize("law", ["derived", "corrected"])
def test_float32_on_the_host_matches_the_emulated_cortex_m4f(law, tmp_path):
    """The same sampled loop (trackslip_sil.h) on both: â and the pose agree within 1e-5 at
    29, 59 and 79 s; what remains is the compilers' (FMA contraction on the M4F, libm)."""
    from trackslip_gen.mcu import closed_loop

    s = config.load("paper-linear", [f"controller.law={law}", "controller.period=0.001"])
    outcome = closed_loop.run("cortex-m4f", closed_loop.build("cortex-m4f", s, tmp_path), 0.001)
    host = simulate(s, "c_f32")
    assert [sample.t for sample in outcome.samples] == list(TIMES)
    for sample in outcome.samples:
        row = at(host, sample.t)
        d = np.abs(np.array([*sample.q, sample.a_hat]) - row[POSE_AND_A_HAT])
        assert d.max() <= 1e-5, (sample.t, d)


def test_period_and_delay_are_ordinary_scenario_keys(tmp_path):
    """In a scenario file, in --set and in --show's TOML, like any other key."""
    from trackslip_gen.sim import binder

    s = config.load("paper-linear", ["controller.period=0.002", "measurement.delay=0.004",
                                     "sim.t_end=1"])
    text = binder.dumps(s)
    assert "period = 0.002" in text and "delay = 0.004" in text
    path = tmp_path / "sampled.toml"
    path.write_text(text)
    again = config.load(str(path))
    assert again.controller.period == 0.002 and again.measurement.delay == 0.004
    assert np.array_equal(simulate(again, "c").rows, simulate(s, "c").rows)
