"""Issue 8: a wheel built from the repository works from any directory, as a real package.

The wheel is installed into a fresh virtual environment and every writing command runs
from a temporary directory outside the repository; the installed tree must not change
(byte code is not written, ``PYTHONDONTWRITEBYTECODE=1``: pip compiled it at install).
This test installs the dependencies from the package index (or pip's cache), so it takes a
minute; ``TRACKSLIP_SKIP_WHEEL_TEST=1`` skips it locally, CI always runs it.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

from trackslip_gen import layout

REPO = Path(__file__).resolve().parents[1]

pytestmark = [pytest.mark.skipif(os.environ.get("TRACKSLIP_SKIP_WHEEL_TEST") == "1",
                                 reason="TRACKSLIP_SKIP_WHEEL_TEST=1"), pytest.mark.slow]


def _run(command: list[str], cwd: Path, env: dict[str, str] | None = None) -> str:
    done = subprocess.run(command, cwd=cwd, env=env, capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, f"{' '.join(command)} exited {done.returncode}:\n{done.stderr[-3000:]}"
    return done.stdout


def _snapshot(root: Path) -> dict[str, tuple[int, int]]:
    return {str(p.relative_to(root)): (p.stat().st_size, p.stat().st_mtime_ns)
            for p in root.rglob("*") if p.is_file()}


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> tuple[Path, Path]:
    """(bin directory, site-packages) of a fresh venv with the wheel and its [sim] extra."""
    root = tmp_path_factory.mktemp("wheel")
    source = root / "source"  # a copy: setuptools' build/ in the checkout could feed stale files
    listed = _run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"], REPO)
    for name in filter(None, listed.split("\0")):
        if (REPO / name).is_file():
            (source / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(REPO / name, source / name)
    _run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w", str(root / "dist"), str(source)],
         root)
    (wheel,) = (root / "dist").glob("trackslip_gen-*.whl")
    _run([sys.executable, "-m", "venv", str(root / "venv")], root)
    bin_dir = root / "venv" / "bin"
    _run([str(bin_dir / "python"), "-m", "pip", "install", "-q", f"{wheel}[sim]"], root)
    where = "import sysconfig; print(sysconfig.get_paths()['purelib'])"
    purelib = _run([str(bin_dir / "python"), "-c", where], root).strip()
    return bin_dir, Path(purelib)


def test_the_installed_package_works_outside_the_repository(installed, tmp_path):
    bin_dir, site = installed
    work = tmp_path / "work"
    work.mkdir()
    env = {**os.environ, "PYTHONDONTWRITEBYTECODE": "1", "TRACKSLIP_CACHE_DIR": str(tmp_path / "cache"),
           "MPLCONFIGDIR": str(tmp_path / "mpl"), "PATH": f"{bin_dir}{os.pathsep}{os.environ['PATH']}"}
    env.pop("PYTHONPATH", None)
    trackslip = str(bin_dir / "trackslip")
    before = _snapshot(site)
    assert (site / "trackslip_gen" / "derive" / "expected.json").is_file()
    assert not (site / "derive").exists(), "a top-level package named derive was installed"

    _run([trackslip, "simulate", "--scenario", "paper-linear", "--backend", "c",
          "--set", "sim.t_end=5", "--out", "run-c"], work, env)
    _run([trackslip, "simulate", "--scenario", "paper-circular", "--backend", "python",
          "--set", "sim.t_end=1", "--no-figures"], work, env)
    _run([trackslip, "generate", "--out", "gen"], work, env)
    _run([trackslip, "derive", "--out", "audit"], work, env)
    _run([trackslip, "report", "--out", "page"], work, env)
    _run([str(bin_dir / "python"), "-c", "from trackslip_gen.generated.python import trackslip_model; "
          "trackslip_model.reference_ode([0, 0, 0], [0.5, 0.1])"], work, env)

    assert (work / "run-c" / "errors.png").is_file() and (work / "run-c" / "summary.json").is_file()
    assert (work / "build" / "sim" / "paper-circular" / "trajectory.csv").is_file()
    assert (work / "audit" / "report.md").is_file() and (work / "page" / "README.md").is_file()
    for target in layout.CODE_TARGETS:  # the installed package regenerates the committed code
        for path in target.directory(REPO / layout.GENERATED_OUT).iterdir():
            if path.is_file():
                assert (target.directory(work / "gen") / path.name).read_bytes() == path.read_bytes(), path
    assert _snapshot(site) == before, "a command wrote into site-packages"
    assert Path(sysconfig.get_paths()["purelib"]) != site  # the test's own venv was not used
