"""The estimator API (trackslip_est) on the host: validation, each call against its generated
kernel, bad sensor input rejected with its code and the estimator untouched, and
trackslip_ctl_set_slip."""

from __future__ import annotations

import math

import numpy as np
import pytest
from api_host import CODES, snapshot
from hypothesis import given, settings
from hypothesis import strategies as st

from trackslip_gen import api_spec

P = (0.65, 0.35, 0.8, 0.0608)
Q_NOISE = (1e-6, 1e-6, 1e-6, 1e-3, 1e-8)
SIGMA_GYRO, SIGMA_POSE = 0.005, (0.01, 0.01, 0.01)
S0 = (0.1, -0.9, 0.4, 0.8, 0.001)
P0 = tuple(v if r == c else 1e-5 * (r + c) for r in range(5) for c in range(r, 5)
           for v in [0.01 * (1 + r)])
XI, DT = (1.2, 1.5), 1e-3


def ready(api):
    rc, est = api.est_init(P, Q_NOISE, SIGMA_GYRO, SIGMA_POSE, S0, P0)
    assert rc == CODES["OK"] == est.status
    return est


def state(api, est) -> tuple[np.ndarray, np.ndarray]:
    return np.array(est.state.s[:], dtype=api.dtype), np.array(est.state.P[:], dtype=api.dtype)


def test_init_copies_every_value(api):
    est = ready(api)
    dtype = api.dtype
    assert list(est.state.s) == list(np.array(S0, dtype)) and list(est.state.P) == list(np.array(P0, dtype))
    assert list(est.p) == list(np.array(P, dtype)) and list(est.q) == list(np.array(Q_NOISE, dtype))
    assert est.sigma_gyro == dtype(SIGMA_GYRO) and est.has_fix == 0


@pytest.mark.parametrize("change, code", [
    (lambda a: a.update(p=(0.0, *P[1:])), "E_B"),
    (lambda a: a.update(p=(*P[:3], math.nan)), "E_I"),
    (lambda a: a.update(q=(*Q_NOISE[:3], -1e-3, Q_NOISE[4])), "E_EST_Q"),
    (lambda a: a.update(q=(math.inf, *Q_NOISE[1:])), "E_EST_Q"),
    (lambda a: a.update(sigma_gyro=-0.005), "E_SIGMA"),
    (lambda a: a.update(sigma_gyro=0.0), "E_SIGMA"),
    (lambda a: a.update(sigma_pose=(0.01, -0.01, 0.01)), "E_SIGMA"),
    (lambda a: a.update(s0=(*S0[:3], 0.0, S0[4])), "E_EST_STATE"),
    (lambda a: a.update(s0=(math.nan, *S0[1:])), "E_EST_STATE"),
    (lambda a: a.update(P0=(0.0, *P0[1:])), "E_EST_P"),
    (lambda a: a.update(P0=(*P0[:7], math.inf, *P0[8:])), "E_EST_P"),
    (lambda a: a.update(P0=(P0[0], 1.0, *P0[2:])), "E_EST_P"),  # a positive diagonal, not PD
])
def test_init_rejects_each_invalid_value(api, change, code):
    args = {"p": P, "q": Q_NOISE, "sigma_gyro": SIGMA_GYRO, "sigma_pose": SIGMA_POSE,
            "s0": S0, "P0": P0}
    change(args)
    rc, est = api.est_init(**args)
    assert rc == CODES[code] == est.status and est.magic == 0
    assert api.dll.trackslip_est_predict(est, api.array(XI), DT) == CODES["E_NOT_INIT"]


def test_each_call_is_its_kernel(api):
    """The API hands each generated kernel its state, inputs and configuration."""
    est, k = ready(api), api.estimator
    s, P_ = state(api, est)
    assert api.dll.trackslip_est_predict(est, api.array(XI), DT) == CODES["OK"]
    s, P_ = k["predict"](s, P_, np.array(XI), DT, np.array(Q_NOISE), np.array(P))
    assert np.array_equal(state(api, est)[0], s) and np.array_equal(state(api, est)[1], P_)
    assert api.dll.trackslip_est_update_gyro(est, api.array(XI), 0.31) == CODES["OK"]
    s, P_ = k["update_gyro"](s, P_, np.array(XI), 0.31, SIGMA_GYRO, np.array(P))
    assert np.array_equal(state(api, est)[0], s) and np.array_equal(state(api, est)[1], P_)
    z = (0.11, -0.91, 0.41)
    assert api.dll.trackslip_est_update_pose(est, api.array(z), 7) == CODES["OK"]
    s, P_ = k["update_pose"](s, P_, np.array(z), np.array(SIGMA_POSE))
    assert np.array_equal(state(api, est)[0], s) and np.array_equal(state(api, est)[1], P_)
    assert est.stamp == 7 and est.has_fix == 1
    rc, q, eta, a = api.est_output(est, XI)
    q_k, eta_k, a_k = k["output"](s, np.array(XI), np.array(P))
    assert rc == CODES["OK"] and np.array_equal(q, q_k) and np.array_equal(eta, eta_k)
    assert a == a_k


def big(api) -> float:
    return float(np.finfo(api.dtype).max) / 16


BAD = [
    ("predict", lambda api, est: api.dll.trackslip_est_predict(est, api.array([math.nan, 1.0]), DT), "E_XI"),
    ("predict", lambda api, est: api.dll.trackslip_est_predict(est, api.array(XI), 0.0), "E_DT"),
    ("predict", lambda api, est: api.dll.trackslip_est_predict(est, api.array(XI), -DT), "E_DT"),
    ("predict", lambda api, est: api.dll.trackslip_est_predict(est, api.array(XI), math.inf), "E_DT"),
    ("predict", lambda api, est: api.dll.trackslip_est_predict(est, None, DT), "E_NULL"),
    ("predict", lambda api, est: api.dll.trackslip_est_predict(est, api.array([big(api), 0.0]), big(api)),
     "E_OUTPUT"),  # finite inputs, a result too large for the precision
    ("gyro", lambda api, est: api.dll.trackslip_est_update_gyro(est, api.array(XI), math.nan), "E_GYRO"),
    ("gyro", lambda api, est: api.dll.trackslip_est_update_gyro(est, api.array([1.0, math.inf]), 0.1),
     "E_XI"),
    ("pose", lambda api, est: api.dll.trackslip_est_update_pose(est, api.array([0.1, math.nan, 0.4]), 9),
     "E_FIX"),
    ("pose", lambda api, est: api.dll.trackslip_est_update_pose(est, api.array([0.1, -0.9, 0.4]), 5),
     "E_FIX_STAMP"),  # older than the last (stamp 5 < 7)
    ("pose", lambda api, est: api.dll.trackslip_est_update_pose(est, api.array([0.1, -0.9, 0.4]), 7),
     "E_FIX_STAMP"),  # the same fix again
    ("pose", lambda api, est: api.dll.trackslip_est_update_pose(est, None, 9), "E_NULL"),
]


@pytest.mark.parametrize("call, bad, code", BAD, ids=[f"{c}-{k}" for c, _, k in BAD])
def test_bad_input_is_rejected_and_the_estimator_untouched(api, call, bad, code):
    est = ready(api)
    assert api.dll.trackslip_est_update_pose(est, api.array([0.1, -0.9, 0.4]), 7) == CODES["OK"]
    est.status = CODES[code]  # the only field a rejected call writes
    before = snapshot(est)
    assert bad(api, est) == CODES[code]
    assert snapshot(est) == before


def test_fix_stamps_wrap_around(api):
    """Stamps are a modular tick count: 2^32 − 1 then 0 is newer; 2^31 ticks later is not."""
    est, z = ready(api), api.array([0.1, -0.9, 0.4])
    assert api.dll.trackslip_est_update_pose(est, z, 2**32 - 1) == CODES["OK"]
    assert api.dll.trackslip_est_update_pose(est, z, 0) == CODES["OK"]
    assert api.dll.trackslip_est_update_pose(est, z, 2**31) == CODES["E_FIX_STAMP"]
    assert api.dll.trackslip_est_update_pose(est, z, 2**31 - 1) == CODES["OK"]


def test_an_uninitialised_estimator_does_nothing(api):
    est = api.Est()
    before = snapshot(est)
    for call in (lambda: api.dll.trackslip_est_predict(est, api.array(XI), DT),
                 lambda: api.dll.trackslip_est_update_gyro(est, api.array(XI), 0.1),
                 lambda: api.dll.trackslip_est_update_pose(est, api.array([0.0] * 3), 1)):
        assert call() == CODES["E_NOT_INIT"]
    assert api.est_output(est, XI)[0] == CODES["E_NOT_INIT"]
    assert snapshot(est)[:-8] == before[:-8]  # status and magic aside
    assert api.dll.trackslip_est_predict(None, api.array(XI), DT) == CODES["E_NULL"]


@pytest.mark.parametrize("a_hat, code", [(1.25, "OK"), (1.0, "OK"), (10.0, "OK"),
                                         (0.99, "E_A_HAT"), (10.5, "E_A_HAT"),
                                         (math.nan, "E_A_HAT")])
def test_set_slip(api, a_hat, code):
    rc, ctl = api.init(P, (6.0, 8.0, 6.0, 10.0, 10.0, 10.0), (1.0, 10.0, 0.0), 1.5, "corrected")
    assert rc == CODES["OK"]
    before = snapshot(ctl)
    assert api.dll.trackslip_ctl_set_slip(ctl, a_hat) == CODES[code] == ctl.status
    if code == "OK":
        assert ctl.a_hat == api.dtype(a_hat) and ctl.theta_hat == api.dtype(1) / api.dtype(a_hat)
    else:
        ctl.status = CODES["OK"]
        assert snapshot(ctl) == before


@pytest.mark.slow
def test_float32_covariance_stays_symmetric_positive_definite_over_80_s(api_float):
    """The Joseph form in float32: 80 s at 1 kHz of a robot on the paper's circle (ξ from
    v = 0.5 m/s, ω = 0.3 rad/s at i = 0.25), fixes at 10 Hz; P (symmetric by storage) has a
    Cholesky factor at every fix, and θ is found."""
    api, rng = api_float, np.random.default_rng(1)
    est = ready(api)
    b, r = P[0], P[1]
    theta, v, w = 0.75, 0.5, 0.3
    xi = ((v - w * b / 2) / (theta * r), (v + w * b / 2) / (theta * r))
    pose = np.array(S0[:3])
    for n in range(80_000):
        if n:
            assert api.dll.trackslip_est_predict(est, api.array(xi), DT) == CODES["OK"]
            pose += DT * np.array([v * math.cos(pose[2] + DT * w / 2),
                                   v * math.sin(pose[2] + DT * w / 2), w])
        gyro = w + 0.002 + 0.005 * rng.standard_normal()
        assert api.dll.trackslip_est_update_gyro(est, api.array(xi), gyro) == CODES["OK"]
        if n % 100 == 0:
            fix = pose + 0.01 * rng.standard_normal(3)
            assert api.dll.trackslip_est_update_pose(est, api.array(fix), n) == CODES["OK"]
            full = np.zeros((5, 5))
            full[np.triu_indices(5)] = est.state.P[:]
            full = full + np.triu(full, 1).T
            np.linalg.cholesky(full.astype(np.float64))
    assert abs(est.state.s[3] - theta) < 0.01 and abs(est.state.s[4] - 0.002) < 0.001

ANY_FLOAT = st.one_of(st.floats(allow_nan=True, allow_infinity=True, width=32),
                      st.sampled_from([0.0, -0.0, 1e-40, -1e30, 1e30, math.nan, math.inf]))


@settings(max_examples=400, deadline=None)
@given(call=st.sampled_from(["predict", "gyro", "pose"]),
       values=st.lists(ANY_FLOAT, min_size=3, max_size=3), stamp=st.integers(0, 2**32 - 1))
def test_any_input_is_the_kernel_or_an_error_with_the_state_untouched(api_float, call, values,
                                                                     stamp):
    """Whatever a call gets: either TRACKSLIP_OK and the kernel's result, or an error code,
    the estimator's bytes unchanged but for its status, and the result would not have been
    finite or an input is invalid."""
    api = api_float
    est = ready(api)
    assert api.dll.trackslip_est_update_pose(est, api.array([0.1, -0.9, 0.4]), 7) == CODES["OK"]
    s, P_ = state(api, est)
    before = snapshot(est)
    a, b, c = values
    if call == "predict":
        rc = api.dll.trackslip_est_predict(est, api.array([a, b]), c)
        valid = math.isfinite(a) and math.isfinite(b) and c > 0 and math.isfinite(c)
        expected = lambda: api.estimator["predict"](s, P_, np.array([a, b]), c,  # noqa: E731
                                                    np.array(Q_NOISE), np.array(P))
    elif call == "gyro":
        rc = api.dll.trackslip_est_update_gyro(est, api.array([a, b]), c)
        valid = all(math.isfinite(v) for v in values)
        expected = lambda: api.estimator["update_gyro"](s, P_, np.array([a, b]), c,  # noqa: E731
                                                        SIGMA_GYRO, np.array(P))
    else:
        rc = api.dll.trackslip_est_update_pose(est, api.array(values), stamp)
        newer = stamp != 7 and (stamp - 7) % 2**32 < 2**31
        valid = all(math.isfinite(v) for v in values) and newer
        expected = lambda: api.estimator["update_pose"](s, P_, np.array(values),  # noqa: E731
                                                        np.array(SIGMA_POSE))
    if rc == CODES["OK"]:
        assert valid
        s_k, P_k = expected()
        assert np.array_equal(state(api, est)[0], s_k) and np.array_equal(state(api, est)[1], P_k)
    else:
        assert rc < 0 and est.status == rc
        est.status = CODES["OK"]
        assert snapshot(est) == before
        if valid:  # a valid input is refused only for a result that is not finite or
            # has a negative variance (rounding at magnitudes far beyond a robot's)
            assert rc == CODES["E_OUTPUT"]
            s_k, P_k = expected()
            negative = (np.asarray(P_k)[list(api_spec.EST_DIAGONAL)] < 0).any()
            assert not (np.isfinite(s_k).all() and np.isfinite(P_k).all()) or negative
