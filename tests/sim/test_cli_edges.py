"""The edges of ``trackslip simulate`` a new user hits: each one line and exit 2 (or the
documented behaviour), never a traceback, nothing written where it should not be."""

from __future__ import annotations

import json
import os
import stat
import sys

import pytest

from trackslip_gen.cli import main

SHORT = ["--scenario", "paper-linear", "--no-figures", "--quiet"]
SAMPLED = ["--set", "controller.period=0.01"]


def _refused(tmp_path, capsys, arguments: list[str]) -> str:
    out = tmp_path / "run"
    assert main(["simulate", *SHORT, *arguments, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1 and "Traceback" not in err, err
    assert not out.exists()
    return err


@pytest.mark.parametrize(("arguments", "message"), [
    # the period equal to the run: no sample inside the first slip segment (was a ValueError)
    (["--set", "controller.period=80"], "is longer than the slip segment [0, 30] s"),
    # the run would silently end at 60 s
    (["--set", "controller.period=30"], "sim.t_end = 80.0 must be a multiple of controller.period"),
    # a delay longer than the run (was accepted, max|e| = 7e3; 1e6 s failed as "success (0)")
    ([*SAMPLED, "--set", "measurement.delay=1e6"], "measurement.delay must be shorter than sim.t_end"),
    ([*SAMPLED, "--set", "measurement.delay=80"], "measurement.delay must be shorter than sim.t_end"),
    # 2^64 wrapped to a bad a_min through a double
    (["--set", "measurement.seed=18446744073709551616"], "measurement.seed must be an integer in [0, 2**64)"),
    (["--set", "measurement.seed=-1"], "measurement.seed must be an integer in [0, 2**64)"),
])
def test_a_sampling_or_seed_mistake_is_one_line_exit_2(tmp_path, capsys, arguments, message):
    assert message in _refused(tmp_path, capsys, arguments)


def test_the_largest_seed_runs_and_seeds_beyond_a_double_stay_distinct(tmp_path, capsys):
    """The seed reaches the loop's uint64_t generator exactly: 2^53 and 2^53 + 1 (equal as
    doubles) draw different noise, and 2^64 − 1 is accepted."""
    finals = []
    for seed in (2**53, 2**53 + 1, 2**64 - 1):
        out = tmp_path / str(seed)
        assert main(["simulate", *SHORT, "--set", "measurement.velocity=estimated",
                     "--set", "sim.t_end=2", "--set", f"measurement.seed={seed}", "--out", str(out)]) == 0
        finals.append(json.loads((out / "summary.json").read_text())["final"]["a_hat"])
    assert len(set(finals)) == 3


def test_an_output_dt_below_dt_is_raised_to_dt_and_recorded_so(tmp_path):
    """A row is recorded at most once a step: summary.json says output_dt = dt, which is
    what the samples show (was: 0.0001 recorded while the rows came every 0.001 s)."""
    out = tmp_path / "run"
    assert main(["simulate", *SHORT, "--set", "sim.t_end=1", "--set", "sim.output_dt=0.0001",
                 "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["config"]["sim"]["output_dt"] == summary["config"]["sim"]["dt"] == 0.001
    assert summary["samples"] == 1001


def test_a_dangling_symlink_out_is_refused_and_its_target_not_created(tmp_path, capsys):
    link, target = tmp_path / "link", tmp_path / "nowhere" / "dir"
    link.symlink_to(target)
    assert main(["simulate", *SHORT, "--set", "sim.t_end=1", "--out", str(link)]) == 2
    err = capsys.readouterr().err
    assert "is a symlink to" in err and "which does not exist" in err and err.count("\n") == 1
    assert not (tmp_path / "nowhere").exists() and link.is_symlink()


@pytest.mark.parametrize("mask", [0o022, 0o077, 0o002])
def test_outputs_follow_the_users_umask(tmp_path, mask):
    previous = os.umask(mask)
    try:
        out = tmp_path / "run"
        assert main(["simulate", *SHORT, "--set", "sim.t_end=1", "--out", str(out)]) == 0
        bench = tmp_path / "bench.json"
        from trackslip_gen import outputs
        outputs.write_json(bench, {"x": 1})
    finally:
        os.umask(previous)
    assert stat.S_IMODE(out.stat().st_mode) == 0o777 & ~mask
    for path in [*out.iterdir(), bench]:
        assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~mask, path


def test_report_without_matplotlib_says_how_to_get_figures(tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # import matplotlib fails
    derivation = tmp_path / "report.md"
    derivation.write_text("# derivation\n")
    out = tmp_path / "page"
    assert main(["report", "--derivation", str(derivation), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "pip install 'trackslip-gen[sim]'" in err and "Traceback" not in err
    assert not out.exists()


@pytest.mark.parametrize("missing", ["pandas", "pyarrow", "dask.distributed"])
def test_sweep_without_its_extra_names_it(tmp_path, monkeypatch, capsys, missing):
    """An installed [sim] without [sweep]: one line naming the extra (was: No module named
    'pandas')."""
    monkeypatch.setitem(sys.modules, missing, None)
    assert main(["sweep", str(tmp_path / "spec.toml"), "--out", str(tmp_path / "c")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "pip install 'trackslip-gen[sweep]'" in err and missing in err
