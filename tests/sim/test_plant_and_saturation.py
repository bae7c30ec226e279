"""Model mismatch ([plant]: the true robot) and torque saturation (controller.tau_max)."""

from __future__ import annotations

import numpy as np
import pytest

from trackslip_gen.sim import binder, config
from trackslip_gen.sim.errors import ConfigError
from trackslip_gen.sim.loop import ROW
from trackslip_gen.sim.run import simulate, summary

TAU = slice(ROW.index("tau_L"), ROW.index("tau_R") + 1)
SHORT = ["sim.t_end=2", "sim.output_dt=0.001"]


def test_the_plant_defaults_to_the_robot_and_follows_it():
    s = config.load("paper-linear", ["robot.m=3"])
    assert (s.plant.b, s.plant.r, s.plant.m, s.plant.I) == (s.robot.b, s.robot.r, 3.0, s.robot.I)
    mismatch = config.load("paper-linear", ["plant.m=3"])
    assert mismatch.plant.m == 3.0 and mismatch.robot.m != 3.0
    assert "[plant]" in binder.dumps(mismatch)


@pytest.mark.parametrize("backend", ["c", "c_f32", "python"])
def test_a_plant_equal_to_the_robot_changes_nothing_and_a_heavier_one_does(backend):
    s = config.load("paper-linear", SHORT)
    r = s.robot
    same = [*SHORT, f"plant.b={r.b}", f"plant.r={r.r}", f"plant.m={r.m}", f"plant.I={r.I}"]
    base = simulate(s, backend).rows
    assert np.array_equal(simulate(config.load("paper-linear", same), backend).rows, base)
    heavy = simulate(config.load("paper-linear", [*SHORT, f"plant.m={1.2 * r.m}"]), backend).rows
    assert np.abs(heavy - base).max() > 1e-3


def test_the_plant_and_its_sensor_take_the_true_robot_and_the_controller_its_belief():
    """ż of the generated closed loop is the plant at p_plant under the controller's τ, the
    controller fed η = T(i)ξ of the true robot and computing with the believed p."""
    from trackslip_gen import committed
    from trackslip_gen.sim.loop import Loop, initial_state, python_closed_loop

    m = committed.python_module()
    s = config.load("paper-circular", ["plant.m=1.1", "plant.b=0.7", "plant.I=0.05"])
    c = dict(Loop.of(s).constants)
    assert c["p_plant"] != c["p"]
    z = initial_state(s) + np.linspace(0.1, 0.5, 10)
    eta = m.body_velocity(z[3:5], 0.25, c["p_plant"])
    tau, a_hat_dot, e = m.controller(z[0:3], z[3:5], eta, z[5:8], c["eta_r"], c["deta_r"], z[8],
                                     c["gains"], c["p"])
    xdot = m.plant_ode_slip_rate(z[0:5], tau, 0.25, 0.0, c["p_plant"])
    zdot, e_loop, tau_loop = python_closed_loop(Loop.of(s))(0.25, 0.0, None, z)
    assert np.array_equal(zdot[0:5], xdot) and np.array_equal(tau_loop, tau)
    assert np.array_equal(e_loop, e) and zdot[8] == a_hat_dot


@pytest.mark.slow
@pytest.mark.parametrize("backend", ["c", "c_f32", "python", "casadi"])
def test_the_torque_is_saturated_on_every_backend(backend):
    sets = ["controller.law=corrected", "controller.gamma2=10", *SHORT]
    free = summary(simulate(config.load("paper-circular", sets), backend))["peak_abs_tau"]
    capped = simulate(config.load("paper-circular", [*sets, "controller.tau_max=5"]), backend)
    assert free > 10 and summary(capped)["peak_abs_tau"] == 5.0
    assert np.any(np.abs(capped.rows[:, TAU]) == 5.0)


def test_the_sampled_loop_saturates_in_the_api():
    sets = ["controller.law=corrected", "controller.gamma2=10", "controller.period=0.001",
            "controller.tau_max=5", *SHORT]
    assert summary(simulate(config.load("paper-circular", sets), "c"))["peak_abs_tau"] == 5.0


@pytest.mark.parametrize(("override", "message"), [
    ("plant.m=-1", "plant.m must be positive"),
    ("plant.I=0", "plant.I must be positive"),
    ("controller.tau_max=-1", "controller.tau_max must be non-negative"),
    ("plant.mass=2", "plant.mass"),
])
def test_bad_plant_and_limits_are_named(override, message):
    with pytest.raises(ConfigError, match=message):
        config.load("paper-linear", [override])
