"""The edges of ``trackslip sweep`` a new user hits: Ctrl-C at the terminal, the sockets it
opens, counts that add up, a campaign too large to run, a scheduler that is not there, too
many workers. Each checked on the real command (LocalCluster processes, Dask, the C driver)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import psutil
import pytest

from trackslip_gen.cli import main
from trackslip_gen.sweep import campaign
from trackslip_gen.sweep import spec as sweep_spec

BIN = Path(sys.executable).parent
SLOW = """\
base = "paper-linear"
runs = 96
seed = 5
[set]
"sim.t_end" = 80.0
[axes]
"slip.level" = { uniform = [0.0, 0.4] }
"""


def _argv(spec: Path, out: Path, *extra: str) -> list[str]:
    return [str(BIN / "trackslip"), "sweep", str(spec), "--out", str(out), "--batch", "2",
            "--quiet", "--no-figures", *extra]


def _first_batch(sweep: subprocess.Popen, out: Path) -> None:
    batches, deadline = out / "batches", time.monotonic() + 120
    while not (batches.is_dir() and any(p.suffix == ".parquet" for p in batches.iterdir())):
        assert time.monotonic() < deadline and sweep.poll() is None, "no batch was written"
        time.sleep(0.02)


def _listening(pid: int) -> set[str]:
    """The addresses the process ``pid`` and its descendants listen on."""
    process = psutil.Process(pid)
    found = set()
    for p in [process, *process.children(recursive=True)]:
        try:
            found |= {c.laddr.ip for c in p.net_connections(kind="inet") if c.status == psutil.CONN_LISTEN}
        except psutil.NoSuchProcess:
            continue
    return found


@pytest.mark.slow
@pytest.mark.parametrize(("signum", "group"), [(signal.SIGINT, True), (signal.SIGTERM, False)])
def test_an_interrupt_is_one_line_and_the_rerun_equals_an_uninterrupted_run(tmp_path, signum, group):
    """Ctrl-C as a terminal sends it, SIGINT to the whole process group (the workers receive
    it too; before: 67-81 lines of their tracebacks), and SIGTERM to the command: one line,
    exit 128 + the signal, the written batches kept, and the rerun resumes to the results of
    an uninterrupted run. The listening sockets, read while it runs, are all on the loopback
    interface (before: the dashboard on 0.0.0.0)."""
    spec = tmp_path / "spec.toml"
    spec.write_text(SLOW, encoding="utf-8")
    out = tmp_path / "interrupted"
    sweep = subprocess.Popen(_argv(spec, out), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True, start_new_session=True)  # its own group, as a terminal's job
    try:
        _first_batch(sweep, out)
        addresses = _listening(sweep.pid)
    finally:
        if group:
            os.killpg(sweep.pid, signum)
        else:
            sweep.send_signal(signum)
    _, stderr = sweep.communicate(timeout=120)
    assert sweep.returncode == 128 + signum, stderr
    assert stderr.count("\n") == 1 and "Traceback" not in stderr, stderr
    assert "rerun with the same --out to resume" in stderr
    assert addresses and addresses <= {"127.0.0.1"}, addresses
    assert (out / "dask.log").is_file()  # Dask's own words went here
    kept = len(list((out / "batches").glob("*.parquet")))
    assert 1 <= kept < 48 and not (out / "results.parquet").exists()
    resumed = subprocess.run(_argv(spec, out), capture_output=True, text=True, timeout=300, check=False)
    assert resumed.returncode == 0 and resumed.stderr == "", resumed.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["batches_resumed"] == kept and summary["runs_computed"] == 96 - 2 * kept
    whole = subprocess.run(_argv(spec, tmp_path / "whole"), capture_output=True, text=True,
                           timeout=300, check=False)
    assert whole.returncode == 0, whole.stderr
    pd.testing.assert_frame_equal(pd.read_parquet(out / "results.parquet"),
                                  pd.read_parquet(tmp_path / "whole" / "results.parquet"))


MIXED = {
    "base": "paper-linear", "runs": 2, "seed": 3,
    "set": {"sim.integrator": "dopri5", "sim.rtol": 1e-8, "sim.atol": 1e-8, "sim.t_end": 30.0},
    # gamma = 1e12 diverges (the step size collapses); a_min = 2 with a_max = 1.5 is invalid
    # only together (each passes the spec's check at its extremes); the rest tracks by 30 s
    "axes": {"controller.gamma": {"grid": [10.0, 1e12]}, "controller.a_min": {"grid": [1.0, 2.0]},
             "controller.a_max": {"grid": [10.0, 1.5]}, "slip.level": {"uniform": [0.0, 0.3]}},
}


@pytest.mark.slow
def test_the_counts_add_up_to_the_runs_in_the_line_the_summary_and_the_report(tmp_path, capsys):
    """Before: '16 runs … 0 succeeded, 6 diverged, 10 failed' (failed counted the diverged,
    the normal runs were nowhere)."""
    spec = tmp_path / "spec.toml"
    spec.write_text("\n".join([f"base = {json.dumps(MIXED['base'])}", f"runs = {MIXED['runs']}",
                               f"seed = {MIXED['seed']}", "[set]",
                               *(f'"{k}" = {v!r}' for k, v in MIXED["set"].items()), "[axes]",
                               *(f'"{k}" = {{ {d} = {json.dumps(v)} }}'
                                 for k, a in MIXED["axes"].items() for d, v in a.items())]),
                    encoding="utf-8")
    out = tmp_path / "campaign"
    assert main(["sweep", str(spec), "--out", str(out), "--quiet", "--no-figures"]) == 0
    line = capsys.readouterr().out.splitlines()[0]
    results = pd.read_parquet(out / "results.parquet")
    invalid = (results["controller.a_min"] == 2.0) & (results["controller.a_max"] == 1.5)
    diverged = (results["controller.gamma"] == 1e12) & ~invalid
    expected = {"succeeded": int((~invalid & ~diverged).sum()), "diverged": int(diverged.sum()),
                "invalid": int(invalid.sum()), "failed": 0}
    assert expected == {"succeeded": 6, "diverged": 6, "invalid": 4, "failed": 0}
    summary = json.loads((out / "summary.json").read_text())
    assert {k: summary[k] for k in expected} == expected and summary["runs"] == 16
    assert summary["tracked"] == 6  # every run that succeeded met max|e| < 1e-3 at 30 s
    assert "16 runs" in line and "6 succeeded, 6 diverged, 4 invalid, 0 failed; 6 tracked" in line
    assert "| 16 | 16 | 2 |" in (out / "report.md").read_text()
    assert (out / "report.md").read_text().count("| 6 | 6 | 4 | 0 | 6 |") == 1


def test_a_billion_runs_are_refused_before_any_work_with_the_estimated_time(tmp_path, capsys):
    """Before: the client grew to the machine's 24 GB and was killed (exit 137, no message)."""
    spec = tmp_path / "spec.toml"
    spec.write_text('base = "paper-linear"\nruns = 1000000000\n[set]\n"sim.t_end" = 2.0\n'
                    '[axes]\n"controller.law" = { choice = ["derived", "corrected"] }\n'
                    '"slip.level" = { uniform = [0.0, 0.4] }\n', encoding="utf-8")
    start = time.perf_counter()
    assert main(["sweep", str(spec), "--out", str(tmp_path / "c"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "1e+09 runs, more than --max-runs 1e+07" in err
    assert " days on " in err or " hours on " in err
    assert not (tmp_path / "c").exists()
    assert time.perf_counter() - start < 60  # not one sample of a billion was drawn (a sanity bound)


def test_an_unreachable_scheduler_is_one_line_exit_2_and_no_folder(tmp_path, capsys):
    """Before: it waited 30 s and left a half-made output folder."""
    spec = tmp_path / "spec.toml"
    spec.write_text(SLOW, encoding="utf-8")
    assert main(["sweep", str(spec), "--out", str(tmp_path / "c"), "--scheduler", "tcp://127.0.0.1:1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "cannot reach the Dask scheduler at tcp://127.0.0.1:1" in err
    assert not (tmp_path / "c").exists()


@pytest.mark.slow
@pytest.mark.skipif((os.cpu_count() or 1) >= 64, reason="needs fewer than 64 cores")
def test_too_many_workers_are_clamped_with_a_notice(tmp_path):
    """Before: --workers 64 on 2 cores printed 61 lines of CommClosedError tracebacks."""
    spec = tmp_path / "spec.toml"
    spec.write_text(SLOW.replace("runs = 96", "runs = 4").replace("80.0", "1.0"), encoding="utf-8")
    done = subprocess.run(_argv(spec, tmp_path / "c", "--workers", "64"), capture_output=True,
                          text=True, timeout=300, check=False)
    assert done.returncode == 0, done.stderr
    assert done.stderr == f"notice: --workers 64 clamped to the {os.cpu_count()} cores of this machine\n"
    assert json.loads((tmp_path / "c" / "summary.json").read_text())["workers"] == os.cpu_count()


MEMORY = """\
import json, sys
from pathlib import Path
from dask.distributed import Client, LocalCluster
from trackslip_gen.sweep import campaign, metrics, spec

def fake_runs(base, runs, backend, fixed=()):  # the client's side is measured, not the runs
    return [{"status": "succeeded", "diverged": False, "t_diverged": float("nan"),
             "peak_abs_tau": 1.0, "a_hat_seg0": 1.0, "a_true_seg0": 1.0, "max_e_seg0": 1e-4,
             "error": ""} for _ in runs]

metrics.of_runs = fake_runs
campaign.client = lambda scheduler, workers, dashboard=False: (
    Client(LocalCluster(n_workers=1, processes=False, dashboard_address="127.0.0.1:0")), None)
s = spec.read({"base": "paper-linear", "runs": int(sys.argv[2]), "seed": 1,
               "set": {"sim.t_end": 1.0},
               "axes": {"slip.level": {"uniform": [0.0, 0.4]},
                        "controller.law": {"choice": ["derived", "corrected"]}}})
summary = campaign.execute(s, Path(sys.argv[1]), batch=10000)
print(json.dumps({"peak_rss_mb": campaign.peak_rss_mb(),
                  "succeeded": summary["succeeded"], "tracked": summary["tracked"]}))
"""


@pytest.mark.slow
def test_a_million_runs_keep_the_clients_memory_under_a_gigabyte(tmp_path):
    """The client's side of a 10^6-run campaign (the runs themselves replaced by a constant
    row, the workers threads of the same process, so the figure bounds the client from
    above): its peak RSS by the process's own accounting (before: a 10^8 grid reached
    5.6 GB in 30 s). `make bench-sweep` measures a real 10^6-run campaign the same way."""
    script = tmp_path / "memory.py"
    script.write_text(MEMORY, encoding="utf-8")
    done = subprocess.run([sys.executable, str(script), str(tmp_path / "c"), "1000000"],
                          capture_output=True, text=True, timeout=600, check=False)
    assert done.returncode == 0, done.stderr[-2000:]
    measured = json.loads(done.stdout.splitlines()[-1])
    assert measured["succeeded"] == measured["tracked"] == 10**6
    assert measured["peak_rss_mb"] < 1024, measured
    assert len(pd.read_parquet(tmp_path / "c" / "results.parquet", columns=["run"])) == 10**6


@pytest.mark.slow
def test_the_batch_size_is_measured_for_a_new_campaign_and_recorded_for_a_rerun(tmp_path, capsys,
                                                                                 monkeypatch):
    """Without --batch: about 0.5 s of runs a task (at least 20 tasks a worker), and a rerun
    into the folder takes the size it was made with (a measured size may differ each time)."""
    spec = tmp_path / "spec.toml"
    spec.write_text(SLOW.replace("runs = 96", "runs = 6").replace("80.0", "1.0"), encoding="utf-8")
    out = tmp_path / "c"
    assert main(["sweep", str(spec), "--out", str(out), "--batch", "4", "--quiet", "--no-figures"]) == 0
    assert main(["sweep", str(spec), "--out", str(out), "--quiet", "--no-figures"]) == 0
    assert "all 2 batches were written before" in capsys.readouterr().out
    s = sweep_spec.read(spec)
    for workers in (1, 2):
        size = campaign.batch_size(s, "c", workers)
        assert campaign.MIN_BATCH <= size <= max(campaign.MIN_BATCH, s.total / (20 * workers))
    big = sweep_spec.read({"base": "paper-linear", "runs": 10**6, "set": {"sim.t_end": 1.0},
                           "axes": {"slip.level": {"uniform": [0.0, 0.4]}}})
    for cost, size in ((1e-3, 500), (1e-7, campaign.MAX_BATCH), (10.0, campaign.MIN_BATCH)):
        monkeypatch.setattr(campaign, "calibrate", lambda *_, cost=cost: cost)
        assert campaign.batch_size(big, "c", 2) == size
