"""A run's files: trajectory.csv, summary.json, written into a directory atomically."""

from __future__ import annotations

import json
import os
import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from trackslip_gen.sim.run import Result, summary

COLUMNS = ("t", "X", "Y", "psi", "omega_L", "omega_R", "X_r", "Y_r", "psi_r",
           "e1", "e2", "e3", "e4", "e5", "a_hat", "a_true", "i", "tau_L", "tau_R", "theta_hat")


def write_trajectory(result: Result, path: Path) -> Path:
    """trajectory.csv: one row per recorded sample, the `COLUMNS`, 17 significant digits."""
    table = np.column_stack([result.column(name) for name in COLUMNS])
    np.savetxt(path, table, fmt="%.17g", delimiter=",", header=",".join(COLUMNS), comments="")
    return path


def write_summary(result: Result, path: Path) -> Path:
    """summary.json: `run.summary` of the result."""
    path.write_text(json.dumps(summary(result), indent=2) + "\n", encoding="utf-8")
    return path


@contextmanager
def staged_directory(out: Path) -> Iterator[Path]:
    """A fresh sibling of ``out`` to write into, renamed to ``out`` when the block succeeds
    (replacing an older ``out``) and removed when it fails: no partial output is left."""
    if out.exists() and not out.is_dir():
        raise FileExistsError(f"--out {out} exists and is not a directory")
    out.parent.mkdir(parents=True, exist_ok=True)
    staging = out.with_name(f".{out.name}.partial-{os.getpid()}")
    shutil.rmtree(staging, ignore_errors=True)
    staging.mkdir()
    try:
        yield staging
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    if out.exists():
        old = out.with_name(f".{out.name}.old-{os.getpid()}")
        os.replace(out, old)
        os.replace(staging, out)
        shutil.rmtree(old)
    else:
        os.replace(staging, out)
