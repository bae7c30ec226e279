"""The closed-loop firmware (templates/mcu/closed_loop.c): a scenario run on an emulated MCU.

`build` renders the scenario (its controller.law, derived or corrected, is the API's law)
into ``closed_loop_config.h``, writes CasADi's own C for the derived controller
(``casadi_real = float``, for comparison) and links them with the controller API, the
kernels and the kernel calls (``trackslip_kernel_calls.h``) and the estimator API and its
kernels of generated/c_f32/; `run` returns what the firmware printed, `count` the
instructions of one of its `REGIONS` and `step_instructions` those of a whole control period
of the estimated loop.
"""

from __future__ import annotations

import dataclasses
import struct
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np

from trackslip_gen import api_spec, layout
from trackslip_gen.emit.c import literal
from trackslip_gen.functions import model_functions
from trackslip_gen.sim import profile, sil
from trackslip_gen.sim.cdriver import fixed_context
from trackslip_gen.sim.config import Scenario, multiple, validate
from trackslip_gen.tableau import RK4
from trackslip_gen.templating import render

from .count import count_instructions
from .errors import McuError
from .firmware import build_firmware
from .run import parse_metrics, run_firmware
from .targets import Target, get_target

FIRMWARE = "closed_loop.c"
SIL_HEADER = "trackslip_sil.h"  # the sampled loop, templates/sim/sil.c.j2
CONFIG = "closed_loop_config.h"
CASADI_NAME = "casadi_trackslip_controller"
GENERATED_F32 = layout.C_FLOAT.directory()
API_SOURCES = (f"{layout.API_BASENAME}.c", f"{layout.MODEL_BASENAME}.c")
# The estimator API and its kernels: the sampled loop's text calls them (SIL_ESTIMATED).
EST_SOURCES = (f"{layout.EST_API_BASENAME}.c", f"{layout.ESTIMATOR_BASENAME}.c")
SAMPLE_TIMES = (29.0, 59.0, 79.0)
COUNT_EVERY = 100
# Counted regions: the API step (every step), the kernel alone and CasADi's controller
# (every COUNT_EVERY-th step, on the step's inputs; CasADi's for the derived law only), and
# with measurement.velocity = estimated each of sil_estimate's ESTIMATOR_CALLS
# (SIL_ESTIMATOR_BEGIN/END; "output" includes certainty equivalence's trackslip_ctl_set_slip).
ESTIMATOR_CALLS = ("predict", "update_gyro", "update_pose", "output")
REGIONS = {
    "step": ("trackslip_bench_begin", "trackslip_bench_end"),
    "kernel": ("trackslip_kernel_begin", "trackslip_kernel_end"),
    "casadi": ("trackslip_casadi_begin", "trackslip_casadi_end"),
    **{f"estimator_{call}": (f"cl_estimator_{call}_begin", f"cl_estimator_{call}_end")
       for call in ESTIMATOR_CALLS},
}
CASADI_LAW = "derived"


def regions(s: Scenario) -> tuple[str, ...]:
    """The REGIONS the firmware of scenario s brackets: CasADi's under its law only, the
    estimator's with the estimated velocity only."""
    return tuple(r for r in REGIONS
                 if (r != "casadi" or s.controller.law == CASADI_LAW)
                 and (not r.startswith("estimator_") or s.measurement.velocity == "estimated"))


@dataclass(frozen=True)
class Sample:
    """The loop at step k (t = k·dt): â and θ̂ before the step, the tracking error e, the
    torque."""

    k: int
    t: float
    a_hat: float
    theta_hat: float
    e: tuple[float, ...]
    tau: tuple[float, float]
    q: tuple[float, float, float]  # the plant's pose (X, Y, ψ)
    a_hat_lr: tuple[float, float]  # the skid law's â_L, â_R before the step


@dataclass(frozen=True)
class Outcome:
    """What one run printed: the samples, the final plant state, â and θ̂, one step's stack."""

    samples: tuple[Sample, ...]
    final_x: tuple[float, ...]
    final_a_hat: float
    final_theta_hat: float
    stack_step: int


def casadi_controller(outdir: Path) -> tuple[Path, int, int]:
    """CasADi's own C for trackslip_controller, renamed CASADI_NAME, with casadi_real float;
    returns (source, sz_arg, sz_w)."""
    f = model_functions()["trackslip_controller"]
    g = ca.Function(CASADI_NAME, f.sx_in(), f.call(f.sx_in()), f.name_in(), f.name_out())
    generator = ca.CodeGenerator(f"{CASADI_NAME}.c", {"casadi_real": "float"})
    generator.add(g)
    outdir.mkdir(parents=True, exist_ok=True)
    generator.generate(f"{outdir}/")
    return outdir / f"{CASADI_NAME}.c", g.sz_arg(), g.sz_w()


def control_period(s: Scenario) -> float:
    """How often the firmware steps the API: controller.period, or sim.dt for a scenario
    with a continuous controller."""
    return s.controller.period or s.sim.dt


def host_setup(s: Scenario, period: float) -> dict[str, np.ndarray]:
    """What the host run of s at the firmware's period passes its loop (`sil.setup_array`),
    by `sil.setup_layout` field: the firmware takes from it the controller's robot, gains,
    limits, reference and a_hat0, the plant's robot, the sensors' and the filter's values (one
    marshalling of the scenario, `sil.setup_array`'s)."""
    sampled = dataclasses.replace(s, controller=dataclasses.replace(s.controller, period=period))
    values, setup = sil.setup_array(sampled), sil.setup_layout()
    return {name: values[setup.at(name)] for name, _ in setup.fields}


def _steps(t: float, dt: float, what: str) -> int:
    k = multiple(t, dt)
    if k is None:
        raise McuError(f"the closed-loop firmware needs {what} on the step grid: t = {t!r} is "
                       f"not a multiple of sim.dt = {dt!r}")
    return k


def config_context(s: Scenario, casadi_sz_arg: int, casadi_sz_w: int) -> dict:
    """The template context of closed_loop_config.h for scenario s: first `validate`d for
    the controller API (ConfigError), then checked for what the firmware runs (McuError)."""
    validate(s, api=True)
    if s.sim.integrator != "rk4" or s.measurement.noise_v or s.measurement.noise_omega:
        raise McuError(f"scenario {s.name}: the closed-loop firmware runs RK4 without "
                       "measurement noise")
    if sil.loop_filter(s) != api_spec.FILTERS[0]:
        raise McuError(f"scenario {s.name}: the closed-loop firmware runs the slip filter's "
                       f"estimator API; law {s.controller.law}'s estimated loop runs the "
                       f"{sil.loop_filter(s).name} filter, on the host only")
    law = api_spec.LAW_BY_NAME[s.controller.law]
    t_end, period = s.sim.t_end, control_period(s)
    segments = sil.segments_array(s, profile.segments(s.slip, t_end))

    def f32(values: np.ndarray) -> list[str]:
        return [literal(float(v), "float") for v in values]

    def f64(values: np.ndarray) -> list[str]:
        return [literal(float(v), "double") for v in values]

    setup = host_setup(s, period)  # after the firmware's own checks, for their errors
    return {
        "scenario": s.name,
        "law": law.macro,
        "law_name": law.name,
        "kernel": law.kernel,
        "casadi": int(law.name == CASADI_LAW),
        "dt": literal(period, "float"),
        "period": literal(period, "double"),
        "substeps": _steps(period, s.sim.dt, "controller.period"),
        "delay": _steps(s.measurement.delay, period, "measurement.delay"),
        "velocity": int(setup["velocity"][0]),
        "pose_every": int(setup["pose_every"][0]),
        "pose_sigma": f64(setup["pose_sigma"]),
        "gyro_sigma": literal(float(setup["gyro_sigma"][0]), "double"),
        "gyro_bias": literal(float(setup["gyro_bias"][0]), "double"),
        "certainty": int(setup["certainty"][0]),
        "est_q": f64(setup["est_q"]),
        "est_sigma0": f64(setup["est_sigma0"]),
        "est_sigma_xi": literal(float(setup["est_sigma_xi"][0]), "double"),
        "est_a_hat0": literal(float(setup["a_hat0"][0]), "double"),
        "seed": sil.seed_of(setup["seed"]),
        "plant_p": f32(setup["plant_p"]),
        "segments": [[literal(float(v), "double") for v in row] for row in segments],
        "steps": _steps(t_end, period, "sim.t_end"),
        "params": f32(setup["params"]),
        "gains": f32(setup["gains"]),
        "limits": f32(setup["limits"]),
        "qr": f32(setup["qr"]),
        "eta_r": f32(setup["eta_r"]),
        "deta_r": f32(setup["deta_r"]),
        "x0": [literal(v, "double") for v in (*s.initial.q, *s.initial.xi)],
        "a_hat0": literal(float(setup["a_hat0"][0]), "float"),
        "samples": [_steps(t, period, "sample times") for t in SAMPLE_TIMES if t < t_end],
        "count_every": COUNT_EVERY,
        "casadi_sz_arg": casadi_sz_arg,
        "casadi_sz_w": max(casadi_sz_w, 1),
    }


def build(target: Target | str, s: Scenario, build_root: Path | None = None) -> Path:
    """The firmware ELF for scenario s (and its law) on target, under build_root (default
    build/mcu/): closed_loop_<law>.elf, or closed_loop_<law>_<velocity>_<slip_source>.elf
    when measurement.velocity is not true."""
    validate(s, api=True)  # before CasADi's C is generated and anything is cross-compiled
    root = build_root or layout.MCU_BUILD
    m, c = s.measurement, s.controller
    name = f"closed_loop_{c.law}" + ("" if m.velocity == "true" else
                                     f"_{m.velocity}_{c.slip_source}".replace("-", "_"))
    src = root / "src" / name
    casadi, sz_arg, sz_w = casadi_controller(src)
    context = config_context(s, sz_arg, sz_w)
    (src / CONFIG).write_text(render(f"mcu/{CONFIG}.j2", **context), encoding="utf-8")
    (src / SIL_HEADER).write_text(sil.render_loop(fixed_context(RK4)), encoding="utf-8")
    sources = [layout.mcu_template(FIRMWARE),
               *(GENERATED_F32 / n for n in (*API_SOURCES, *EST_SOURCES))]
    if context["casadi"]:
        sources.append(casadi)
    return build_firmware(get_target(target), sources, include_dirs=[GENERATED_F32, src],
                          name=name, build_root=root)


def _float(word: str) -> float:
    return struct.unpack("<f", int(word, 16).to_bytes(4, "little"))[0]


def parse(stdout: str, dt: float) -> Outcome:
    """The samples, final state and stack metric printed by the firmware."""
    samples, final = [], None
    for line in stdout.splitlines():
        fields = line.split()
        if fields[:1] == ["@sample"]:
            k, values = int(fields[1]), [_float(w) for w in fields[2:]]
            samples.append(Sample(k, k * dt, values[0], values[1], tuple(values[2:7]),
                                  (values[7], values[8]), tuple(values[9:12]), tuple(values[12:14])))
        elif fields[:1] == ["@final"]:
            final = [_float(w) for w in fields[2:]]
    stack = parse_metrics(stdout).get("stack_step")
    if final is None or stack is None:
        raise McuError(f"the closed-loop firmware printed no @final line or stack metric:\n{stdout}")
    return Outcome(tuple(samples), tuple(final[:5]), final[5], final[6], stack[0])


def run(target: Target | str, elf: Path, dt: float, timeout: float = 120.0) -> Outcome:
    """Run the firmware; McuError with its output unless it exits 0."""
    code, stdout = run_firmware(target, elf, timeout)
    if code != 0:
        raise McuError(f"{elf} on {get_target(target).board} exited {code}:\n{stdout}")
    return parse(stdout, dt)


def step_instructions(s: Scenario, counts: Mapping[str, Sequence[int]]
                      ) -> tuple[list[int], list[int]]:
    """The instructions of one control period's estimator calls and API step added, period
    by period, for scenario s (estimated velocity) from the `count`s of its regions: (the
    periods with a pose fix, those without). The prediction runs from the second period
    on, a pose update every pose_every-th period from the first."""
    steps = len(counts["step"])
    pose_every = int(host_setup(s, control_period(s))["pose_every"][0])
    expected = {"step": steps, "estimator_predict": steps - 1, "estimator_update_gyro": steps,
                "estimator_update_pose": -(-steps // pose_every), "estimator_output": steps}
    wrong = {r: len(counts[r]) for r, n in expected.items() if len(counts[r]) != n}
    if wrong:
        raise McuError(f"scenario {s.name}: expected {expected} counted calls, got {wrong}")
    predict, pose = [0, *counts["estimator_predict"]], iter(counts["estimator_update_pose"])
    fix, no_fix = [], []
    for k in range(steps):
        total = (counts["step"][k] + predict[k] + counts["estimator_update_gyro"][k]
                 + counts["estimator_output"][k])
        if k % pose_every == 0:
            fix.append(total + next(pose))
        else:
            no_fix.append(total)
    return fix, no_fix


def count(target: Target | str, elf: Path, region: str, timeout: float = 300.0) -> list[int]:
    """Instructions of each execution of one of REGIONS, in order."""
    begin, end = REGIONS[region]
    return count_instructions(target, elf, begin, end, timeout)
