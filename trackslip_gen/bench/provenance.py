"""Where a benchmark was measured: the checkout's commit and the machine, recorded in its
JSON (``"provenance"``) so that the pages rendered from it can name them."""

from __future__ import annotations

import os
import platform
import subprocess
from pathlib import Path


def commit() -> str:
    """The checkout's commit, with "+changes" when the tree differs from it; "unknown"
    outside a git checkout."""
    def git(*args: str) -> str:
        return subprocess.run(["git", *args], capture_output=True, text=True, check=True).stdout.strip()

    try:
        head = git("rev-parse", "HEAD")
        return head + ("+changes" if git("status", "--porcelain", "--untracked-files=no") else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def machine() -> dict:
    """The host's name, CPU model and count, OS, Python, and its load when measured."""
    cpuinfo = Path("/proc/cpuinfo")
    cpu = next((line.split(":", 1)[1].strip() for line in cpuinfo.read_text().splitlines()
                if line.startswith("model name")), "") if cpuinfo.exists() else ""
    return {"node": platform.node(), "cpu": cpu or platform.processor(), "cpus": os.cpu_count(),
            "system": f"{platform.system()} {platform.release()}", "python": platform.python_version(),
            "load_average": list(os.getloadavg()) if hasattr(os, "getloadavg") else None}


def record() -> dict:
    """The ``"provenance"`` entry of a benchmark's JSON (take it before the work starts)."""
    return {"commit": commit(), "machine": machine()}
