"""The sampled loop records the controller's array estimates (the skid law's a_hat_lr and
p_hat), checked against the generated Python controller kernel, which the C did not run."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest

from trackslip_gen import api_spec, contract, layout
from trackslip_gen.cli import main
from trackslip_gen.sim import config
from trackslip_gen.sim.loop import ROW
from trackslip_gen.sim.run import simulate, summary
from trackslip_gen.sim.sil import estimates_layout, law_estimates

SKID = ["controller.law=skid", "controller.period=0.001", "sim.output_dt=0.001", "sim.t_end=0.4"]


def _model():
    spec = importlib.util.spec_from_file_location("model", layout.GENERATED / "python" / "trackslip_model.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _law_values(fields: tuple[api_spec.Field, ...], source: str, s: config.Scenario) -> list[float]:
    """The values ``fields`` of the skid law take, in its kernel's layout (api_spec.used)."""
    every = dict(zip((f.name for f in fields), contract.SOURCES[source].scenario(s), strict=True))
    return [every[f.name] for f in api_spec.used(fields, "skid")]


def test_the_layout_is_the_skid_laws_array_estimates():
    assert estimates_layout().fields == (("a_hat_lr", 2), ("p_hat", 12))
    assert law_estimates("skid") == [("a_hat_lr", 2), ("p_hat", 12)]
    assert law_estimates("corrected") == [] and law_estimates("paper") == []


def test_each_recorded_estimate_is_the_last_one_stepped_by_the_python_kernel():
    s = config.load("paper-circular", SKID)
    result = simulate(s, "c")
    a, p_hat = result.estimate("a_hat_lr"), result.estimate("p_hat")
    assert (a[0] == s.initial.a_hat).all() and (p_hat[0] == 0).all()  # ctl_init's
    model = _model()
    col = {name: result.rows[:, ROW.index(name)] for name in ROW}
    p, gains = _law_values(api_spec.PARAMS, "p", s), _law_values(api_spec.GAINS, "gains", s)
    plant_p = (s.plant.b, s.plant.r, s.plant.m, s.plant.I)
    period, (a_min, a_max) = s.controller.period, (s.controller.a_min, s.controller.a_max)
    moved = 0
    for k in range(len(a) - 1):
        q = [col["X"][k], col["Y"][k], col["psi"][k]]
        xi = [col["omega_L"][k], col["omega_R"][k]]
        eta = model.body_velocity(xi, col["i"][k], plant_p)
        qr = [col["X_r"][k], col["Y_r"][k], col["psi_r"][k]]
        _, a_dot, p_dot, _ = model.controller_skid(q, xi, eta, qr, [s.reference.v_r, s.reference.omega_r],
                                                   [0.0, 0.0], a[k], p_hat[k], gains, p)
        np.testing.assert_allclose(a[k + 1], np.clip(a[k] + period * a_dot, a_min, a_max), rtol=1e-12)
        np.testing.assert_allclose(p_hat[k + 1], p_hat[k] + period * p_dot, rtol=1e-10, atol=1e-15)
        moved += bool((a[k + 1] != a[k]).any())
    assert moved > len(a) // 2  # the estimates adapt: the comparison is not of constants


def test_a_skid_run_writes_its_estimates_and_a_single_slip_run_does_not(tmp_path, capsys):
    assert main(["simulate", "--scenario", "paper-circular", *(x for o in SKID for x in ("--set", o)),
                 "--out", str(tmp_path / "skid"), "--no-figures", "--quiet"]) == 0
    assert "a_hat_lr = (" in capsys.readouterr().out  # its own estimates, not the unused a_hat
    table = np.loadtxt(tmp_path / "skid" / layout.ESTIMATES_FILE, delimiter=",", skiprows=1)
    header = (tmp_path / "skid" / layout.ESTIMATES_FILE).read_text().splitlines()[0].split(",")
    assert header == ["t", "a_hat_lr_0", "a_hat_lr_1", *(f"p_hat_{k}" for k in range(12))]
    s = config.load("paper-circular", SKID)
    result = simulate(s, "c")
    np.testing.assert_array_equal(table[:, 1:3], result.estimate("a_hat_lr"))
    assert summary(result)["final"]["a_hat_lr"] == result.estimate("a_hat_lr")[-1].tolist()
    sampled = simulate(config.load("paper-circular", ["controller.period=0.001", "sim.t_end=0.1"]), "c")
    assert sampled.adapted_estimates() == [] and "a_hat_lr_end" not in summary(sampled)["segments"][0]
    with pytest.raises(ValueError, match="recorded no array estimates"):
        simulate(config.load("paper-circular", ["sim.t_end=0.1"]), "c").estimate("a_hat_lr")
