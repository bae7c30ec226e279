"""controller.gamma = 0 (and gamma2 = 0): the non-adaptive baseline, in the continuous loop
and through the MCU API (the sampled loop)."""

from __future__ import annotations

import numpy as np
import pytest

from trackslip_gen.sim import config
from trackslip_gen.sim.run import simulate

SHORT = ["sim.t_end=35", "controller.gamma=0", "controller.gamma2=0"]


@pytest.mark.parametrize("law", ["derived", "corrected"])
@pytest.mark.parametrize("period", ["0", "0.001"])
def test_zero_gains_hold_the_estimates_and_the_slip_step_shows(law, period):
    s = config.load("paper-linear", [*SHORT, f"controller.law={law}", f"controller.period={period}"])
    result = simulate(s, "c")
    assert np.all(result.column("a_hat") == 1.0) and np.all(result.column("theta_hat") == 1.0)
    # without adaptation the slip step at 30 s leaves an error the adaptive loop removes
    late = result.column("t") > 34
    e12 = np.column_stack([result.column("e1"), result.column("e2")])
    assert np.abs(e12[late]).max() > 1e-3
