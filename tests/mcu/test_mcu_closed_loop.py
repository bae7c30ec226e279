"""The paper's linear scenario closed on emulated MCUs with each law of the API, against the
host double-precision run of the same law."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from trackslip_gen import api, mcu
from trackslip_gen.mcu import BOARD_TARGETS, closed_loop, report
from trackslip_gen.sim.config import load
from trackslip_gen.sim.errors import ConfigError

SCENARIO = load(report.SCENARIO)
LAWS = [law.name for law in api.LAWS]


@pytest.fixture(scope="module")
def build_root(toolchain: mcu.Toolchain, tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("mcu-closed-loop")


@pytest.fixture(scope="module")
def elf(build_root: Path):
    cache: dict[tuple[str, str], Path] = {}

    def _elf(target: str, law: str = "derived") -> Path:
        if (target, law) not in cache:
            cache[target, law] = closed_loop.build(target, report.scenario(law), build_root=build_root)
        return cache[target, law]

    return _elf


@pytest.fixture(scope="module")
def host() -> dict[str, list[report.HostSample]]:
    return {law: report.host_reference(report.scenario(law), closed_loop.SAMPLE_TIMES) for law in LAWS}


@pytest.mark.parametrize("law", LAWS)
@pytest.mark.parametrize("target", BOARD_TARGETS)
def test_float32_closed_loop_tracks_the_host_run(elf, host, target, law):
    outcome = closed_loop.run(target, elf(target, law), SCENARIO.sim.dt)
    assert [s.t for s in outcome.samples] == list(closed_loop.SAMPLE_TIMES)
    d = report.deviation(outcome.samples, host[law])
    assert d["max_d_a_hat"] <= report.TOLERANCE and d["max_d_posture"] <= report.TOLERANCE, d
    assert d["max_d_theta_hat"] <= report.TOLERANCE, d
    during_slip = outcome.samples[1]
    assert abs(during_slip.a_hat - 4 / 3) < 1e-3  # a = 1/(1 - 0.25) while the slip is on
    assert 0 < outcome.stack_step
    theta = [s.theta_hat for s in outcome.samples]
    if law == "corrected":  # θ̂ adapts, inside [1/a_max, 1/a_min]
        assert all(0.1 <= v < 1.0 for v in theta) and len(set(theta)) > 1
    else:
        assert theta == [1.0, 1.0, 1.0]  # 1/a_hat0, untouched by the derived law


def test_m4f_step_and_kernel_counts_are_within_budget(elf):
    target = report.BUDGET_TARGET
    step = mcu.summarize(closed_loop.count(target, elf(target), "step"))
    kernel = mcu.summarize(closed_loop.count(target, elf(target), "kernel"))
    casadi = mcu.summarize(closed_loop.count(target, elf(target), "casadi"))
    assert step.n == round(SCENARIO.sim.t_end / SCENARIO.sim.dt)
    assert kernel.n == casadi.n == step.n // closed_loop.COUNT_EVERY
    assert kernel.max <= report.BUDGETS["kernel instructions per call"]
    assert step.max <= report.BUDGETS["API step instructions per call"]
    assert kernel.median < step.median < casadi.median


def test_m4f_corrected_step_and_kernel_counts_are_within_budget(elf):
    target = report.BUDGET_TARGET
    step = mcu.summarize(closed_loop.count(target, elf(target, "corrected"), "step"))
    kernel = mcu.summarize(closed_loop.count(target, elf(target, "corrected"), "kernel"))
    derived = mcu.summarize(closed_loop.count(target, elf(target), "kernel"))
    assert kernel.n == step.n // closed_loop.COUNT_EVERY
    assert kernel.median <= report.BUDGETS["corrected kernel instructions per call (median)"]
    assert step.max <= report.BUDGETS["corrected API step instructions per call"]
    assert derived.median < kernel.median < step.median  # it is the corrected kernel counted
    assert closed_loop.regions("corrected") == ("step", "kernel")


def test_m4f_stack_bound_covers_the_painted_stack(elf):
    target = report.BUDGET_TARGET
    bound = mcu.worst_stack(elf(target), "trackslip_ctl_step")
    # both laws are compiled in: the deeper of their steps bounds the stack
    assert bound.bounded and bound.path[1][0] in {law.kernel for law in api.LAWS}, bound
    for law in LAWS:
        painted = closed_loop.run(target, elf(target, law), SCENARIO.sim.dt).stack_step
        assert painted <= bound.bytes <= report.BUDGETS["worst-case stack bytes"]


@pytest.mark.parametrize("law", api.LAWS, ids=lambda law: law.name)
def test_m4f_controller_size_and_no_heap(build_root, law):
    size = report.controller_size(report.BUDGET_TARGET, build_root, law)
    assert size["linked_text"] <= report.BUDGETS["controller text bytes"]
    assert size["linked_ram"] == 0 and size["heap_bytes"] == 0
    assert set(size["linked"]) == {"trackslip_controller.o", "trackslip_model.o"}
    assert all(name.startswith("__aeabi_") for name in size["undefined_symbols"])


@pytest.mark.parametrize("override, message", [
    ("measurement.noise_v=0.01", "without measurement noise"),
    ("controller.law=paper", "implements the laws derived, corrected"),
    ("sim.integrator=dopri5", "runs RK4"),
])
def test_firmware_config_rejects_what_it_cannot_run(override, message):
    with pytest.raises(mcu.McuError, match=message):
        closed_loop.config_context(load(report.SCENARIO, [override]), 9, 0)


def test_firmware_config_needs_the_slip_switches_on_the_step_grid():
    with pytest.raises(ConfigError, match=r"slip switches on the sim\.dt grid"):
        closed_loop.config_context(load(report.SCENARIO, ["slip.t_on=30.0005"]), 9, 0)


@pytest.mark.parametrize("override", ["slip.profile=ramp", "measurement.velocity=wheel-odometry",
                                      "measurement.delay=0.005", "controller.period=0.005"])
def test_the_sampled_loop_runs_ramps_odometry_delays_and_periods_on_the_firmware(override):
    sets = [override] if override.startswith("controller") else ["controller.period=0.001", override]
    context = closed_loop.config_context(load(report.SCENARIO, sets), 9, 0)
    assert context["steps"] == round(80 / float(context["period"]))


def test_firmware_config_starts_theta_hat_where_the_api_does():
    s = load(report.SCENARIO, ["controller.law=corrected", "initial.theta_hat=0.5"])
    with pytest.raises(mcu.McuError, match=r"starts theta_hat at 1/a_hat0 = 1.0"):
        closed_loop.config_context(s, 9, 0)
    context = closed_loop.config_context(report.scenario("corrected"), 9, 0)
    assert context["law"] == "TRACKSLIP_LAW_CORRECTED" and context["casadi"] == 0
    assert context["gains"][-1] == "0.1F"  # gamma2 reaches the firmware


@pytest.mark.parametrize("law", LAWS)
def test_an_initial_a_hat_outside_its_bounds_fails_before_anything_is_built(law, tmp_path):
    """The scenario is validated as the API's init checks it (for either law) before CasADi
    generates its C, the firmware is cross-compiled or QEMU runs: no toolchain needed."""
    s = report.scenario(law)
    s = dataclasses.replace(s, initial=dataclasses.replace(s.initial, a_hat=12.0))  # not `load`ed
    message = r"initial.a_hat must lie in \[controller.a_min, controller.a_max\] = \[1.0, 10.0\]"
    with pytest.raises(ConfigError, match=message):
        closed_loop.config_context(s, 9, 0)
    with pytest.raises(ConfigError, match=message):
        closed_loop.build(report.BUDGET_TARGET, s, build_root=tmp_path)
    assert list(tmp_path.iterdir()) == []
