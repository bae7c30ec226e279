"""trackslip_sim_batch: many DOPRI5 runs in one call, measured in C, equal to the metrics of
`simulate`'s rows; its failures are simulate's errors; its layouts are the driver's."""

from __future__ import annotations

import math
import re

import pytest

from trackslip_gen.sim import batch, cdriver, config, records
from trackslip_gen.sim.errors import DivergenceError
from trackslip_gen.sim.run import simulate
from trackslip_gen.sweep import metrics

FAST = ["sim.integrator=dopri5", "sim.rtol=1e-8", "sim.atol=1e-8", "sim.t_end=3"]
RUNS = {
    "paper-linear, 80 s": ("paper-linear", ["sim.integrator=dopri5", "sim.rtol=1e-8",
                                            "sim.atol=1e-8", "slip.level=0.4", "plant.m=0.9"]),
    # segments shorter than the last second: the t = 0 row is in the first one's window
    "short segments, corrected, clamped": ("paper-circular", [
        *FAST, "controller.law=corrected", "controller.gamma2=10", "slip.t_on=0.4",
        "slip.t_off=1.1", "slip.level=0.3"]),
    "sinusoid, odometry, paper's law, saturated": ("paper-circular", [
        *FAST, "slip.profile=sinusoid", "slip.t_on=0.2", "slip.t_off=1.7", "slip.level=0.2",
        "slip.amplitude=0.1", "slip.period=0.5", "sim.output_dt=0.003", "controller.law=paper",
        "measurement.velocity=wheel-odometry", "controller.tau_max=2", "plant.I=0.07"]),
    "one segment": ("paper-linear", [*FAST, "slip.level=0", "slip.t_on=0", "slip.t_off=0"]),
    # starting on the reference at its speed: the largest torque answers the slip step at
    # 60 s, between the 10 ms rows, where the accepted steps are denser
    "peak mid-run": ("paper-linear", ["sim.integrator=dopri5", "sim.rtol=1e-8", "sim.atol=1e-8",
                                      "initial.q=[0,0,0]", "initial.xi=[1.4285714,1.4285714]",
                                      "slip.level=0.4", "slip.rise=0.05"]),
}
FAILING = {
    "min step": ("paper-linear", [*FAST, "controller.gamma=1e12"]),
    "max steps": ("paper-linear", [*FAST, "sim.max_steps=20"]),
    "diverged": ("paper-linear", [*FAST, "sim.state_bound=3"]),
}


PEAK_REL = 1e-2


def expected(s: config.Scenario, backend: str) -> dict:
    try:
        return metrics.of_result(simulate(s, backend))
    except DivergenceError as error:
        return {"error": str(error), "t": error.t}


@pytest.mark.parametrize("backend", ["c", "c_f32"])
def test_a_batch_measures_each_run_as_the_rows_of_simulate(backend):
    scenarios = [config.load(base, sets) for base, sets in {**RUNS, **FAILING}.values()]
    outcomes = batch.run(scenarios, backend, metrics.LAST_SECOND)
    assert len(outcomes) == len(scenarios)
    for name, s, outcome in zip({**RUNS, **FAILING}, scenarios, outcomes, strict=True):
        want = expected(s, backend)
        if name in FAILING:
            assert outcome.failure is not None, name
            assert (str(outcome.failure), outcome.failure.t) == (want["error"], want["t"]), name
            assert math.isnan(outcome.peak_abs_tau) and outcome.segments == ()
            continue
        assert outcome.failure is None, name
        got = metrics.of_outcome(outcome)
        assert got.keys() == want.keys(), name
        for key, value in want.items():  # the same rows, the same arithmetic: equal
            if key != "peak_abs_tau":
                assert got[key] == value or (value != value and got[key] != got[key]), (name, key)
        # the peak over the accepted steps (and the window rows) against the peak over all
        # of simulate's rows: the two sample one torque at different times
        assert got["peak_abs_tau"] == pytest.approx(want["peak_abs_tau"], rel=PEAK_REL), name
        if name == "peak mid-run":
            assert got["peak_abs_tau"] > want["peak_abs_tau"]


def test_the_failures_are_each_of_the_drivers_codes():
    reasons = {name: str(batch.run([config.load(*FAILING[name])], "c", 1.0)[0].failure)
               for name in FAILING}
    assert "step size fell below sim.min_step" in reasons["min step"]
    assert "sim.max_steps = 20" in reasons["max steps"]
    assert "sim.state_bound = 3" in reasons["diverged"]


def test_only_the_c_backends_dopri5_with_a_continuous_controller_is_batched():
    s = config.load("paper-linear", FAST)
    assert batch.batchable(s, "c") and batch.batchable(s, "c_f32")
    assert not batch.batchable(s, "python") and not batch.batchable(s, "casadi")
    assert not batch.batchable(config.load("paper-linear", ["sim.t_end=3"]), "c")  # rk4
    sampled = config.load("paper-linear", ["sim.t_end=3", "controller.period=0.01"])
    assert not batch.batchable(sampled, "c")
    with pytest.raises(ValueError, match="cannot run batched on python"):
        batch.run([s], "python", 1.0)


def test_the_driver_is_rendered_with_the_layouts_of_one_definition():
    source = cdriver.driver_source("c")
    for name, value in records.context():
        assert re.search(rf"^#define {name} {value}$", source, re.MULTILINE), name
    n_constants = int(re.search(r"^#define SIM_NC (\d+)", source, re.MULTILINE).group(1))
    assert records.RUN.at("constants").stop - records.RUN.at("constants").start == n_constants
    with pytest.raises(KeyError, match="RUN has no field 'speed'"):
        records.RUN.at("speed")
