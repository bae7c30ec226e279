"""Smoke tests of the study scripts (``make sampling``, ``make estimation``) on a tiny
configuration: one scenario, a few variants, runs of 1.2 s with the slip on from 0.4 to 0.8 s.
They check that each study runs end to end through its command line and that its JSON and
table hold a row per run, not its numbers (those are the studies' own output). And one row
of ``make plant-study`` (2 s on the MuJoCo plant), for what the row holds."""

from __future__ import annotations

import json
import math
import sys

import pytest

from trackslip_gen import bench
from trackslip_gen.bench import estimation, sampling
from trackslip_gen.laws import BY_NAME
from trackslip_gen.sim import config

SHORT = ["sim.t_end=1.2", "slip.t_on=0.4", "slip.t_off=0.8"]  # three slip segments, as in 80 s


@pytest.fixture
def tiny(monkeypatch, tmp_path, capsys):
    """Run a study's main() with SHORT runs into tmp_path; returns (JSON, printed table)."""
    load = config.load
    monkeypatch.setattr(config, "load", lambda name, sets=(): load(name, [*sets, *SHORT]))

    def run(module, name, table):
        out = tmp_path / name
        monkeypatch.setattr(sys, "argv", [module.__name__, "--out", str(out)])
        bench.main(module.__doc__, name, module.study, table)
        return json.loads(out.read_text()), capsys.readouterr().out

    return run


def test_the_sampling_study_runs_on_a_tiny_grid(tiny, monkeypatch):
    for name, value in (("SCENARIOS", ("paper-linear",)), ("LAWS", ("derived",)),
                        ("PERIODS_MS", (1, 10)), ("DELAYS", (0, 1))):
        monkeypatch.setattr(sampling, name, value)
    search = sampling.largest
    # bisections over at most 0..4: delays of up to 4 periods, the first five periods that
    # divide the 1.2 s run (1, 2, 3, 4, 5 ms)
    monkeypatch.setattr(sampling, "largest", lambda holds, limit=4: search(holds, min(limit, 4)))
    result, printed = tiny(sampling, "sampling.json", sampling.tables)
    grid = result["grid"]
    assert [(r["period_ms"], r["delay_periods"]) for r in grid] == [(1, 0), (1, 1), (10, 0), (10, 1)]
    assert all(not r["diverged"] and len(r["segments"]) == 3 for r in grid)
    (limits,) = result["limits"]
    assert limits["largest_period_ms"] in (1, 2, 3, 4, 5)
    assert 0 <= limits["largest_delay_ms_at_1ms"] <= 4
    assert limits["one_khz_vs_continuous"] >= 0 and len(limits["continuous"]["segments"]) == 3
    assert printed.count("| paper-linear | derived |") == 5  # four grid rows, one limits row


def test_the_estimation_study_runs_on_a_tiny_set_of_variants(tiny, monkeypatch):
    monkeypatch.setattr(estimation, "SCENARIOS", ("paper-linear",))
    monkeypatch.setattr(estimation, "POSE_RATES", (10,))
    result, printed = tiny(estimation, "estimation.json", estimation.table)
    labels = [r["variant"] for r in result["rows"]]
    assert labels == [label for label, _ in estimation.variants()] and len(labels) == 6
    assert all(not r["diverged"] and len(r["segments"]) == 3 for r in result["rows"])
    assert printed.count("| paper-linear |") == 6


def test_a_slip_estimate_is_judged_relative_to_what_the_engine_measured():
    from trackslip_gen.report.plant_study import estimate_errors

    single = {"a_hat_median": 1.1, "a_hat_end": 1.5, "a_measured": 1.0}  # medians judged
    assert estimate_errors(single) == pytest.approx([0.1])
    assert estimate_errors({"a_hat_median": None, "a_measured": 1.0}) == []  # no common â
    per_track = {**single, "a_hat_lr_median": [1.0, 2.0], "a_lr_measured": [0.8, 2.0]}
    assert estimate_errors(per_track) == pytest.approx([0.25, 0.0])  # â_L = 1 against a_L = 0.8


def test_a_terrain_change_in_the_first_second_is_not_counted():
    from trackslip_gen.bench.plant_study import criteria
    from trackslip_gen.report.plant_study import worst_tracking

    start = {"counted": False, "max_e12_last_second": 0.9, "a_hat_median": 2.0, "a_measured": 1.0}
    settled = {"counted": True, "max_e12_last_second": 0.04, "a_hat_median": 1.01, "a_measured": 1.0}
    assert worst_tracking({"segments": [start, settled]}) == 0.04
    assert criteria([start, settled], 0.05, 0.02, "max_e12_last_second")
    # the same segment counted fails both the distance and the estimate
    assert not criteria([start | {"counted": True}, settled], 1.0, 0.02, "max_e12_last_second")
    assert not criteria([start | {"counted": True}, settled], 0.05, 1.5, "max_e12_last_second")


def test_the_slips_are_compared_before_the_tracks_straddle_the_change():
    import numpy as np

    from trackslip_gen.bench.plant_study import slips_window

    t = np.round(np.arange(0.0, 10.001, 0.1), 6)
    chosen = t[slips_window(t, 0.0, 10.0, 0.6)]
    assert (chosen[0], chosen[-1]) == (8.4, 9.4)  # the second ending 0.6 s before the change
    assert (t[slips_window(t, 0.0, 10.0, 0.0)][[0, -1]] == (9.0, 10.0)).all()  # the run's end
    short = t[:13]  # a segment of 1.2 s: the lead shrinks to what keeps a whole second in it
    assert (short[slips_window(short, 0.0, 1.2, 0.6)][[0, -1]] == (0.0, 1.0)).all()


def test_the_plant_study_marks_the_paper_gains_rows_and_the_seeds():
    from trackslip_gen.bench import plant_study

    own = plant_study.scenario("paper", "circle", "realistic", "patch", "skid", "true")
    paper = plant_study.scenario("paper", "circle", "realistic", "patch", "skid", "true", "paper's k", 2)
    single = plant_study.scenario("paper", "circle", "realistic", "patch", "corrected", "true")
    assert own.controller.k == plant_study.LAW_GAINS["realistic", "skid"]
    assert paper.controller.k == single.controller.k == config.load("paper-circular").controller.k
    assert (paper.measurement.seed, own.measurement.seed) == (2, 0)


def test_the_plant_study_row_of_the_skid_law_carries_its_two_slip_estimates(monkeypatch):
    pytest.importorskip("mujoco")
    from trackslip_gen.bench import plant_study

    monkeypatch.setattr(plant_study, "COMMON", [*plant_study.COMMON, "sim.t_end=2"])
    row = plant_study.row("on reference", "circle", "realistic", "uniform", "skid", "true")
    assert not row["diverged"]
    (segment,) = row["segments"]
    assert segment["a_hat_end"] is segment["a_hat_median"] is None and len(segment["a_hat_lr_end"]) == 2
    bounds = dict(BY_NAME["skid"].defaults)  # the law's own [a_min, a_max]
    estimates = segment["a_hat_lr_end"] + segment["a_hat_lr_median"]
    assert all(bounds["a_min"] <= a <= bounds["a_max"] for a in estimates)
    assert all(0 <= swing <= bounds["a_max"] - bounds["a_min"] for swing in segment["a_hat_lr_swing"])
    # on a left turn the inner (left) track is driven over the ground: a_L < 1 < a_R
    a_L, a_R = segment["a_lr_measured"]
    assert a_L < 1.0 < a_R
    assert row["worst_estimate_error"] == max(
        abs(e / m - 1) for e, m in zip(segment["a_hat_lr_median"], segment["a_lr_measured"], strict=True))
    # the criteria judge the estimates too: the worst error passes, half of it does not
    worst = row["worst_estimate_error"]
    assert plant_study.criteria(row["segments"], math.inf, worst, "max_e12_last_second")
    assert not plant_study.criteria(row["segments"], math.inf, worst / 2, "max_e12_last_second")
