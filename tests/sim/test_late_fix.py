"""Late pose fixes (measurement.pose_delay) and the standstill freeze (estimator.xi_still)
in the loop closed through the slip estimator, on the derived plant.

A fix 0.1 s late at 10 Hz, applied at its stamp, leaves â as close to the slip as fixes on
time do and the true pose within a centimetre; applying it when it arrives, as if it were
of now, would cost v·delay = 5 cm (a mutation of trackslip_est_late_fix shows it). Standing
still, where derive/observability.py says the slip is unobservable, â does not move.
"""

from __future__ import annotations

import numpy as np
import pytest

from trackslip_gen.cli import main
from trackslip_gen.sim import config
from trackslip_gen.sim.run import simulate

ESTIMATED = ["measurement.velocity=estimated"]


@pytest.mark.parametrize("source", ["adaptive", "estimator"])
def test_a_fix_a_tenth_of_a_second_late_leaves_the_slip_within_2_percent(source):
    s = config.load("paper-circular", [*ESTIMATED, "measurement.pose_delay=0.1",
                                       "measurement.pose_rate=10", f"controller.slip_source={source}"])
    result = simulate(s, "c")
    for seg, rows in zip(result.segments, result.segment_rows, strict=True):
        last = rows.stop - 1
        a, a_hat = result.column("a_true")[last], result.column("a_hat")[last]
        assert abs(a_hat - a) < 0.02 * a, (seg.t1, a_hat, a)
        window = result.column("t")[rows] >= seg.t1 - 1.0
        e = np.abs(np.column_stack([result.column("e1"), result.column("e2")])[rows][window])
        assert e.max() < 0.01  # the pose of then corrects the pose of then


STILL = [*ESTIMATED, "reference.v_r=0", "reference.omega_r=0", "initial.q=[0, 0, 0]",
         "sim.t_end=10", "slip.base=0.25", "slip.level=0.25", "controller.slip_source=estimator"]


def test_standing_still_for_10_s_leaves_the_slip_estimate_unchanged():
    result = simulate(config.load("paper-linear", STILL), "c")
    assert np.abs(result.column("X")).max() < 0.01  # it stands (the controller holds the pose)
    assert np.abs(result.column("a_hat") - result.column("a_hat")[0]).max() < 1e-3
    drifting = simulate(config.load("paper-linear", [*STILL, "estimator.xi_still=0"]), "c")
    assert np.abs(drifting.column("a_hat") - 1).max() > 0.05  # without the freeze it drifts


@pytest.mark.parametrize("setting, message", [
    (["measurement.pose_delay=0.1005"], "measurement.pose_delay = 0.1005 must be a multiple"),
    (["measurement.pose_delay=-0.1"], "measurement.pose_delay must be non-negative"),
    (["measurement.pose_delay=2"], "the late-fix buffer keeps"),
])
def test_bad_delays_exit_2_with_one_line(tmp_path, capsys, setting, message):
    sets = [a for s in [*ESTIMATED, *setting] for a in ("--set", s)]
    assert main(["simulate", "--scenario", "paper-circular", *sets, "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_a_delay_needs_the_estimator(tmp_path, capsys):
    assert main(["simulate", "--scenario", "paper-circular", "--set", "controller.period=0.001",
                 "--set", "measurement.pose_delay=0.1", "--out", str(tmp_path / "r")]) == 2
    assert "set measurement.velocity = estimated" in capsys.readouterr().err
