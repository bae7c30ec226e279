"""The estimator's late-fix and standstill layer (trackslip_est_late) on the host.

A fix applied late at its stamp must give the filter the state it would have had with the
fix on time (the periods since re-run: the same arithmetic, so the same bits); a stamp
the buffer does not hold is refused with the estimator untouched; standing still, theta
and its variance do not move and its covariances are zero.
"""

from __future__ import annotations

import ctypes

import numpy as np
import pytest
from api_host import CODES, LATE_N, snapshot

P = (0.65, 0.35, 0.8, 0.0608)
Q_NOISE = (1e-6, 1e-6, 1e-6, 1e-4, 1e-8)
S0 = (0.0, 1.0, 0.5, 1.0, 0.0)
P0 = tuple(0.04 if r == c == 3 else (1e-4 if r == c else 0.0) for r in range(5) for c in range(r, 5))
DT = 1e-3
THETA, THETA_P = 3, 12  # theta's index in s, its variance's among P's upper entries
THETA_CROSS = (3, 7, 10, 13)


def _filter(api, xi_still=0.0):
    rc, est = api.est_init(P, Q_NOISE, 0.005, (0.01, 0.01, 0.01), S0, P0)
    assert rc == CODES["OK"]
    late = api.EstLate()
    assert api.dll.trackslip_est_late_init(late, xi_still) == CODES["OK"]
    return est, late


def _xi(n: int) -> tuple[float, float]:
    """Wheel speeds of a robot turning left (ω_R > ω_L), varying a little."""
    return (1.0 + 0.1 * np.sin(0.01 * n), 1.6 + 0.1 * np.cos(0.013 * n))


def _period(api, est, late, n: int) -> int:
    xi, xi_before = _xi(n), _xi(n - 1)
    return api.dll.trackslip_est_late_period(est, late, api.array(xi_before), DT if n else 0.0,
                                             api.array(xi), 0.4 + 0.001 * n, n)


def _fix(n: int) -> tuple[float, float, float]:
    return (0.02 * n * DT * 100, 1.0 + 0.001 * n, 0.5 + 0.0004 * n)


def test_a_late_fix_gives_the_state_of_the_fix_on_time(api):
    on_time, late_on_time = _filter(api)
    late, buffer = _filter(api)
    stamp, now = 30, 90  # the fix taken at period 30 arrives at period 90
    for n in range(now + 1):
        assert _period(api, on_time, late_on_time, n) == CODES["OK"]
        if n == stamp:
            assert api.dll.trackslip_est_late_fix(on_time, late_on_time, api.array(_fix(stamp)), stamp) == 0
        assert _period(api, late, buffer, n) == CODES["OK"]
    assert snapshot(late.state) != snapshot(on_time.state)  # the fix matters
    assert api.dll.trackslip_est_late_fix(late, buffer, api.array(_fix(stamp)), stamp) == CODES["OK"]
    assert snapshot(late.state) == snapshot(on_time.state)
    assert late.stamp == stamp and late.has_fix == 1


def test_a_stamp_the_buffer_does_not_hold_is_refused_untouched(api):
    est, late = _filter(api)
    for n in range(LATE_N + 10):
        assert _period(api, est, late, n) == CODES["OK"]
    before, kept = snapshot(est), snapshot(late)
    for stamp in (5, LATE_N + 10, 2**31):  # too old, not yet, never
        assert api.dll.trackslip_est_late_fix(est, late, api.array(_fix(5)), stamp) == CODES["E_FIX_STAMP"]
        assert est.status == CODES["E_FIX_STAMP"]
        est.status = CODES["OK"]
        assert snapshot(est) == before and snapshot(late) == kept
    oldest = LATE_N + 10 - LATE_N
    assert api.dll.trackslip_est_late_fix(est, late, api.array(_fix(oldest)), oldest) == CODES["OK"]
    # a period must be newer than the last one
    assert api.dll.trackslip_est_late_period(est, late, api.array((1.0, 1.0)), DT, api.array((1.0, 1.0)),
                                             0.0, 3) == CODES["E_FIX_STAMP"]


def test_standing_still_holds_theta_and_its_variance(api):
    est, late = _filter(api, xi_still=0.05)
    zero = api.array((0.01, -0.02))
    theta, variance = est.state.s[THETA], est.state.P[THETA_P]
    for n in range(1, 200):
        assert api.dll.trackslip_est_late_period(est, late, zero, DT, zero, 0.003, n) == CODES["OK"]
        if n % 50 == 0:
            z = api.array((0.003 * n, 1.0 - 0.002 * n, 0.5))
            assert api.dll.trackslip_est_late_fix(est, late, z, n) == CODES["OK"]
    assert est.state.s[THETA] == theta and est.state.P[THETA_P] == variance
    assert all(est.state.P[k] == 0 for k in THETA_CROSS)
    moving, late_moving = _filter(api, xi_still=0.05)
    for n in range(200):
        assert _period(api, moving, late_moving, n) == CODES["OK"]
    assert moving.state.P[THETA_P] < variance  # turning, the gyro tells theta


@pytest.mark.parametrize("xi_still", [-1.0, float("nan")])
def test_init_refuses_a_bad_threshold(api, xi_still):
    late = api.EstLate()
    assert api.dll.trackslip_est_late_init(late, xi_still) == CODES["E_XI"]
    assert api.dll.trackslip_est_late_init(None, 0.0) == CODES["E_NULL"]
    assert ctypes.sizeof(late) > 0
