"""The corrected design (derive/correction.py), closed on the paper's linear scenario.

The generated Python functions are composed with scipy's RK45 per constant-slip segment
(the harness's loop has no θ̂ state): z = (q, ξ, q_r, â, θ̂), γ2 = 10, θ̂(0) = 1.
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from trackslip_gen import generated
from trackslip_gen.sim import config, profile

GAMMA_2 = 10.0


def test_corrected_design_meets_the_section_4_claims():
    m = generated.python_module()
    s = config.load("paper-linear")
    p = [s.robot.b, s.robot.r, s.robot.m, s.robot.I]
    gains = [*s.controller.k, s.controller.gamma, GAMMA_2]
    eta_r = [s.reference.v_r, s.reference.omega_r]

    def outputs(z, i):
        eta = m.body_velocity(z[3:5], i, p)
        return m.controller_corrected(z[0:3], z[3:5], eta, z[5:8], eta_r, [0.0, 0.0], z[8], z[9],
                                      gains, p)

    def f(_t, z, i):
        tau, a_hat_dot, theta_hat_dot, _ = outputs(z, i)
        return np.concatenate([m.plant_ode(z[0:5], tau, i, p), m.reference_ode(z[5:8], eta_r),
                               [a_hat_dot, theta_hat_dot]])

    z = np.array([*s.initial.q, *s.initial.xi, *s.initial.q_r, s.initial.a_hat, 1.0])
    ends = {}
    for seg in profile.segments(s.slip, s.sim.t_end):
        i = seg.slip(seg.t0)
        assert seg.slip_rate(seg.t0) == 0.0  # a step profile: constant slip per segment
        z = solve_ivp(f, (seg.t0, seg.t1), z, args=(i,), rtol=1e-9, atol=1e-9).y[:, -1]
        ends[seg.t1] = (np.max(np.abs(outputs(z, i)[3])), z[8])
    assert ends[30.0][0] < 1e-3
    assert ends[60.0][1] == pytest.approx(4 / 3, rel=5e-3)
    assert ends[80.0][1] == pytest.approx(1.0, rel=5e-3)
