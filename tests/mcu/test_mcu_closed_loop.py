"""The paper's linear scenario closed on emulated MCUs, against the host double-precision run."""

from __future__ import annotations

from pathlib import Path

import pytest

from trackslip_gen import api, mcu
from trackslip_gen.mcu import BOARD_TARGETS, closed_loop, report
from trackslip_gen.sim.config import load

SCENARIO = load(report.SCENARIO)


@pytest.fixture(scope="module")
def build_root(toolchain: mcu.Toolchain, tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("mcu-closed-loop")


@pytest.fixture(scope="module")
def elf(build_root: Path):
    cache: dict[str, Path] = {}

    def _elf(target: str) -> Path:
        if target not in cache:
            cache[target] = closed_loop.build(target, SCENARIO, build_root=build_root)
        return cache[target]

    return _elf


@pytest.fixture(scope="module")
def host() -> list[report.HostSample]:
    return report.host_reference(SCENARIO, closed_loop.SAMPLE_TIMES)


@pytest.mark.parametrize("target", BOARD_TARGETS)
def test_float32_closed_loop_tracks_the_host_run(elf, host, target):
    outcome = closed_loop.run(target, elf(target), SCENARIO.sim.dt)
    assert [s.t for s in outcome.samples] == list(closed_loop.SAMPLE_TIMES)
    d = report.deviation(outcome.samples, host)
    assert d["max_d_a_hat"] <= report.TOLERANCE and d["max_d_posture"] <= report.TOLERANCE, d
    during_slip = outcome.samples[1]
    assert abs(during_slip.a_hat - 4 / 3) < 1e-3  # a = 1/(1 - 0.25) while the slip is on
    assert 0 < outcome.stack_step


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


def test_m4f_stack_bound_covers_the_painted_stack(elf):
    target = report.BUDGET_TARGET
    bound = mcu.worst_stack(elf(target), "trackslip_ctl_step")
    # both laws are compiled in: the deeper of their steps bounds the stack
    assert bound.bounded and bound.path[1][0] in {law.kernel for law in api.LAWS}, bound
    painted = closed_loop.run(target, elf(target), SCENARIO.sim.dt).stack_step
    assert painted <= bound.bytes <= report.BUDGETS["worst-case stack bytes"]


@pytest.mark.parametrize("law", api.LAWS, ids=lambda law: law.name)
def test_m4f_controller_size_and_no_heap(build_root, law):
    size = report.controller_size(report.BUDGET_TARGET, build_root, law)
    assert size["linked_text"] <= report.BUDGETS["controller text bytes"]
    assert size["linked_ram"] == 0 and size["heap_bytes"] == 0
    assert set(size["linked"]) == {"trackslip_controller.o", "trackslip_model.o"}
    assert all(name.startswith("__aeabi_") for name in size["undefined_symbols"])


@pytest.mark.parametrize("override, message", [
    ("slip.profile=ramp", "holds the slip constant"),
    ("controller.law=paper", "derived update law"),
    ("measurement.velocity=wheel-odometry", "true body velocity"),
    ("slip.t_on=30.0005", "on the step grid"),
])
def test_firmware_config_rejects_what_it_cannot_run(override, message):
    with pytest.raises(mcu.McuError, match=message):
        closed_loop.config_context(load(report.SCENARIO, [override]), 9, 0)
