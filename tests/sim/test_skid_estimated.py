"""The skid law without a body-velocity sensor: its sampled loop runs the skid filter's C API
(skid_est/, api_spec.FILTERS) tuned by the scenario's [skid_estimator], and what that
filter cannot do is refused with a clear error."""

from __future__ import annotations

import numpy as np
import pytest

from trackslip_gen import api_spec
from trackslip_gen.mcu import closed_loop
from trackslip_gen.mcu.errors import McuError
from trackslip_gen.sim import cdriver, config, sil
from trackslip_gen.sim.errors import ConfigError
from trackslip_gen.sim.run import simulate

SKID = ["controller.law=skid", "measurement.velocity=estimated", "controller.period=0.001",
        "sim.t_end=1"]


def test_the_skid_laws_estimated_loop_runs_the_skid_filter(monkeypatch):
    s = config.load("paper-circular", SKID)
    setup = sil.setup_array(s)
    assert list(setup[sil.setup_layout(sil.loop_filter(s)).at("est_q")]) == list(s.skid_estimator.q)
    built = []
    library = cdriver.library
    monkeypatch.setattr(cdriver, "library", lambda backend, f: built.append(f.name) or library(backend, f))
    result = simulate(s, "c")
    assert built == ["skid"] and np.isfinite(result.rows).all()
    corrected = config.load("paper-circular", ["controller.law=corrected", *SKID[1:]])
    assert sil.loop_filter(corrected).name == "slip"


@pytest.mark.parametrize("override, message", [
    ("controller.slip_source=estimator", "the skid law adapts one per track"),
    ("skid_estimator.q=[0, 0, 0, 0, 0, -1, 0]", r"skid_estimator.q\[5\] must be non-negative"),
    ("skid_estimator.sigma_xi=0", "skid_estimator.sigma_xi must be positive"),
    ("skid_estimator.sigma0=[1, 1, 1, 0, 1, 1, 1]", r"skid_estimator.sigma0\[3\] must be positive"),
])
def test_what_the_skid_filter_cannot_take_is_refused(override, message):
    with pytest.raises(ConfigError, match=message):
        config.load("paper-circular", [*SKID, override])


def test_the_firmware_refuses_the_skid_filter():
    s = config.load("paper-circular", SKID)
    with pytest.raises(McuError, match="runs the slip filter's estimator API"):
        closed_loop.config_context(s, 1, 1)


def test_each_filters_tuning_table_is_as_long_as_its_state():
    s = config.load("paper-circular")
    for f in api_spec.FILTERS:
        tuning = config.filter_tuning(s, f)
        assert len(tuning.q) == len(tuning.sigma0) == len(f.state), f.tuning
