"""The derived model exported for code generation: internal consistency and ξ̇_d."""

import math

import pytest
import sympy as sp
from trackslip_gen.derive import skid_control
from trackslip_gen.derive.model import derived_model, xi_d
from trackslip_gen.derive.symbols import a_hat_dot, xi_d_dot_L, xi_d_dot_R

PARAMS = [0.65, 0.35, 0.8, 0.0608]
GAINS = [6.0, 8.0, 6.0, 10.0, 10.0]


def _controller_args(q, qr, eta_r, a_hat, xi=(1.0, 1.3), eta=(0.45, 0.08), deta_r=(0.1, -0.05)):
    return (list(q), list(xi), list(eta), list(qr), list(eta_r), list(deta_r), a_hat, GAINS, PARAMS)


def test_xi_d_dot_is_the_time_derivative_of_xi_d_along_the_motion():
    """Move robot, reference, η_r and â for ±h and difference ξ_d: it must match ξ̇_d."""
    c = derived_model().controller
    q, qr, eta_r, a_hat = [0.2, -0.5, 0.3], [0.4, 0.1, 0.1], [0.5, 0.3], 1.2
    eta, deta_r = (0.45, 0.08), (0.1, -0.05)
    base = c.evaluate_steps(*_controller_args(q, qr, eta_r, a_hat))
    rate = float(base[a_hat_dot])
    h = 1e-6

    def xi_d_at(s):
        qs = [q[0] + s * eta[0] * math.cos(q[2]), q[1] + s * eta[0] * math.sin(q[2]), q[2] + s * eta[1]]
        qrs = [qr[0] + s * eta_r[0] * math.cos(qr[2]), qr[1] + s * eta_r[0] * math.sin(qr[2]),
               qr[2] + s * eta_r[1]]
        ers = [eta_r[0] + s * deta_r[0], eta_r[1] + s * deta_r[1]]
        values = c.evaluate_steps(*_controller_args(qs, qrs, ers, a_hat + s * rate))
        return [float(values[x]) for x in xi_d]

    ahead, behind = xi_d_at(h), xi_d_at(-h)
    numeric = [(p - m) / (2 * h) for p, m in zip(ahead, behind, strict=True)]
    assert numeric == pytest.approx([float(base[xi_d_dot_L]), float(base[xi_d_dot_R])], rel=1e-6)


def test_torque_at_the_true_slip_gives_xi_dot_equal_u():
    model = derived_model()
    a_hat = 4 / 3
    args = _controller_args([0.1, 0.2, 0.3], [0.5, 0.0, 0.2], [0.5, 0.3], a_hat)
    values = model.controller.evaluate_steps(*args)
    (tau, _, _) = model.controller.evaluate(*args)
    (xdot,) = model.plant_ode.evaluate([0.1, 0.2, 0.3, *args[1]], tau, 1 - 1 / a_hat, PARAMS)
    u = [float(values[sp.Symbol("u1", real=True)]), float(values[sp.Symbol("u2", real=True)])]
    assert xdot[3:] == pytest.approx(u, rel=1e-12)


def test_the_two_controllers_differ_only_in_the_update_law():
    model = derived_model()
    args = _controller_args([0.1, 0.2, 0.3], [0.5, 0.0, 0.2], [0.5, 0.3], 1.1)
    derived, paper = model.controller.evaluate(*args), model.controller_paper.evaluate(*args)
    assert derived[2] == paper[2]  # same errors
    assert derived[1] != paper[1]  # different â̇


def test_wrong_input_length_is_reported_with_its_name():
    with pytest.raises(ValueError, match="takes 2 inputs, got 3"):
        derived_model().reference_ode.evaluate([0, 0, 0], [1, 0], [1])
    with pytest.raises(ValueError, match="input qr needs 3"):
        derived_model().reference_ode.evaluate([0, 0], [1, 0])


def test_a_changing_slip_conserves_momentum_without_torque():
    """Physics, independently of the derivation: with τ = 0 the track thrusts vanish and
    only the lateral constraint force acts, so the body velocity (v, ω) must stay constant
    while the slip changes; the wheels speed up to keep it."""
    model = derived_model()
    x, i, di = [0.3, -0.2, 0.4, 1.1, 1.7], 0.2, 0.6
    (xdot,) = model.plant_ode_slip_rate.evaluate(x, [0.0, 0.0], i, di, PARAMS)
    h = 1e-6

    def eta(s):
        xi = [x[3] + s * xdot[3], x[4] + s * xdot[4]]
        (value,) = model.body_velocity.evaluate(xi, i + s * di, PARAMS)
        return value

    rate = [(p - m) / (2 * h) for p, m in zip(eta(h), eta(-h), strict=True)]
    assert rate == pytest.approx([0.0, 0.0], abs=1e-8)
    (constant,) = model.plant_ode.evaluate(x, [0.0, 0.0], i, PARAMS)
    assert constant[3:] == [0.0, 0.0] and xdot[3:] != [0.0, 0.0]


def test_the_skid_controllers_xi_d_dot_is_the_time_derivative_of_its_xi_d():
    """The same for the skid controller, the body skidding sideways at v_y = −dω (the ICR's
    offset x_0 = d, where its ė_c holds) and each slip estimate moving at its rate."""
    c = derived_model().controller_skid
    q, qr, eta_r, a_hat, d = [0.2, -0.5, 0.3], [0.4, 0.1, 0.1], [0.5, 0.3], [1.2, 1.5], 0.15
    (v, w), deta_r = (0.45, 0.08), (0.1, -0.05)
    gains, p_hat = [*GAINS, 4.0, 3.0], [0.1 * k - 0.5 for k in range(12)]  # γ_p, κ

    def steps(s, a):
        v_y = -d * w
        qs = [q[0] + s * (v * math.cos(q[2]) - v_y * math.sin(q[2])),
              q[1] + s * (v * math.sin(q[2]) + v_y * math.cos(q[2])), q[2] + s * w]
        qrs = [qr[0] + s * eta_r[0] * math.cos(qr[2]), qr[1] + s * eta_r[0] * math.sin(qr[2]),
               qr[2] + s * eta_r[1]]
        ers = [eta_r[0] + s * deta_r[0], eta_r[1] + s * deta_r[1]]
        return c.evaluate_steps(qs, [1.0, 1.3], [v, w], qrs, ers, list(deta_r), a, p_hat, gains,
                                [*PARAMS, d])

    base = steps(0.0, a_hat)
    rates = [float(base[x]) for x in skid_control.a_hat_dot]
    h = 1e-6
    ahead, behind = (steps(s, [a + s * r for a, r in zip(a_hat, rates, strict=True)]) for s in (h, -h))
    numeric = [float(ahead[x] - behind[x]) / (2 * h) for x in xi_d]
    assert numeric == pytest.approx([float(base[xi_d_dot_L]), float(base[xi_d_dot_R])], rel=1e-6)
