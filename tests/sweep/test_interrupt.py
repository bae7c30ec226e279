"""SIGTERM mid-campaign: exit 143, one line, the written batches kept; the rerun resumes."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd

BIN = Path(sys.executable).parent
SPEC = """\
base = "paper-linear"
runs = 96
seed = 5
[set]
"sim.t_end" = 80.0
[axes]
"slip.level" = { uniform = [0.0, 0.4] }
"""


def test_a_terminated_campaign_keeps_its_batches_and_resumes(tmp_path):
    (tmp_path / "spec.toml").write_text(SPEC, encoding="utf-8")
    out = tmp_path / "campaign"
    argv = [str(BIN / "trackslip"), "sweep", str(tmp_path / "spec.toml"), "--out", str(out),
            "--batch", "2", "--workers", "1", "--quiet", "--no-figures"]
    sweep = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    batches = out / "batches"
    deadline = time.monotonic() + 120
    while not (batches.is_dir() and any(p.suffix == ".parquet" for p in batches.iterdir())):
        assert time.monotonic() < deadline and sweep.poll() is None, "no batch was written"
        time.sleep(0.02)
    sweep.send_signal(signal.SIGTERM)
    _, stderr = sweep.communicate(timeout=120)
    assert sweep.returncode == 128 + signal.SIGTERM, stderr
    assert stderr.count("\n") == 1 and "rerun with the same --out to resume" in stderr
    kept = sorted(p.name for p in batches.iterdir())
    assert 1 <= len(kept) < 48 and not (out / "results.parquet").exists()
    done = subprocess.run(argv, capture_output=True, text=True, timeout=300, check=False)
    assert done.returncode == 0, done.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["batches_resumed"] == len(kept) and summary["runs_computed"] == 96 - 2 * len(kept)
    assert pd.read_parquet(out / "results.parquet")["run"].tolist() == list(range(96))
