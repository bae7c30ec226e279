"""The skid filter's estimator API (skid_est/trackslip_est, derive/skid_estimator.py) on the
host: its own checks (both slip factors > 0, the encoder speeds' deviation), each call
against its generated kernel, two slips out, bad input refused with the estimator untouched,
and the standstill freeze of the held set (theta_L, theta_R, x_0)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from api_host import CODES, snapshot

P = (0.65, 0.35, 0.8, 0.0608)
Q_NOISE = (1e-6, 1e-6, 1e-6, 1e-3, 1e-3, 1e-4, 1e-8)
SIGMA_GYRO, SIGMA_POSE, SIGMA_XI = 0.005, (0.01, 0.01, 0.01), 1.0
S0 = (0.1, -0.9, 0.4, 0.8, 0.9, -0.02, 0.001)  # X, Y, psi, theta_L, theta_R, x_0, b_g
P0 = tuple(v if r == c else 1e-5 * (r + c) for r in range(7) for c in range(r, 7)
           for v in [0.01 * (1 + r)])
XI, DT = (1.2, 1.5), 1e-3
HELD = (3, 4, 5)  # theta_L, theta_R, x_0: what pose fixes cannot tell standing still


def _args(**changes):
    return {"p": P, "q": Q_NOISE, "sigma_gyro": SIGMA_GYRO, "sigma_pose": SIGMA_POSE, "s0": S0,
            "P0": P0, "sigma_xi": SIGMA_XI, **changes}


def ready(api):
    rc, est = api.est_init(**_args())
    assert rc == CODES["OK"] == est.status
    return est


def state(api, est) -> tuple[np.ndarray, np.ndarray]:
    return np.array(est.state.s[:], dtype=api.dtype), np.array(est.state.P[:], dtype=api.dtype)


@pytest.mark.parametrize("changes, code", [
    ({"s0": (*S0[:3], 0.0, *S0[4:])}, "E_EST_STATE"),  # theta_L
    ({"s0": (*S0[:4], -0.5, *S0[5:])}, "E_EST_STATE"),  # theta_R
    ({"sigma_xi": 0.0}, "E_SIGMA"),
    ({"sigma_xi": math.nan}, "E_SIGMA"),
    ({"q": (*Q_NOISE[:5], -1e-4, Q_NOISE[6])}, "E_EST_Q"),  # x_0's
    ({"P0": (*P0[:25], 0.0, *P0[26:])}, "E_EST_P"),  # x_0's variance
])
def test_init_rejects_each_invalid_value(skid_api, changes, code):
    rc, est = skid_api.est_init(**_args(**changes))
    assert rc == CODES[code] == est.status and est.magic == 0


def test_a_negative_icr_offset_is_a_state(skid_api):
    """x_0 may have either sign (the ICR behind the body's origin): only the slip factors
    must be positive."""
    rc, _ = skid_api.est_init(**_args(s0=(*S0[:5], -0.3, S0[6])))
    assert rc == CODES["OK"]


def test_each_call_is_its_kernel(skid_api):
    """The API hands each skid kernel its state, inputs and configuration (sigma_xi to the
    gyro update), and its output's two slips."""
    api = skid_api
    est, k = ready(api), api.estimator
    s, P_ = state(api, est)
    assert api.dll.trackslip_est_predict(est, api.array(XI), DT) == CODES["OK"]
    s, P_ = k["predict"](s, P_, np.array(XI), DT, np.array(Q_NOISE), np.array(P))
    assert np.array_equal(state(api, est)[0], s) and np.array_equal(state(api, est)[1], P_)
    assert api.dll.trackslip_est_update_gyro(est, api.array(XI), 0.31) == CODES["OK"]
    s, P_ = k["update_gyro"](s, P_, np.array(XI), 0.31, SIGMA_GYRO, SIGMA_XI, np.array(P))
    assert np.array_equal(state(api, est)[0], s) and np.array_equal(state(api, est)[1], P_)
    z = (0.11, -0.91, 0.41)
    assert api.dll.trackslip_est_update_pose(est, api.array(z), 7) == CODES["OK"]
    s, P_ = k["update_pose"](s, P_, np.array(z), np.array(SIGMA_POSE))
    assert np.array_equal(state(api, est)[0], s) and np.array_equal(state(api, est)[1], P_)
    rc, q, eta, a = api.est_output(est, XI)
    q_k, eta_k, a_k = k["output"](s, np.array(XI), np.array(P))
    assert rc == CODES["OK"] and np.array_equal(q, q_k) and np.array_equal(eta, eta_k)
    assert np.array_equal(a, a_k) and a.shape == (2,)
    np.testing.assert_allclose(a, 1 / s[3:5], rtol=1e-6)  # a = 1/theta, left then right


@pytest.mark.parametrize("bad, code", [
    (lambda api, est: api.dll.trackslip_est_predict(est, api.array([math.nan, 1.0]), DT), "E_XI"),
    (lambda api, est: api.dll.trackslip_est_update_gyro(est, api.array(XI), math.inf), "E_GYRO"),
    (lambda api, est: api.dll.trackslip_est_update_pose(est, api.array([0.1, math.nan, 0.4]), 9), "E_FIX"),
])
def test_bad_input_is_rejected_and_the_estimator_untouched(skid_api, bad, code):
    est = ready(skid_api)
    est.status = CODES[code]  # the only field a rejected call writes
    before = snapshot(est)
    assert bad(skid_api, est) == CODES[code]
    assert snapshot(est) == before


def test_standing_still_the_held_set_keeps_its_estimates(skid_api):
    """Below xi_still the slip factors and x_0 keep their values and their covariances among
    themselves; their covariances with the pose and the bias are zero; moving, they learn."""
    api = skid_api
    est, moving = ready(api), ready(api)
    still, late = api.EstLate(), api.EstLate()
    assert api.dll.trackslip_est_late_init(still, 0.05) == CODES["OK"]
    assert api.dll.trackslip_est_late_init(late, 0.05) == CODES["OK"]
    upper = [(r, c) for r in range(7) for c in range(r, 7)]
    kept = [k for k, (r, c) in enumerate(upper) if r in HELD and c in HELD]
    cross = [k for k, (r, c) in enumerate(upper) if (r in HELD) != (c in HELD)]
    s, P_ = state(api, est)
    slow, fast = api.array((0.01, -0.02)), api.array(XI)
    for n in range(1, 20):
        assert api.dll.trackslip_est_late_period(est, still, slow, DT, slow, 0.2, n) == CODES["OK"]
        assert api.dll.trackslip_est_late_period(moving, late, fast, DT, fast, 0.2, n) == CODES["OK"]
    s_still, P_still = state(api, est)
    assert all(s_still[j] == s[j] for j in HELD) and all(P_still[k] == P_[k] for k in kept)
    assert all(P_still[k] == 0 for k in cross)
    assert not np.array_equal(state(api, moving)[0][list(HELD)], s[list(HELD)])
