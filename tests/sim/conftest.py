"""Session fixtures: the paper scenarios run once on the c backend, and their references; the
backends' agreement."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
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


# CasADi's own evaluation of the same kernels against the generated C (measured up to 3.3e-14
# over tests/sim/test_backends.py's variants, in e4, e5); the generated Python performs the
# C's operations in the C's order, so it gives the same doubles.
CASADI_TO_C = 1e-12


@pytest.fixture(scope="session")
def match_c() -> Callable[[config.Scenario], np.ndarray]:
    """match_c(s): the c run of ``s``, after checking that python gives it bit for bit and
    casadi within `CASADI_TO_C`."""
    def check(s: config.Scenario) -> np.ndarray:
        c = simulate(s, "c").rows
        python = simulate(s, "python").rows
        assert np.array_equal(python, c), f"python differs from c by {np.abs(python - c).max():.3g}"
        assert np.abs(simulate(s, "casadi").rows - c).max() <= CASADI_TO_C
        return c

    return check
