"""The loop closed through the slip estimator (measurement.velocity = estimated): the issue's
accuracy criteria on both paper scenarios and both slip sources, the sensors' randomness
and bad sensor settings."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from trackslip_gen.sim import config
from trackslip_gen.sim.loop import ROW
from trackslip_gen.sim.run import simulate
from trackslip_gen.sweep.metrics import LAST_SECOND

ESTIMATED = ["measurement.velocity=estimated"]
E12 = [ROW.index("e1"), ROW.index("e2")]
A_HAT = ROW.index("a_hat")


def segment_ends(result):
    """Per slip segment: (â, true a, max |e1|, |e2| over its last second)."""
    t = result.column("t")
    out = []
    for seg, rows in zip(result.segments, result.segment_rows, strict=True):
        window = rows.start + np.flatnonzero(t[rows] >= seg.t1 - LAST_SECOND)
        out.append((result.rows[rows.stop - 1, A_HAT], result.column("a_true")[rows.stop - 1],
                    np.abs(result.rows[np.ix_(window, E12)]).max()))
    return out


@pytest.mark.parametrize("scenario", ["paper-circular", "paper-linear"])
@pytest.mark.parametrize("source", ["adaptive", "estimator"])
def test_the_estimated_loop_meets_the_issue_criteria(scenario, source):
    """â within 2 % of the true a at the end of each slip segment, and |e1|, |e2| < 0.05 m over
    the last second before each switch, with the default sensors (gyro 0.005 rad/s and a
    0.002 rad/s bias, pose fixes at 10 Hz with 1 cm / 0.01 rad)."""
    s = config.load(scenario, [*ESTIMATED, f"controller.slip_source={source}"])
    assert s.controller.period == s.sim.dt  # the loop is sampled at sim.dt by default
    ends = segment_ends(simulate(s, "c"))
    assert len(ends) == 3
    for a_hat, a, e in ends:
        assert abs(a_hat - a) <= 0.02 * a and e < 0.05, ends


def test_the_two_slip_sources_differ_and_the_record_is_the_true_error():
    """slip_source changes the controller's â; the recorded e1..e3 is the true pose's error,
    not the controller's (which sees the estimated pose)."""
    adaptive = simulate(config.load("paper-circular", [*ESTIMATED, "sim.t_end=5"]), "c")
    estimator = simulate(config.load("paper-circular", [*ESTIMATED, "sim.t_end=5",
                                                        "controller.slip_source=estimator"]), "c")
    assert not np.array_equal(adaptive.rows[:, A_HAT], estimator.rows[:, A_HAT])
    from trackslip_gen.generated.python import trackslip_model as model

    row = adaptive.rows[250]
    q = row[[ROW.index(n) for n in ("X", "Y", "psi")]]
    qr = row[[ROW.index(n) for n in ("X_r", "Y_r", "psi_r")]]
    np.testing.assert_allclose(row[[ROW.index(n) for n in ("e1", "e2", "e3")]],
                               model.tracking_error(q, qr), rtol=0, atol=1e-15)


def test_the_sensors_noise_is_seeded():
    def run(seed: int) -> np.ndarray:
        return simulate(config.load("paper-circular", [*ESTIMATED, "sim.t_end=2",
                                                       f"measurement.seed={seed}"]), "c").rows
    assert np.array_equal(run(3), run(3)) and not np.array_equal(run(3), run(4))


def test_noiseless_sensors_without_bias_track_the_true_slip_closely():
    """With (nearly) perfect sensors the filter's â is the true a to 1e-3 at every segment end:
    what is left of the 2 % is the sensors'."""
    s = config.load("paper-circular", [*ESTIMATED, "controller.slip_source=estimator",
                                       "measurement.gyro_sigma=1e-6", "measurement.gyro_bias=0",
                                       "measurement.pose_sigma=[1e-6,1e-6,1e-6]"])
    for a_hat, a, _ in segment_ends(simulate(s, "c")):
        assert abs(a_hat - a) < 1e-3


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "trackslip_gen.cli", "simulate", "--quiet",
                           "--no-figures", "--scenario", "paper-circular", *args],
                          capture_output=True, text=True, check=False)


@pytest.mark.parametrize(("sets", "message"), [
    (["measurement.pose_sigma=[0.01,-0.01,0.01]"], "measurement.pose_sigma[1] must be positive"),
    (["measurement.gyro_sigma=-0.005"], "measurement.gyro_sigma must be positive"),
    (["measurement.pose_rate=0"], "measurement.pose_rate must be positive"),
    (["measurement.pose_rate=7"], "whole number of controller periods"),
    (["estimator.q=[0,0,0,-1,0]"], "estimator.q[3] must be non-negative"),
    (["estimator.sigma0=[0.01,0.01,0.01,0,0.01]"], "estimator.sigma0[3] must be positive"),
    (["measurement.noise_v=0.1"], "has none"),
])
def test_bad_sensor_settings_are_one_line_and_exit_2(sets, message, tmp_path):
    done = _cli("--out", str(tmp_path / "run"), *(a for s in [*ESTIMATED, *sets]
                                                  for a in ("--set", s)))
    assert done.returncode == 2 and message in done.stderr, done.stderr
    assert len(done.stderr.strip().splitlines()) == 1 and "Traceback" not in done.stderr
    assert not (tmp_path / "run").exists()


def test_the_estimator_as_slip_source_needs_the_estimated_velocity(tmp_path):
    done = _cli("--out", str(tmp_path / "run"), "--set", "controller.slip_source=estimator")
    assert done.returncode == 2 and "needs the slip estimator" in done.stderr


def test_the_python_backend_refuses_the_estimated_loop_saying_why(tmp_path):
    done = _cli("--out", str(tmp_path / "run"), "--backend", "python", "--set", ESTIMATED[0])
    assert done.returncode == 2 and "measurement.velocity = estimated runs the sampled" in done.stderr
