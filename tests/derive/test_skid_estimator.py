"""The skid EKF (derive/skid_estimator.py): its claims and their mutations, and its generated
Python against a robot simulated here from the ICR kinematics of the literature."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import sympy as sp
from trackslip_gen.derive import skid_estimator as se
from trackslip_gen.derive.estimator import upper_entries

from trackslip_gen import api_spec, committed, layout
from trackslip_gen.claims import check

M = committed.python_module(layout.ESTIMATOR_BASENAME)
B, R = 0.55, 0.1
P_ROBOT = [B, R, 40.0, 2.2083]
UPPER = upper_entries(7)


def verdicts(derivation, body=None) -> dict[str, str]:
    e = derivation.skid_estimator
    if body is not None:
        e = se.derive(dataclasses.replace(derivation.skid, body_velocity=body))
    return {c.id: check(c).verdict for c in se.claims(e, derivation.kinematics)}


def test_every_claim_holds_symbolically(derivation):
    claims = se.claims(derivation.skid_estimator, derivation.kinematics)
    assert {c.id for c in claims} == {"skid-ekf-reduces-to-paper", "skid-ekf-observable-turning",
                                      "skid-ekf-gyro-variance", "skid-ekf-unobservable-straight"}
    assert all(check(c).evidence == "symbolic" and check(c).verdict == "holds" for c in claims)


def test_a_model_without_lateral_skid_cannot_tell_the_icr_offset(derivation):
    # Mutation: v_y dropped; x_0 no longer acts, the observability matrix is singular.
    body = derivation.skid.body_velocity
    got = verdicts(derivation, sp.Matrix([body[0], 0, body[2]]))
    assert got["skid-ekf-observable-turning"] == "erratum"
    assert got["skid-ekf-reduces-to-paper"] == "holds"  # the limit has no skid either


def test_swapped_track_slips_break_the_observability_claim(derivation):
    i_L, i_R = se.i_L, se.i_R
    swapped = derivation.skid.body_velocity.xreplace({i_L: i_R, i_R: i_L})
    assert verdicts(derivation, swapped)["skid-ekf-observable-turning"] == "erratum"


def test_a_gyro_variance_without_the_belt_speeds_breaks_its_claim(derivation, monkeypatch):
    from trackslip_gen.derive import estimator

    monkeypatch.setattr(estimator, "gyro_variance", lambda body, speed_noise: estimator.SIGMA_GYRO**2)
    assert verdicts(derivation)["skid-ekf-gyro-variance"] == "erratum"


def test_the_reduction_needs_the_limit(derivation):
    (claim,) = [c for c in se.claims(derivation.skid_estimator, derivation.kinematics)
                if c.id == "skid-ekf-reduces-to-paper"]
    assert check(dataclasses.replace(claim, assumptions=())).verdict == "erratum"


def flat(m: np.ndarray) -> list[float]:
    return [m[r, c] for r, c in UPPER]


def full(values) -> np.ndarray:
    m = np.zeros((7, 7))
    for (r, c), v in zip(UPPER, values, strict=True):
        m[r, c] = m[c, r] = v
    return m


def simulated(xi, theta_L, theta_R, x_0, seconds, dt=1e-3):
    """The pose of a skid-steered robot (Martínez et al. 2005; Kozłowski & Pazderski 2004),
    written here, not taken from the derivation: track speeds θ_j r ω_j, v their mean,
    ω their difference over b, the body's lateral speed −x_0ω; Euler at dt/10."""
    v_L, v_R = theta_L * R * xi[0], theta_R * R * xi[1]
    v, w = (v_L + v_R) / 2, (v_R - v_L) / B
    poses, (X, Y, psi) = [], (0.0, 0.0, 0.0)
    h = dt / 10
    for _step in range(round(seconds / dt)):
        for _ in range(10):
            X += h * (v * np.cos(psi) + x_0 * w * np.sin(psi))
            Y += h * (v * np.sin(psi) - x_0 * w * np.cos(psi))
            psi += h * w
        poses.append((X, Y, psi))
    return np.array(poses)


def filtered(xi, poses, dt=1e-3, fix_every=100, sigma=(0.01, 0.01, 0.005)):
    rng = np.random.default_rng(3)
    s = [0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0]
    P = flat(np.diag([1e-4, 1e-4, 1e-4, 0.25, 0.25, 0.09, 1e-4]))
    q = [1e-6, 1e-6, 1e-6, 1e-5, 1e-5, 1e-5, 1e-8]
    for k, pose in enumerate(poses):
        s, P = M.skid_estimator_predict(s, P, xi, dt, q, P_ROBOT)
        if k % fix_every == fix_every - 1:
            s, P = M.skid_estimator_update_pose(s, P, pose + rng.normal(0.0, sigma), sigma)
    return np.asarray(s), full(P)


@pytest.mark.parametrize("theta", [(1.4, 0.75, 0.08), (0.8, 0.9, -0.05)])
def test_pose_fixes_tell_both_slips_and_the_icr_offset_on_a_turn(theta):
    xi = (3.0, 8.0)
    s, P = filtered(xi, simulated(xi, *theta, seconds=30))
    np.testing.assert_allclose(s[3:5], theta[:2], rtol=0.01)
    assert abs(s[5] - theta[2]) < 0.01 and np.sqrt(P[5, 5]) < 0.01


def test_on_a_straight_line_the_slips_are_told_and_the_icr_offset_is_not():
    xi = (6.0, 6.0 * 0.9 / 0.8)  # θ_Rω_R = θ_Lω_L: ω = 0 (claim skid-ekf-unobservable-straight)
    s, P = filtered(xi, simulated(xi, 0.9, 0.8, 0.1, seconds=20))
    np.testing.assert_allclose(s[3:5], (0.9, 0.8), rtol=0.01)
    assert np.sqrt(P[3, 3]) < 0.01 and np.sqrt(P[4, 4]) < 0.01
    # x_0 learns only while the estimated ω is not yet 0: its deviation stays near the prior's
    assert np.sqrt(P[5, 5]) > 0.2


def test_the_kernels_carry_the_seven_states_and_28_covariance_entries():
    s, P = M.skid_estimator_predict([0.0] * 7, [0.0] * 28, [1.0, 1.0], 0.01, [1e-3] * 7, P_ROBOT)
    assert len(s) == 7 and len(P) == 28
    np.testing.assert_allclose(full(P), 1e-5 * np.eye(7), rtol=1e-15)
    _, eta, a = M.skid_estimator_output([0.0, 0.0, 0.0, 0.8, 0.5, 0.1, 0.0], [2.0, 4.0], P_ROBOT)
    assert eta[0] == pytest.approx(R * (0.8 * 2.0 + 0.5 * 4.0) / 2)
    assert eta[1] == pytest.approx(R * (0.5 * 4.0 - 0.8 * 2.0) / B)
    np.testing.assert_allclose(a, (1 / 0.8, 1 / 0.5))


def test_the_joseph_form_keeps_the_seven_state_covariance_positive_definite():
    rng = np.random.default_rng(7)
    for _ in range(100):
        lower = np.tril(rng.normal(scale=0.3, size=(7, 7)))
        P = flat(lower @ lower.T + 1e-6 * np.eye(7))
        s = [*rng.normal(size=3), *rng.uniform(0.5, 1.5, 2), rng.normal(scale=0.1), 0.0]
        _, P1 = M.skid_estimator_update_pose(s, P, rng.normal(size=3), rng.uniform(1e-3, 0.1, 3))
        _, P2 = M.skid_estimator_update_gyro(s, P1, rng.normal(size=2), 0.3, 0.005, 0.5, P_ROBOT)
        assert np.linalg.eigvalsh(full(P2)).min() > 0


def test_the_api_tables_are_the_derived_state():
    """api_spec's skid filter (what its C API, the sampled loop and the config are rendered
    from) is derive/skid_estimator.py's state in its order, P stored as its upper triangle,
    and its slip factors are the state's theta_L, theta_R."""
    skid = api_spec.FILTER_BY_NAME["skid"]
    assert skid.state == tuple(str(x) for x in se.STATE) and skid.upper == tuple(UPPER)
    assert skid.positive == tuple(str(x) for x in (se.theta_L, se.theta_R))
    assert set(skid.held) == {str(x) for x in se.UNKNOWNS}  # what only pose fixes on a turn tell
