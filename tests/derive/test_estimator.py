"""The slip-aware EKF (derive/estimator.py) through its generated Python: Joseph form,
angle wrap, and the observability claims seen in the filter."""

from __future__ import annotations

import numpy as np
from trackslip_gen.derive import estimator

from trackslip_gen import api_spec, committed, layout

M = committed.python_module(layout.ESTIMATOR_BASENAME)
P_ROBOT = np.array([0.65, 0.35, 0.8, 0.0608])
UPPER = [(r, c) for r in range(5) for c in range(r, 5)]


def full(flat) -> np.ndarray:
    m = np.zeros((5, 5))
    for (r, c), v in zip(UPPER, flat, strict=True):
        m[r, c] = m[c, r] = v
    return m


def flat(m: np.ndarray) -> np.ndarray:
    return np.array([m[r, c] for r, c in UPPER])


def test_the_joseph_form_keeps_the_covariance_positive_definite():
    rng = np.random.default_rng(5)
    for _ in range(200):
        lower = np.tril(rng.normal(scale=0.3, size=(5, 5)))
        P = flat(lower @ lower.T + 1e-6 * np.eye(5))
        s = [*rng.normal(size=3), rng.uniform(0.5, 1), 0.0]
        _, P1 = M.estimator_update_pose(s, P, rng.normal(size=3), rng.uniform(1e-3, 0.1, 3))
        _, P2 = M.estimator_update_gyro(s, P1, rng.normal(size=2), 0.3, 0.005, P_ROBOT)
        assert np.linalg.eigvalsh(full(P2)).min() > 0


def test_a_heading_fix_across_pi_pulls_the_short_way():
    s = [0.0, 0.0, np.pi - 0.05, 1.0, 0.0]
    P = flat(np.diag([1e-2, 1e-2, 1e-2, 1e-4, 1e-6]))
    s1, _ = M.estimator_update_pose(s, P, [0.0, 0.0, -np.pi + 0.05], [1.0, 1.0, 1e-3])
    assert np.pi - 0.05 < s1[2] < np.pi + 0.05 + 1e-9  # moved up by ≈ 0.1, not down by 2π


def test_turning_tells_the_gyro_the_slip_and_a_straight_line_does_not():
    """observability-encoders-gyro in the filter: with ω_R ≠ ω_L the gyro updates shrink
    θ's variance; with ω_R = ω_L its gain on θ is zero and the variance stays."""
    P0 = flat(np.diag([1e-4, 1e-4, 1e-4, 1e-2, 0.0]))
    s = [0.0, 0.0, 0.0, 0.9, 0.0]
    variances = {}
    for label, xi in (("turning", [1.0, 3.0]), ("straight", [2.0, 2.0])):
        P = P0
        for _ in range(50):
            _, P = M.estimator_update_gyro(s, P, xi, 0.0, 0.005, P_ROBOT)
        variances[label] = full(P)[3, 3]
    assert variances["turning"] < 1e-4 < variances["straight"] == full(P0)[3, 3]


def test_prediction_drives_the_pose_and_grows_the_covariance_by_the_process_noise():
    s = [0.0, 0.0, 0.0, 0.8, 0.0]
    s1, P1 = M.estimator_predict(s, np.zeros(15), [2.0, 2.0], 0.01, [1e-3] * 5, P_ROBOT)
    assert s1[0] == 0.01 * 0.8 * 0.35 * 2.0 and s1[1] == 0.0 and s1[3] == 0.8
    np.testing.assert_allclose(full(P1), 0.01 * 1e-3 * np.eye(5), rtol=1e-15)
    _, eta, a_hat = M.estimator_output(s, [2.0, 2.0], P_ROBOT)
    assert eta[0] == 0.8 * 0.35 * 2.0 and a_hat == 1 / 0.8


def test_the_renderers_plain_layout_is_the_derived_one():
    """api_spec's copy of the state order and of P's storage (what the C APIs and the
    sampled loop are rendered with, without SymPy) is derive/estimator.py's."""
    assert api_spec.EST_STATE == tuple(str(x) for x in estimator.STATE)
    assert api_spec.EST_UPPER == tuple(estimator.UPPER)


def _vector_update(s, P, z, sigma):
    """The textbook update of the fix as one vector: K = P Hᵀ (H P Hᵀ + R)⁻¹, Joseph form,
    the heading innovation wrapped at the prior heading."""
    H = np.eye(5)[:3]
    R = np.diag(np.square(sigma))
    Pm = full(P)
    K = Pm @ H.T @ np.linalg.inv(H @ Pm @ H.T + R)
    d = z[2] - s[2]
    nu = np.array([z[0] - s[0], z[1] - s[1], np.arctan2(np.sin(d), np.cos(d))])
    A = np.eye(5) - K @ H
    return np.asarray(s) + K @ nu, flat(A @ Pm @ A.T + K @ R @ K.T)


def test_the_scalar_pose_updates_are_the_update_of_the_fix_as_one_vector():
    """derive/estimator.py's _pose (ψ, then X, then Y) against the 3 × 3 update it replaces,
    on random positive definite covariances, also across ±π; R diagonal makes them equal."""
    rng = np.random.default_rng(11)
    for _ in range(300):
        lower = np.tril(rng.normal(scale=0.3, size=(5, 5)))
        P = flat(lower @ lower.T + 1e-3 * np.eye(5))
        s = [*rng.normal(size=2), rng.uniform(-np.pi, np.pi), rng.uniform(0.5, 1), 0.01]
        z = [*rng.normal(size=2), rng.uniform(-np.pi, np.pi)]
        sigma = rng.uniform(1e-2, 0.3, 3)
        got_s, got_P = M.estimator_update_pose(s, P, z, sigma)
        want_s, want_P = _vector_update(s, P, z, sigma)
        np.testing.assert_allclose(got_s, want_s, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(got_P, want_P, rtol=1e-9, atol=1e-12)


def test_the_pose_update_inverts_no_matrix():
    """Three scalar updates: every division by a computed value is by one of three
    innovation variances S (no determinant, no adjugate; the wrap divides by 2π)."""
    import re

    text = (layout.GENERATED / layout.PYTHON.folder / f"{layout.ESTIMATOR_BASENAME}.py").read_text()
    body = text.split("def estimator_update_pose")[1].split("\ndef ")[0]
    assert len(set(re.findall(r" / (_t\w+)", body))) == 3
