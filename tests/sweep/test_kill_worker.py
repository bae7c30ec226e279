"""The issue's "must show": a scheduler and two workers on 127.0.0.1, a campaign through
``--scheduler``, one worker killed by its PID mid-campaign: every run is in the results
exactly once (Dask reruns the lost batch; the batch files are written once each)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

BIN = Path(sys.executable).parent
SPEC = """\
base = "paper-linear"
runs = 60
seed = 3
[set]
"sim.t_end" = 40.0
[axes]
"plant.m" = { uniform = [0.64, 0.96] }
"""


def _wait(condition, timeout: float, what: str) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.05)


@pytest.fixture
def cluster(tmp_path):
    """A scheduler and two single-threaded workers (no nanny: the PID is the worker's)."""
    dask = BIN / "dask"
    if not dask.is_file():
        pytest.skip("the dask command is not installed")
    info = tmp_path / "scheduler.json"
    logs = open(tmp_path / "cluster.log", "w")
    started = [subprocess.Popen([str(dask), "scheduler", "--host", "127.0.0.1", "--port", "0",
                                 "--no-dashboard", "--scheduler-file", str(info)],
                                stdout=logs, stderr=subprocess.STDOUT)]
    try:
        _wait(info.is_file, 60, "the scheduler")
        address = json.loads(info.read_text())["address"]
        for _ in range(2):
            started.append(subprocess.Popen(
                [str(dask), "worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard",
                 "--host", "127.0.0.1"], stdout=logs, stderr=subprocess.STDOUT))
        from dask.distributed import Client

        with Client(address, timeout="30s") as client:
            client.wait_for_workers(2, timeout=60)
        yield address, started[1:]
    finally:
        for process in reversed(started):
            if process.poll() is None:
                process.terminate()
        for process in started:
            try:
                process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                process.kill()
        logs.close()


@pytest.mark.slow
def test_a_worker_killed_mid_campaign_loses_no_run_and_duplicates_none(cluster, tmp_path):
    address, workers = cluster
    (tmp_path / "spec.toml").write_text(SPEC, encoding="utf-8")
    out = tmp_path / "campaign"
    sweep = subprocess.Popen([str(BIN / "trackslip"), "sweep", str(tmp_path / "spec.toml"),
                              "--out", str(out), "--scheduler", address, "--batch", "4", "--quiet"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    batches = out / "batches"
    _wait(lambda: batches.is_dir() and any(p.suffix == ".parquet" for p in batches.iterdir()),
          120, "the first batch")
    written = sum(1 for p in batches.iterdir() if p.suffix == ".parquet")
    os.kill(workers[0].pid, signal.SIGKILL)
    assert workers[0].wait(timeout=30) == -signal.SIGKILL
    _, stderr = sweep.communicate(timeout=300)
    assert sweep.returncode == 0, stderr
    assert written < 15, "the campaign ended before the worker was killed"
    print(f"killed a worker after {written} of 15 batches")
    results = pd.read_parquet(out / "results.parquet")
    assert results["run"].tolist() == list(range(60))
    assert sorted(p.name for p in batches.iterdir()) == [f"batch-{b:05d}.parquet" for b in range(15)]
    rows = pd.concat([pd.read_parquet(p) for p in sorted(batches.iterdir())])
    assert sorted(rows["run"]) == list(range(60))
    assert not results["diverged"].any() and (results["error"] == "").all()
    assert json.loads((out / "summary.json").read_text())["workers"] == 2
