"""Section 4 reproduced: convergence before the switch, â tracks a = 1/(1 − i)."""

from __future__ import annotations

import numpy as np
import pytest

from trackslip_gen.report.page import outcome
from trackslip_gen.sim import config
from trackslip_gen.sim.run import E, simulate, summary

PAPER = ("paper-linear", "paper-circular")


@pytest.mark.parametrize("name", PAPER)
def test_tracking_errors_below_1e_3_before_the_first_switch(paper_runs, name):
    # below 1e-3 from t ≈ 22.4 s (line) and 26.3 s (circle) on; the last second before the switch:
    result = paper_runs[name]
    t, e = result.column("t"), result.rows[:, E]
    assert np.abs(e[(t >= 29.0) & (t <= 30.0)]).max() < 1e-3
    assert t[result.segment_rows[0].stop - 1] == 30.0


@pytest.mark.parametrize("name", PAPER)
def test_a_hat_converges_to_4_3_under_slip_and_back_to_1(paper_runs, name):
    s = summary(paper_runs[name])
    before_60, end = s["segments"][1], s["segments"][2]
    assert (before_60["t_end"], end["t_end"]) == (60.0, 80.0)
    assert before_60["a_true_end"] == pytest.approx(4 / 3)
    assert abs(before_60["a_hat_end"] - 4 / 3) < 0.005 * 4 / 3
    assert abs(s["final"]["a_hat"] - 1) < 0.005 and s["final"]["a_true"] == 1
    assert outcome(paper_runs[name])["ok"]


def test_summary_reports_errors_per_segment_and_timing(paper_runs):
    s = summary(paper_runs["paper-linear"])
    assert s["backend"] == "c" and s["integrator"] == "rk4" and s["steps"] == 80000
    assert s["rejected_steps"] == 0
    assert s["samples"] == 8001 and s["wall_time_s"] > 0
    assert [(g["t_start"], g["t_end"], g["i_start"]) for g in s["segments"]] == \
        [(0, 30, 0), (30, 60, 0.25), (60, 80, 0)]
    for g in s["segments"]:
        assert len(g["rms_e"]) == len(g["peak_abs_e"]) == len(g["e_end"]) == 5
        assert all(0 <= r <= p for r, p in zip(g["rms_e"], g["peak_abs_e"], strict=True))
    assert s["peak_abs_e"][1] == pytest.approx(1.0, abs=0.2)  # the initial 1 m offset
    assert s["config"]["reference"] == {"v_r": 0.5, "omega_r": 0.0}


def test_wheel_odometry_and_the_printed_law_run_and_are_reported_as_they_are():
    # With η̂ = T(î)ξ the loop cannot see the slip it estimates: â drifts away (README numbers).
    odometry = outcome(simulate(config.load("paper-linear", ["measurement.velocity=wheel-odometry"]), "c"))
    assert not odometry["ok"] and odometry["a80"] > 2
    # (23) as printed coincides with the derived law near e = 0: Section 4 holds with it too.
    assert outcome(simulate(config.load("paper-linear", ["controller.law=paper"]), "c"))["ok"]
