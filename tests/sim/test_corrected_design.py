"""The corrected design (derive/correction.py) in the harness: `controller.law=corrected`."""

import numpy as np
import pytest

from trackslip_gen.report.page import outcome
from trackslip_gen.sim import config
from trackslip_gen.sim.run import simulate


@pytest.mark.parametrize("name", ["paper-linear", "paper-circular"])
def test_corrected_design_meets_the_section_4_claims(name):
    result = simulate(config.load(name, ["controller.law=corrected"]), "c")
    assert outcome(result)["ok"]
    theta_hat = result.column("theta_hat")
    # With the default γ2 = 0.1 the estimate of 1 − i adapts but keeps its sign (with
    # γ2 = 10 it turns negative on the circle early on: the proof allows it, the torque peaks).
    assert theta_hat[0] == 1.0 and np.ptp(theta_hat) > 0.1 and np.all(theta_hat > 0)


def test_corrected_design_agrees_across_backends():
    s = config.load("paper-circular", ["controller.law=corrected", "sim.t_end=1"])
    c, python, casadi = (simulate(s, b).rows for b in ("c", "python", "casadi"))
    assert np.abs(c - python).max() <= 1e-9 and np.abs(c - casadi).max() <= 1e-9


def test_the_paper_design_keeps_theta_hat_constant():
    result = simulate(config.load("paper-linear", ["sim.t_end=1"]), "c")
    assert np.all(result.column("theta_hat") == 1.0)
