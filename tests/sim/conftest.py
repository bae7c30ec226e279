"""Session fixtures: the paper scenarios run once on the c backend, and their references."""

from __future__ import annotations

import pytest

from trackslip_gen.sim import config
from trackslip_gen.sim.run import Result, simulate

PAPER = ("paper-linear", "paper-circular")


@pytest.fixture(scope="session")
def paper_runs() -> dict[str, Result]:
    """80 s of each paper scenario, default options, c backend."""
    return {name: simulate(config.load(name), "c") for name in PAPER}


@pytest.fixture(scope="session")
def cvodes_runs() -> dict[str, Result]:
    """The same, integrated by CVODES at rtol = atol = 1e-12 (casadi backend)."""
    overrides = ["sim.integrator=cvodes", "sim.rtol=1e-12", "sim.atol=1e-12"]
    return {name: simulate(config.load(name, overrides), "casadi") for name in PAPER}
