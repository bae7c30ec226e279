"""A tiny campaign on a LocalCluster: every run once, the columns, the same numbers as
`trackslip simulate` (the batched DOPRI5 path), resume, divergence and invalid runs (the
per-run RK4 path), the Python API."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from trackslip_gen import layout, sweep
from trackslip_gen.cli import main
from trackslip_gen.sim import batch, config
from trackslip_gen.sim.errors import DivergenceError
from trackslip_gen.sim.run import simulate

# its module fixtures are expensive: the module runs on one pytest-xdist worker
pytestmark = [pytest.mark.xdist_group("sweep-campaign"), pytest.mark.slow]  # a Dask cluster

SPEC = """\
base = "paper-linear"
runs = 4
seed = 7
[set]
"sim.integrator" = "dopri5"  # the batched path (trackslip_gen.sim.batch)
"sim.t_end" = 2.0
"slip.t_on" = 0.5
"slip.t_off" = 1.5
[axes]
"plant.m" = { uniform = [0.64, 0.96] }
"slip.level" = { uniform = [0.0, 0.5] }
"controller.law" = { choice = ["derived", "corrected"] }
"reference.v_r" = { grid = [0.3, 0.5] }
"""
AXES = ["plant.m", "slip.level", "controller.law", "reference.v_r"]
METRICS = (["status", "diverged", "t_diverged", "peak_abs_tau"]
           + [f"{m}_seg{k}" for m in ("a_hat", "a_true", "max_e") for k in range(3)] + ["error"])


@pytest.fixture(scope="module")
def done(tmp_path_factory):
    """The campaign run once through the CLI: 8 runs in 2 batches on 2 workers."""
    root = tmp_path_factory.mktemp("sweep")
    (root / "spec.toml").write_text(SPEC, encoding="utf-8")
    out = root / "campaign"
    argv = ["sweep", str(root / "spec.toml"), "--out", str(out), "--batch", "4", "--workers", "2",
            "--quiet"]
    assert main(argv) == 0
    return root, out, argv


@pytest.mark.slow
def test_every_run_is_in_the_results_once_with_the_specified_columns(done):
    _, out, _ = done
    results = pd.read_parquet(out / layout.RESULTS_FILE)
    assert list(results.columns) == ["run", *AXES, *METRICS]
    assert results["run"].tolist() == list(range(8))
    assert sorted(p.name for p in (out / "batches").iterdir()) == ["batch-00000.parquet",
                                                                   "batch-00001.parquet"]
    assert not results["diverged"].any() and (results["error"] == "").all()
    assert results["t_diverged"].isna().all()
    assert (results["a_true_seg0"] == 1.0).all() and (results["a_true_seg2"] == 1.0).all()
    np.testing.assert_allclose(results["a_true_seg1"], 1 / (1 - results["slip.level"]), rtol=1e-12)
    summary = json.loads((out / layout.SUMMARY_FILE).read_text())
    assert summary["runs"] == 8 and summary["workers"] == 2 and summary["wall_time_s"] > 0
    assert summary["runs_per_s"] == pytest.approx(8 / summary["wall_time_s"])
    assert summary["spec"]["axes"]["reference.v_r"] == {"grid": [0.3, 0.5]}
    report = (out / layout.CAMPAIGN_REPORT_FILE).read_text()
    assert "tracking rate" in report and "## plant.m (uniform)" in report
    assert (results["status"] == "succeeded").all() and summary["succeeded"] == 8


@pytest.mark.parametrize("run", [0, 5])
def test_a_run_equals_trackslip_simulate_of_the_same_configuration(done, run, tmp_path):
    _, out, _ = done
    results = pd.read_parquet(out / layout.RESULTS_FILE)
    row = results.iloc[run]
    spec = sweep.read(out.parent / "spec.toml")
    overrides = spec.overrides(spec.points()[run])
    assert batch.batchable(config.load(spec.base, overrides), "c")  # measured in C
    sets = [a for o in overrides for a in ("--set", o)]
    assert main(["simulate", "--scenario", "paper-linear", *sets, "--backend", "c", "--no-figures",
                 "--quiet", "--out", str(tmp_path / "run")]) == 0
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    trajectory = pd.read_csv(tmp_path / "run" / "trajectory.csv")
    # the batch takes the peak over the accepted steps as well as the rows (tests/sim/test_batch.py)
    assert row["peak_abs_tau"] >= summary["peak_abs_tau"] * (1 - 1e-12)
    assert row["peak_abs_tau"] == pytest.approx(summary["peak_abs_tau"], rel=1e-2)
    first = 0
    for k, seg in enumerate(summary["segments"]):
        rows = trajectory.iloc[first:first + seg["samples"]]
        first += seg["samples"]
        last_second = rows[rows["t"] >= seg["t_end"] - 1.0]
        max_e = last_second[["e1", "e2", "e3", "e4", "e5"]].abs().to_numpy().max()
        assert row[f"a_hat_seg{k}"] == pytest.approx(seg["a_hat_end"], abs=1e-9)
        assert row[f"a_true_seg{k}"] == pytest.approx(seg["a_true_end"], abs=1e-9)
        assert row[f"max_e_seg{k}"] == pytest.approx(max_e, abs=1e-9)
    assert first == len(trajectory)


@pytest.mark.slow
def test_a_rerun_recomputes_only_a_missing_batch(done, capsys):
    _, out, argv = done
    before = pd.read_parquet(out / layout.RESULTS_FILE)
    kept = (out / "batches" / "batch-00000.parquet").stat().st_mtime_ns
    (out / "batches" / "batch-00001.parquet").unlink()
    stale = out / "batches" / ".batch-00001.parquet.tmp-killed"  # what a SIGKILL leaves
    stale.write_bytes(b"partial")
    assert main(argv) == 0
    assert not stale.exists()
    summary = json.loads((out / layout.SUMMARY_FILE).read_text())
    assert summary["runs_computed"] == 4 and summary["batches_resumed"] == 1
    assert (out / "batches" / "batch-00000.parquet").stat().st_mtime_ns == kept
    pd.testing.assert_frame_equal(pd.read_parquet(out / layout.RESULTS_FILE), before)
    capsys.readouterr()
    # another spec into the same folder is refused, and the folder is left as it was
    assert main([*argv[:-5], "--batch", "3", "--workers", "2", "--quiet"]) == 2
    assert "another spec" in capsys.readouterr().err
    pd.testing.assert_frame_equal(pd.read_parquet(out / layout.RESULTS_FILE), before)
    # a folder of foreign files is refused before any work
    foreign = out.parent / "foreign"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("mine")
    assert main([*argv[:3], str(foreign), *argv[4:]]) == 2
    assert "did not write" in capsys.readouterr().err
    assert [p.name for p in foreign.iterdir()] == ["notes.txt"]


# rk4: one simulate() a run; dopri5: the batch in C, where the invalid runs are left out
@pytest.mark.slow
@pytest.mark.parametrize(("integrator", "t_diverged"), [("rk4", 0.001), ("dopri5", 0.0)])
def test_the_python_api_records_diverged_and_invalid_runs_and_writes_nothing_without_out(
        tmp_path, monkeypatch, integrator, t_diverged):
    monkeypatch.chdir(tmp_path)
    grid = {"controller.gamma": {"grid": [10.0, 1e12]}, "controller.a_min": {"grid": [1.0, 2.0]},
            "controller.a_max": {"grid": [10.0, 1.5]}}
    # each axis passes at its extremes with the others at their first value; the one
    # combination a_min = 2 > a_max = 1.5 fails its runs only
    fixed = {"sim.t_end": 0.5, "sim.integrator": integrator}
    results = sweep.run({"base": "paper-linear", "runs": 1, "set": fixed, "axes": grid}, workers=1)
    assert results["run"].tolist() == list(range(8))
    invalid = (results["controller.a_min"] == 2.0) & (results["controller.a_max"] == 1.5)
    assert results["error"][invalid].str.startswith("invalid configuration: controller.a_max").all()
    diverged = (results["controller.gamma"] == 1e12) & ~invalid
    assert results["diverged"].tolist() == diverged.tolist()
    with pytest.raises(DivergenceError, match=rf"t = {t_diverged:g} s"):
        simulate(config.load("paper-linear", ["sim.t_end=0.5", f"sim.integrator={integrator}",
                                              "controller.gamma=1e12"]), "c")
    assert (results["t_diverged"][diverged] == t_diverged).all()
    assert results["t_diverged"][~diverged].isna().all()
    assert results["error"][diverged].str.contains("diverged").all()
    assert results["max_e_seg0"][diverged | invalid].isna().all()
    assert results["max_e_seg0"][~diverged & ~invalid].notna().all()
    status = np.where(invalid, "invalid", np.where(diverged, "diverged", "succeeded"))
    assert results["status"].tolist() == status.tolist()
    assert sweep.succeeded(results).tolist() == (status == "succeeded").tolist()
    assert not sweep.tracked(results).any()  # 0.5 s is too short to converge
    assert not any(tmp_path.iterdir())
