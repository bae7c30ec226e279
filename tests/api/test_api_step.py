"""The controller API on the host: validation, the step against its kernel, the reference step."""

from __future__ import annotations

import math

import numpy as np
import pytest
from api_host import CODES, LAWS, snapshot

from trackslip_gen.sim.config import load
from trackslip_gen.sim.run import simulate

P = (0.65, 0.35, 0.8, 0.0608)
GAINS = (6.0, 8.0, 6.0, 10.0, 10.0)
GAMMA2 = 10.0
D, GAMMA_P, KAPPA = 0.1, 4.0, 3.0  # the skid law's tracked point, lumped-parameter gain and
# prediction-error weight
LIMITS = (1.0, 10.0, 0.0)
Q, XI, ETA = (0.1, -0.9, 0.4), (1.2, 1.3), (0.45, 0.1)
QR, ETA_R = (0.0, 0.05, 0.1), (0.5, 0.3)
DT = 1e-3


def kernel(api, ctl, q=Q, xi=XI, eta=ETA, qr=QR, eta_r=ETA_R, deta_r=(0.0, 0.0)):
    """The kernel on the inputs the step passes it: (tau, a_hat_dot, e), for the corrected
    law (tau, a_hat_dot, theta_hat_dot, e), for the skid law (tau, a_hat_lr_dot, p_hat_dot, e)."""
    inputs = [np.array(v) for v in (q, xi, eta, qr, eta_r, deta_r)]
    if ctl.law == LAWS["skid"]:
        return api.kernels["skid"](*inputs, np.array(ctl.a_hat_lr[:]), np.array(ctl.p_hat[:]),
                                   np.array(ctl.gains[:7]), np.array(ctl.p[:5]))
    if ctl.law == LAWS["corrected"]:
        return api.kernels["corrected"](*inputs, ctl.a_hat, ctl.theta_hat, np.array(ctl.gains[:6]),
                                        np.array(ctl.p[:4]))
    return api.kernel(*inputs, ctl.a_hat, np.array(ctl.gains[:5]), np.array(ctl.p[:4]))


def ready(api, limits=LIMITS, a_hat0=1.0, law="derived", gamma2=GAMMA2):
    rc, ctl = api.init((*P, D), (*GAINS, gamma2, GAMMA_P, KAPPA), limits, a_hat0, law)
    assert rc == CODES["OK"] == ctl.status and ctl.a_hat == a_hat0 and ctl.law == LAWS[law]
    return ctl


# what init keeps of p and gains: the fields the law reads, in their order, then zeros
KEPT = {"derived": ((*P, 0.0), (*GAINS, 0.0, 0.0, 0.0)),
        "corrected": ((*P, 0.0), (*GAINS, GAMMA2, 0.0, 0.0)),
        "skid": ((*P, D), (*GAINS, GAMMA_P, KAPPA, 0.0))}


@pytest.mark.parametrize("law", LAWS)
def test_init_copies_every_value(api, law):
    ctl = ready(api, (1.25, 4.0, 2.5), 2.0, law)
    got = [*ctl.p[:], *ctl.gains[:], ctl.a_min, ctl.a_max, ctl.tau_max, ctl.theta_min,
           ctl.theta_max, ctl.a_hat, ctl.a_hat_dot, ctl.theta_hat, ctl.theta_hat_dot,
           *ctl.a_hat_lr[:], *ctl.a_hat_lr_dot[:], *ctl.p_hat[:], *ctl.p_hat_dot[:]]
    p, gains = KEPT[law]
    expected = np.array([*p, *gains, 1.25, 4.0, 2.5, 0.25, 0.8, 2.0, 0.0, 0.5, 0.0, 2.0, 2.0,
                         *[0.0] * 26], dtype=api.dtype)
    np.testing.assert_array_equal(np.array(got, dtype=api.dtype), expected)


FIELDS = [("p", k, f"E_{n}") for k, n in enumerate("BRMID")] + [
    ("gains", k, f"E_{n}")
    for k, n in enumerate(["K1", "K2", "K3", "K4", "GAMMA", "GAMMA2", "GAMMA_P", "KAPPA"])]
READ_BY = {"E_GAMMA2": "corrected", "E_D": "skid", "E_GAMMA_P": "skid", "E_KAPPA": "skid"}  # else all
ZERO_ALLOWED = {"E_GAMMA", "E_GAMMA2", "E_GAMMA_P", "E_KAPPA", "E_D"}  # no adaptation; the origin


@pytest.mark.parametrize("law", LAWS)
@pytest.mark.parametrize("where, index, code", FIELDS)
@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, math.inf, -math.inf])
def test_init_rejects_each_non_positive_or_non_finite_value(api, where, index, code, bad, law):
    values = {"p": [*P, D], "gains": [*GAINS, GAMMA2, GAMMA_P, KAPPA]}
    values[where][index] = bad
    rc, ctl = api.init(values["p"], values["gains"], LIMITS, 1.0, law)
    if READ_BY.get(code, law) != law:  # a field this law does not read: not checked, not kept
        assert rc == ctl.status == CODES["OK"]
        for got, kept in zip((ctl.p[:], ctl.gains[:]), KEPT[law], strict=True):
            np.testing.assert_array_equal(np.array(got, dtype=api.dtype), np.array(kept, dtype=api.dtype))
        return
    if code in ZERO_ALLOWED and bad == 0.0:  # (test below)
        assert rc == ctl.status == CODES["OK"]
        return
    assert rc == ctl.status == CODES[code]
    rc, *_ = api.step(ctl, Q, XI, ETA, api.reference(QR, ETA_R), DT)
    assert rc == CODES["E_NOT_INIT"]


@pytest.mark.parametrize("law", [-1, 3, 0x7FFFFFFF])
def test_init_rejects_an_unknown_law(api, law):
    rc, ctl = api.init(P, (*GAINS, math.nan), LIMITS, math.nan, law)  # the law is checked first
    assert rc == ctl.status == CODES["E_LAW"] and ctl.magic == 0


@pytest.mark.parametrize("limits, a_hat0, code", [
    ((0.999, 10.0, 0.0), 1.0, "E_A_MIN"),
    ((math.nan, 10.0, 0.0), 1.0, "E_A_MIN"),
    ((1.0, 1.0, 0.0), 1.0, "E_A_MAX"),
    ((2.0, 1.5, 0.0), 1.0, "E_A_MAX"),
    ((1.0, math.inf, 0.0), 1.0, "E_A_MAX"),
    ((1.0, 10.0, -0.1), 1.0, "E_TAU_MAX"),
    ((1.0, 10.0, math.inf), 1.0, "E_TAU_MAX"),
    ((1.0, 10.0, 0.0), 0.5, "E_A_HAT"),
    ((1.0, 10.0, 0.0), 10.5, "E_A_HAT"),
    ((1.0, 10.0, 0.0), math.nan, "E_A_HAT"),
    ((1.0, 10.0, 0.0), 10.0, "OK"),
])
def test_init_checks_the_limits_and_the_initial_estimate(api, limits, a_hat0, code):
    rc, ctl = api.init(P, GAINS, limits, a_hat0)
    assert rc == ctl.status == CODES[code]
    assert (ctl.magic != 0) == (code == "OK")


@pytest.mark.parametrize("a_min, law, code", [
    (0.5, "skid", "OK"), (0.499, "skid", "E_A_MIN"), (0.75, "derived", "E_A_MIN"),
    (0.75, "corrected", "E_A_MIN"), (math.nan, "skid", "E_A_MIN")])
def test_only_the_skid_law_takes_a_braking_track(api, a_min, law, code):
    """a < 1 (i < 0: the inner track of a skid-steered turn) down to the skid law's 0.5."""
    rc, ctl = api.init((*P, D), (*GAINS, GAMMA2, GAMMA_P, KAPPA), (a_min, 2.0, 0.0), 1.0, law)
    assert rc == ctl.status == CODES[code]
    if code == "OK":
        assert ctl.a_min == a_min and ctl.theta_max == pytest.approx(1 / a_min)


def test_every_code_has_a_message(api):
    messages = {api.strerror(code) for code in CODES.values()}
    assert len(messages) == len(CODES) and "unknown error code" not in messages
    assert api.strerror(-99) == api.strerror(1) == "unknown error code"
    assert "dt" in api.strerror(CODES["E_DT"]) and "a_min" in api.strerror(CODES["E_A_MIN"])


def test_step_is_its_kernel_then_euler(api):
    ctl = ready(api)
    ref = api.reference(QR, ETA_R)
    tau, rate, e = kernel(api, ctl)
    a_hat, theta_hat = ctl.a_hat, ctl.theta_hat
    rc, got_tau, got_e = api.step(ctl, Q, XI, ETA, ref, DT)
    assert rc == CODES["OK"] == ctl.status
    np.testing.assert_array_equal(got_tau, tau)
    np.testing.assert_array_equal(got_e, e)
    assert ctl.a_hat == api.dtype(api.dtype(a_hat) + api.dtype(DT) * api.dtype(rate))
    assert ctl.a_hat_dot == api.dtype(rate) and rate != 0
    assert ctl.theta_hat == theta_hat and ctl.theta_hat_dot == 0.0  # the derived law has no θ̂


def test_corrected_step_is_its_kernel_then_euler_for_both_estimates(api):
    ctl = ready(api, a_hat0=2.0, law="corrected", gamma2=0.01)
    ref = api.reference(QR, ETA_R)
    tau, a_rate, theta_rate, e = kernel(api, ctl)
    assert 0.25 < ctl.theta_hat + DT * theta_rate < 1.0  # inside the bounds: no projection
    a_hat, theta_hat = ctl.a_hat, ctl.theta_hat
    rc, got_tau, got_e = api.step(ctl, Q, XI, ETA, ref, DT)
    assert rc == CODES["OK"] == ctl.status
    np.testing.assert_array_equal(got_tau, tau)
    np.testing.assert_array_equal(got_e, e)
    dt = api.dtype(DT)
    assert ctl.a_hat == api.dtype(api.dtype(a_hat) + dt * api.dtype(a_rate)) and a_rate != 0
    assert ctl.theta_hat == api.dtype(api.dtype(theta_hat) + dt * api.dtype(theta_rate))
    assert ctl.a_hat_dot == api.dtype(a_rate) and ctl.theta_hat_dot == api.dtype(theta_rate) != 0
    derived = ready(api, a_hat0=2.0)
    assert not np.array_equal(api.step(derived, Q, XI, ETA, ref, DT)[1], got_tau)


def test_skid_step_is_its_kernel_then_euler_with_a_projection_per_track(api):
    ctl = ready(api, (1.0, 2.0005, 0.0), a_hat0=1.0, law="skid")  # a_max: track R's Euler step leaves it
    ctl.a_hat_lr[1] = 2.0
    for j in range(12):
        ctl.p_hat[j] = 0.1 * j - 0.4
    ref = api.reference(QR, ETA_R)
    slow = (0.1, 0.1)  # tracks slower than their belts at these estimates: both pulled up
    tau, a_rate, p_rate, e = kernel(api, ctl, eta=slow)
    a_rate, p_rate = np.ravel(a_rate), np.ravel(p_rate)
    assert 1.0 < 1.0 + DT * a_rate[0] < 2.0005 < 2.0 + DT * a_rate[1]  # L inside, R projected
    before = snapshot(ctl)
    a_hat_lr, p_hat = np.array(ctl.a_hat_lr[:]), np.array(ctl.p_hat[:])
    rc, got_tau, got_e = api.step(ctl, Q, XI, slow, ref, DT)
    assert rc == CODES["OK"] == ctl.status and snapshot(ctl) != before
    np.testing.assert_array_equal(got_tau, np.ravel(tau))
    np.testing.assert_array_equal(got_e, np.ravel(e))
    dt = api.dtype(DT)
    euler = (a_hat_lr.astype(api.dtype) + dt * a_rate.astype(api.dtype))
    np.testing.assert_array_equal(ctl.a_hat_lr[:], [euler[0], api.dtype(2.0005)])
    np.testing.assert_array_equal(ctl.a_hat_lr_dot[:], a_rate.astype(api.dtype))
    np.testing.assert_array_equal(ctl.p_hat[:], p_hat.astype(api.dtype) + dt * p_rate.astype(api.dtype))
    np.testing.assert_array_equal(ctl.p_hat_dot[:], p_rate.astype(api.dtype))
    assert np.count_nonzero(p_rate) == 12
    assert ctl.a_hat == 1.0 and ctl.a_hat_dot == 0.0 and ctl.theta_hat == 1.0  # not the skid law's


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_corrected_projection_keeps_theta_hat_in_its_bounds(api, sign):
    """θ̂ ∈ [1/a_max, 1/a_min]: a step that would leave the interval ends on its bound, and
    the rate it records is the unprojected one."""
    ctl = ready(api, (1.25, 4.0, 0.0), 2.0, "corrected")
    # ξ_d ≈ (8.202, 16.309) here: wheel speeds off it by ±0.05 rad/s give either sign
    candidates = [{"xi": (8.202 + d, 16.309 + d)} for d in (0.05, -0.05)]
    inputs = next(c for c in candidates if sign * kernel(api, ctl, **c)[2] > 0)
    rate = kernel(api, ctl, **inputs)[2]
    dt = 10.0 / abs(rate)  # Euler alone would move θ̂ by 10
    rc, *_ = api.step(ctl, Q, inputs["xi"], ETA, api.reference(QR, ETA_R), dt)
    assert rc == CODES["OK"]
    assert ctl.theta_hat == api.dtype(0.8 if rate > 0 else 0.25)
    assert ctl.theta_hat_dot == api.dtype(rate)
    assert api.dtype(1.25) <= ctl.a_hat <= api.dtype(4.0)


@pytest.mark.parametrize("start, dt", [(1.0, 10.0), (10.0, 10.0)])
def test_projection_keeps_a_hat_in_its_bounds(api, start, dt):
    ctl = ready(api, a_hat0=start)
    _, rate, _ = kernel(api, ctl, xi=(3.0, 3.0) if start == 1.0 else (-3.0, -3.0))
    rc, *_ = api.step(ctl, Q, (3.0, 3.0) if start == 1.0 else (-3.0, -3.0), ETA,
                      api.reference(QR, ETA_R), dt)
    assert rc == CODES["OK"]
    bound = 10.0 if rate > 0 else 1.0
    assert ctl.a_hat == bound and abs(rate) * dt > 9


def test_torque_saturation(api):
    free = ready(api)
    limited = ready(api, (1.0, 10.0, 0.01))
    ref = api.reference(QR, ETA_R)
    _, tau, _ = api.step(free, Q, XI, ETA, ref, DT)
    _, clipped, _ = api.step(limited, Q, XI, ETA, ref, DT)
    assert np.abs(tau).max() > 0.01
    np.testing.assert_array_equal(clipped, np.clip(tau, -api.dtype(0.01), api.dtype(0.01)))
    assert free.a_hat == limited.a_hat


def test_e_is_optional(api):
    ctl, other = ready(api), ready(api)
    ref = api.reference(QR, ETA_R)
    rc, tau, e = api.step(ctl, Q, XI, ETA, ref, DT, want_e=False)
    assert rc == CODES["OK"] and e is None
    np.testing.assert_array_equal(tau, api.step(other, Q, XI, ETA, ref, DT)[1])


BAD_INPUTS = [("q", 2, "E_Q"), ("xi", 0, "E_XI"), ("eta", 1, "E_ETA"), ("qr", 0, "E_REF"),
              ("eta_r", 1, "E_REF"), ("deta_r", 0, "E_REF")]


@pytest.mark.parametrize("law", LAWS)
@pytest.mark.parametrize("name, index, code", BAD_INPUTS)
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_a_nan_or_inf_input_is_rejected_and_changes_nothing(api, name, index, code, bad, law):
    ctl = ready(api, a_hat0=2.0, law=law)
    values = {"q": list(Q), "xi": list(XI), "eta": list(ETA), "qr": list(QR),
              "eta_r": list(ETA_R), "deta_r": [0.0, 0.0]}
    values[name][index] = bad
    ref = api.reference(values["qr"], values["eta_r"], values["deta_r"])
    before = snapshot(ctl)
    rc, tau, e = api.step(ctl, values["q"], values["xi"], values["eta"], ref, DT)
    assert rc == ctl.status == CODES[code]
    ctl.status = 0
    assert snapshot(ctl) == before
    assert np.isnan(tau).all() and np.isnan(e).all()  # the NaN the binding pre-filled


@pytest.mark.parametrize("law", LAWS)
@pytest.mark.parametrize("dt", [0.0, -0.0, -1e-3, math.nan, math.inf])
def test_dt_must_be_finite_and_positive(api, dt, law):
    ctl = ready(api, law=law)
    before = snapshot(ctl)
    rc, tau, _ = api.step(ctl, Q, XI, ETA, api.reference(QR, ETA_R), dt)
    assert rc == CODES["E_DT"]
    ctl.status = 0
    assert snapshot(ctl) == before and np.isnan(tau).all()


@pytest.mark.parametrize("law", LAWS)
def test_a_result_too_large_for_the_precision_is_an_error(api, law):
    ctl = ready(api, law=law)
    before = snapshot(ctl)
    huge = float(np.finfo(api.dtype).max) / 4  # k4 = 10 times it overflows
    rc, tau, _ = api.step(ctl, Q, (huge, huge), ETA, api.reference(QR, ETA_R), DT)
    assert rc == ctl.status == CODES["E_OUTPUT"] and np.isnan(tau).all()
    ctl.status = 0
    assert snapshot(ctl) == before


def test_a_corrupted_law_is_an_error_not_a_step(api):
    ctl = ready(api, law="corrected")
    ctl.law = 7
    rc, tau, _ = api.step(ctl, Q, XI, ETA, api.reference(QR, ETA_R), DT)
    assert rc == ctl.status == CODES["E_LAW"] and np.isnan(tau).all() and ctl.a_hat == 1.0


def test_two_controllers_do_not_share_state(api):
    one, two, alone = ready(api), ready(api, a_hat0=3.0), ready(api)
    ref = api.reference(QR, ETA_R)
    for _ in range(5):
        api.step(one, Q, XI, ETA, ref, DT)
        api.step(two, Q, (2.0, 2.0), ETA, ref, DT)
    for _ in range(5):
        api.step(alone, Q, XI, ETA, ref, DT)
    assert snapshot(one) == snapshot(alone) and one.a_hat != two.a_hat


def test_torque_depends_on_the_angles_through_sin_and_cos_only(api_double):
    ctl = ready(api_double)
    ref, turned = api_double.reference(QR, ETA_R), api_double.reference(
        (QR[0], QR[1], QR[2] + 4 * math.pi), ETA_R)
    _, tau, _ = api_double.step(ready(api_double), Q, XI, ETA, ref, DT)
    _, tau_turned, _ = api_double.step(ctl, (Q[0], Q[1], Q[2] - 2 * math.pi), XI, ETA, turned, DT)
    np.testing.assert_allclose(tau_turned, tau, rtol=1e-12)


def test_reference_step_follows_the_host_simulation(api_double):
    """Double precision: the RK4 of the host's closed loop, to rounding (its q_r columns)."""
    s = load("paper-circular", ["sim.t_end=2.0"])
    rows = simulate(s, "c")
    ref = api_double.reference(s.initial.q_r, (s.reference.v_r, s.reference.omega_r))
    for _ in range(round(s.sim.t_end / s.sim.dt)):
        assert api_double.ref_step(ref, s.sim.dt) == CODES["OK"]
    expected = [rows.column(n)[-1] for n in ("X_r", "Y_r", "psi_r")]
    np.testing.assert_allclose(ref.qr[:], expected, rtol=0, atol=1e-13)


def test_float_reference_step_does_not_drift(api_float):
    """80 s of 1 ms increments at 0.5 m/s: plain float sums would be off by millimetres."""
    ref = api_float.reference((0.0, 0.0, 0.0), (0.5, 0.0))
    plain = np.float32(0.0)
    for _ in range(80_000):
        api_float.ref_step(ref, 1e-3)
        plain = np.float32(plain + np.float32(np.float32(1e-3) * np.float32(0.5)))
    assert abs(ref.qr[0] - 40.0) < 1e-5 < 1e-3 < abs(plain - 40.0)
    assert ref.qr[1] == 0.0 and ref.qr[2] == 0.0


def test_reference_step_moves_eta_r_with_its_rate(api):
    ref = api.reference((0.0, 0.0, 0.0), (0.5, 0.0), (0.2, 0.1))
    assert api.ref_step(ref, 0.5) == CODES["OK"]
    np.testing.assert_allclose(ref.eta_r[:], [0.6, 0.05], rtol=1e-6)


@pytest.mark.parametrize("dt, code", [(0.0, "E_DT"), (math.inf, "E_DT"), (math.nan, "E_DT")])
def test_reference_step_rejects_bad_dt(api, dt, code):
    ref = api.reference(QR, ETA_R)
    before = snapshot(ref)
    assert api.ref_step(ref, dt) == CODES[code] and snapshot(ref) == before


def test_reference_step_rejects_non_finite_fields(api):
    for field, index in [("qr", 1), ("eta_r", 0), ("deta_r", 1), ("qr_carry", 2)]:
        ref = api.reference(QR, ETA_R)
        getattr(ref, field)[index] = math.nan
        before = snapshot(ref)
        assert api.ref_step(ref, DT) == CODES["E_REF"] and snapshot(ref) == before


@pytest.mark.parametrize("law", LAWS)
def test_zero_adaptation_gains_keep_the_estimates(api, law):
    """γ = 0 (and γ₂ = 0, γ_p = 0): the non-adaptive baseline, accepted and its estimates
    constant; with the gains > 0 the same inputs move each of the law's estimates."""
    def estimates(ctl):
        return [ctl.a_hat, ctl.theta_hat, *ctl.a_hat_lr[:], *ctl.p_hat[:]]

    rc, ctl = api.init((*P, D), (*GAINS[:4], 0.0, 0.0, 0.0), LIMITS, 1.5, law)
    assert rc == CODES["OK"]
    start = estimates(ctl)
    ref = api.reference(QR, ETA_R)
    for _ in range(20):
        rc, tau, _ = api.step(ctl, Q, XI, ETA, ref, DT)
        assert rc == CODES["OK"] and np.isfinite(tau).all()
    assert estimates(ctl) == start
    moving = ready(api, a_hat0=1.5, law=law)
    for _ in range(20):
        api.step(moving, Q, XI, ETA, ref, DT)
    moved = [a != b for a, b in zip(estimates(moving), start, strict=True)]
    adapted = {"derived": [0], "corrected": [0, 1], "skid": list(range(2, 16))}[law]
    assert [k for k, m in enumerate(moved) if m] == adapted
