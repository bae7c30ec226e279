"""The paper's linear scenario closed on emulated MCUs with each law of the API, against the
host double-precision run of the same law."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from trackslip_gen import api, mcu
from trackslip_gen.mcu import BOARD_TARGETS, closed_loop, report
from trackslip_gen.sim import sil
from trackslip_gen.sim.config import load
from trackslip_gen.sim.errors import ConfigError

# its module fixtures are expensive: the module runs on one pytest-xdist worker
pytestmark = pytest.mark.xdist_group("mcu-closed-loop")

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
    assert 0 < outcome.stack_step
    if law == "skid":  # its estimates are one per track (not sampled): â, θ̂ stay a_hat0, 1/a_hat0
        assert [(s.a_hat, s.theta_hat) for s in outcome.samples] == [(1.0, 1.0)] * 3
        return
    during_slip = outcome.samples[1]
    assert abs(during_slip.a_hat - 4 / 3) < 1e-3  # a = 1/(1 - 0.25) while the slip is on
    theta = [s.theta_hat for s in outcome.samples]
    if law == "corrected":  # θ̂ adapts, inside [1/a_max, 1/a_min]
        assert all(0.1 <= v < 1.0 for v in theta) and len(set(theta)) > 1
    else:
        assert theta == [1.0, 1.0, 1.0]  # 1/a_hat0, untouched by the derived law


@pytest.mark.parametrize("law", [law for law in LAWS if law != "derived"])
def test_m4f_counts_of_the_other_laws_are_within_budget(elf, law):
    target = report.BUDGET_TARGET
    step = mcu.summarize(closed_loop.count(target, elf(target, law), "step"))
    kernel = mcu.summarize(closed_loop.count(target, elf(target, law), "kernel"))
    stat, kernel_limit = report.OTHER_KERNEL_BUDGETS[law]
    assert kernel.n == step.n // closed_loop.COUNT_EVERY > 0
    assert getattr(kernel, stat) <= kernel_limit
    assert step.max <= report.BUDGETS[f"{law} API step instructions per call"]
    assert kernel.median < step.median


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
    assert closed_loop.regions(report.scenario("corrected")) == ("step", "kernel")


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
    # the EABI's helpers, and what GCC needs of any freestanding C library (its manual,
    # "C Language": memcpy, memmove, memset, memcmp; -Os turns the skid law's zeroing of its
    # 24 estimates and rates into memset): no libm, no stdio, no heap
    assert all(name.startswith("__aeabi_") or name in ("memcpy", "memmove", "memset", "memcmp")
               for name in size["undefined_symbols"]), size["undefined_symbols"]


@pytest.mark.parametrize("override, message", [
    ("measurement.noise_v=0.01", "without measurement noise"),
    ("sim.integrator=dopri5", "runs RK4"),
])
def test_firmware_config_rejects_what_it_cannot_run(override, message):
    with pytest.raises(mcu.McuError, match=message):
        closed_loop.config_context(load(report.SCENARIO, [override]), 9, 0)


def test_firmware_config_refuses_a_law_the_api_does_not_implement():
    """The one check of config.validate(api=True), as for the sampled loop on the host."""
    with pytest.raises(ConfigError, match=r"API implements the laws derived, corrected, skid, not "
                                          r"controller\.law = 'paper'"):
        closed_loop.config_context(load(report.SCENARIO, ["controller.law=paper"]), 9, 0)


def test_firmware_config_needs_the_slip_switches_on_the_step_grid():
    with pytest.raises(ConfigError, match=r"slip switches on the sim\.dt grid"):
        closed_loop.config_context(load(report.SCENARIO, ["slip.t_on=30.0005"]), 9, 0)


# What each option changes in the firmware's configuration, and to what.
CARRIED = {
    "slip.profile=ramp": {"segments": [["0.0", "0.0", "0.0"], ["30.0", "0.0", "0.25"],
                                       ["31.0", "0.25", "0.0"], ["60.0", "0.25", "(-0.25)"],
                                       ["61.0", "0.0", "0.0"]]},
    "measurement.velocity=wheel-odometry": {"velocity": 1},
    "measurement.delay=0.005": {"delay": 5},
    "controller.period=0.005": {"dt": "0.005F", "period": "0.005", "substeps": 5, "steps": 16000,
                                "samples": [5800, 11800, 15800]},
}


@pytest.mark.parametrize("override", CARRIED)
def test_the_firmware_config_carries_ramps_odometry_delays_and_periods(override):
    """Each option of the sampled loop reaches closed_loop_config.h, and nothing else changes
    (the configuration only: the firmware is run on the paper's scenarios above)."""
    base = closed_loop.config_context(load(report.SCENARIO, ["controller.period=0.001"]), 9, 0)
    sets = [override] if override.startswith("controller") else ["controller.period=0.001", override]
    context = closed_loop.config_context(load(report.SCENARIO, sets), 9, 0)
    changed = {k: context[k] for k in context if context[k] != base[k]}
    if "segments" in changed:  # time, level, rate of each segment
        changed["segments"] = [row[:3] for row in changed["segments"]]
    assert changed == CARRIED[override]


def test_firmware_config_starts_theta_hat_where_the_api_does():
    s = load(report.SCENARIO, ["controller.law=corrected", "initial.theta_hat=0.5"])
    with pytest.raises(ConfigError, match=r"API starts theta_hat at 1/initial.a_hat = 1.0"):
        closed_loop.config_context(s, 9, 0)
    context = closed_loop.config_context(report.scenario("corrected"), 9, 0)
    assert context["law"] == "TRACKSLIP_LAW_CORRECTED" and context["casadi"] == 0
    assert context["gains"][5] == "0.1F"  # gamma2 reaches the firmware


@pytest.mark.parametrize("law", LAWS)
def test_an_initial_a_hat_outside_its_bounds_fails_before_anything_is_built(law, tmp_path):
    """The scenario is validated as the API's init checks it (for either law) before CasADi
    generates its C, the firmware is cross-compiled or QEMU runs: no toolchain needed."""
    s = report.scenario(law)
    s = dataclasses.replace(s, initial=dataclasses.replace(s.initial, a_hat=12.0))  # not `load`ed
    c = s.controller
    message = rf"initial.a_hat must lie in \[controller.a_min, controller.a_max\] = \[{c.a_min}, {c.a_max}\]"
    with pytest.raises(ConfigError, match=message):
        closed_loop.config_context(s, 9, 0)
    with pytest.raises(ConfigError, match=message):
        closed_loop.build(report.BUDGET_TARGET, s, build_root=tmp_path)
    assert list(tmp_path.iterdir()) == []


# -- the estimated loop (measurement.velocity = estimated) ------------------------------------

@pytest.fixture(scope="module")
def estimated_elf(build_root: Path):
    cache: dict[str, Path] = {}

    def _elf(source: str) -> Path:
        if source not in cache:
            cache[source] = closed_loop.build(report.BUDGET_TARGET, report.estimated_scenario(source),
                                              build_root=build_root)
        return cache[source]

    return _elf


@pytest.mark.parametrize("source", report.SLIP_SOURCES)
def test_the_estimated_loop_on_the_m4f_matches_the_host_c_f32_run(estimated_elf, source):
    """The same sampled loop, estimator, sensors and noise stream on both: what remains is the
    compilers' (FMA contraction on the M4F, libm's log/sin/cos under the noise)."""
    s = report.estimated_scenario(source)
    outcome = closed_loop.run(report.BUDGET_TARGET, estimated_elf(source), closed_loop.control_period(s))
    host = report.host_reference(s, closed_loop.SAMPLE_TIMES, "c_f32")
    d = report.estimated_deviation(outcome.samples, host)
    assert max(d["max_d_pose"], d["max_d_a_hat"], d["max_d_posture"]) <= report.ESTIMATED_TOLERANCE, d
    assert abs(outcome.samples[1].a_hat - 4 / 3) < 0.02 * 4 / 3  # the slip segment's a, found
    # another noise stream on the host is further off than the tolerance: the firmware's
    # sensors are the host's, sample for sample
    other = report.host_reference(load(s.name, ["measurement.velocity=estimated",
                                                f"controller.slip_source={source}",
                                                "measurement.seed=1"]),
                                  closed_loop.SAMPLE_TIMES, "c_f32")
    assert report.estimated_deviation(outcome.samples, other)["max_d_pose"] > report.ESTIMATED_TOLERANCE


@pytest.mark.slow  # every instruction of 80,000 periods counted under QEMU
def test_m4f_estimator_calls_and_the_whole_period_are_counted(estimated_elf):
    s = report.estimated_scenario(report.SLIP_SOURCES[0])
    elf = estimated_elf(report.SLIP_SOURCES[0])
    counts = {r: closed_loop.count(report.BUDGET_TARGET, elf, r) for r in closed_loop.regions(s)}
    steps = round(s.sim.t_end / s.sim.dt)
    assert len(counts["estimator_predict"]) == steps - 1  # none before the first period
    assert len(counts["estimator_update_pose"]) == steps // 100  # 10 Hz fixes at 1 kHz
    fix, no_fix = closed_loop.step_instructions(s, counts)
    assert len(fix) + len(no_fix) == steps
    predict, pose = (mcu.summarize(counts[f"estimator_{c}"]) for c in ("predict", "update_pose"))
    assert 0 < predict.median < pose.median  # the fix's update is the costly call
    assert max(no_fix) <= report.BUDGETS[
        "estimator + controller instructions per period without a pose fix (max)"]
    assert max(fix) <= report.BUDGETS["estimator + controller instructions per period with a pose fix (max)"]
    assert min(fix) >= max(no_fix) and max(no_fix) > max(counts["step"])


def test_the_period_count_adds_each_periods_calls():
    s = load(report.ESTIMATED_SCENARIO, ["measurement.velocity=estimated", "measurement.pose_rate=500",
                                         "sim.t_end=0.005"])  # a fix every 2nd period
    counts = {"step": [10, 11, 12, 13, 14], "estimator_predict": [100, 200, 300, 400],
              "estimator_update_gyro": [1, 1, 1, 1, 1], "estimator_output": [0, 0, 0, 0, 0],
              "estimator_update_pose": [1000, 2000, 3000]}
    assert closed_loop.step_instructions(s, counts) == ([1011, 2213, 3415], [112, 314])
    counts["estimator_update_pose"] = [1000, 2000]
    with pytest.raises(mcu.McuError, match=r"got \{'estimator_update_pose': 2\}"):
        closed_loop.step_instructions(s, counts)


@pytest.mark.parametrize("source", report.SLIP_SOURCES)
def test_the_firmware_takes_the_sensors_and_the_filter_from_the_host_setup(source):
    s = load(report.ESTIMATED_SCENARIO, ["measurement.velocity=estimated", "measurement.pose_rate=50",
                                         f"controller.slip_source={source}", "measurement.seed=7",
                                         "measurement.gyro_bias=0.003", "estimator.q=[0,0,0,1e-4,0]"])
    context = closed_loop.config_context(s, 9, 0)
    assert context["velocity"] == sil.VELOCITY_MODES["estimated"]
    assert context["pose_every"] == 20 and context["seed"] == 7 and context["gyro_bias"] == "0.003"
    assert context["certainty"] == (source == "estimator")
    assert context["est_q"] == ["0.0", "0.0", "0.0", "0.0001", "0.0"]
    assert context["est_sigma0"] == ["0.01", "0.01", "0.01", "0.2", "0.01"]
    assert closed_loop.regions(s)[-4:] == tuple(f"estimator_{c}" for c in closed_loop.ESTIMATOR_CALLS)


def test_a_true_velocity_period_need_not_divide_the_pose_rate():
    """No pose fixes without the estimator: 1/pose_rate = 0.1 s need not be a whole number
    of periods of 3 ms."""
    s = load(report.SCENARIO, ["controller.period=0.003", "sim.t_end=0.03"])
    context = closed_loop.config_context(s, 9, 0)
    assert context["velocity"] == sil.VELOCITY_MODES["true"] and context["steps"] == 10


def test_m4f_estimator_calls_fit_their_stack_budget(estimated_elf):
    elf = estimated_elf(report.SLIP_SOURCES[0])
    for entry in report.EST_ENTRIES:
        bound = mcu.worst_stack(elf, entry)
        assert bound.bounded and 0 < bound.bytes <= report.BUDGETS["estimator worst-case stack bytes"], \
            (entry, bound)
