"""The simulation stands on the committed generated code: importing or running it loads
neither SymPy, nor CasADi, nor the derived model (each case in a fresh interpreter)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

HEAVY = ("sympy", "casadi", "trackslip_gen.derive.model", "trackslip_gen.functions")
REPORT = "import json, sys; print(json.dumps(sorted(m for m in {heavy!r} if m in sys.modules)))"


def _loaded(code: str, cwd: Path) -> list[str]:
    """Which of HEAVY the fresh interpreter holds after running ``code``."""
    script = f"{code}\n{REPORT.format(heavy=HEAVY)}"
    done = subprocess.run([sys.executable, "-c", script], cwd=cwd, capture_output=True, text=True,
                          timeout=300, check=False)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.splitlines()[-1])


@pytest.mark.slow
@pytest.mark.parametrize("module", ["trackslip_gen.sim.run", "trackslip_gen.cli", "trackslip_gen.layout",
                                    "trackslip_gen.sweep.campaign", "trackslip_gen.sweep.report"])
def test_importing_the_simulation_loads_no_derivation(module, tmp_path):
    assert _loaded(f"import {module}", tmp_path) == []


@pytest.mark.parametrize("backend", ["c", "c_f32", "python"])
def test_simulating_on_generated_code_loads_no_derivation(backend, tmp_path):
    run = ("from trackslip_gen.cli import main\n"
           f"assert main(['simulate', '--scenario', 'paper-linear', '--backend', {backend!r}, "
           "'--set', 'sim.t_end=0.01', '--no-figures', '--quiet', '--out', 'run']) == 0")
    assert _loaded(run, tmp_path) == []
    assert (tmp_path / "run" / "summary.json").is_file()
