"""``make mcu``: the controller on every emulated board, measured and checked.

For each target of BOARD_TARGETS and each law of the API (derived, corrected, skid) the
closed-loop firmware (templates/mcu/closed_loop.c) runs the paper's linear scenario in
float32; its samples are compared with the host's double-precision run of the same law
(the skid law's: the sampled loop, as it has no continuous one);
the QEMU plugin counts the instructions of every API step and, every 100th step, of the
kernel alone and (derived law) of CasADi's own ``casadi_real = float`` code on the same
inputs; a probe firmware per law (templates/mcu/size_probe.c, TRACKSLIP_LAW_ONLY) gives
what the API with that law costs in flash and RAM; -fstack-usage and the call graph give
the worst-case stack.  On the M4F the estimated loop (ESTIMATED_SCENARIO with
measurement.velocity = estimated, for each controller.slip_source) runs too: the float32
estimator beside the controller, compared with the host's c_f32 run of the same sampled loop,
each estimator call counted and added up per control period against STEP_GOAL.  Prints a
table, writes build/mcu/report.json, and exits 1 when a check fails (2 without toolchain).
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from trackslip_gen import outputs
from trackslip_gen.api import LAWS
from trackslip_gen.bench import provenance
from trackslip_gen.laws import BY_NAME, Law
from trackslip_gen.layout import (
    API_BASENAME,
    EST_API_BASENAME,
    ESTIMATOR_BASENAME,
    MCU_BUILD,
    MODEL_BASENAME,
    mcu_template,
)
from trackslip_gen.sim.config import Scenario, load
from trackslip_gen.wiring import ports

from . import closed_loop
from .count import summarize
from .firmware import build_firmware, firmware_objects
from .linkmap import HEAP_SYMBOLS, linked_sizes, undefined_symbols
from .size import object_sizes
from .stack import worst_stack
from .symbols import function_symbols
from .targets import BOARD_TARGETS, get_target
from .toolchain import find_toolchain, missing_tools

SCENARIO = "paper-linear"
TOLERANCE = 1e-3  # |â − â_host|, |θ̂ − θ̂_host| and |e1..e3 − host| at closed_loop.SAMPLE_TIMES
BUDGET_TARGET = "cortex-m4f"
ESTIMATED_SCENARIO = "paper-circular"
SLIP_SOURCES = ("estimator", "adaptive")  # instructions.estimator_* are the first's
# |pose − host| (m, rad), |â − host| and |e1..e3 − host| of the estimated loop at
# closed_loop.SAMPLE_TIMES against the host's c_f32 run of the same loop; measured ≤ 1.2e-5
ESTIMATED_TOLERANCE = 1e-4
STEP_GOAL = 2000  # instructions per 1 ms control period, estimator and controller (issue 12)
# The kernel budget of each law but the derived one (laws.Law.kernel_budget): (the statistic
# over the calls, its limit); the derived law's is the max, under the plain name.
OTHER_KERNEL_BUDGETS = {law.name: law.kernel_budget for law in LAWS if law.name != "derived"
                        and law.kernel_budget is not None}
BUDGETS = {  # on BUDGET_TARGET
    "kernel instructions per call": BY_NAME["derived"].kernel_budget[1],  # max, derived law
    "API step instructions per call": BY_NAME["derived"].step_budget,  # max; also in the header
    **{f"{law} kernel instructions per call ({stat})": limit
       for law, (stat, limit) in OTHER_KERNEL_BUDGETS.items()},
    **{f"{law} API step instructions per call": BY_NAME[law].step_budget  # max; in the header
       for law in OTHER_KERNEL_BUDGETS},
    "controller text bytes": 4608,  # one law (TRACKSLIP_LAW_ONLY), each (4096 before the skid law)
    "worst-case stack bytes": 512,
    # estimated loop, slip_source = estimator: the estimator's calls and the API step per period
    "estimator + controller instructions per period without a pose fix (max)": STEP_GOAL,
    "estimator + controller instructions per period (mean)": STEP_GOAL,
    # the goal too since the pose update is three scalar updates (derive/estimator.py)
    "estimator + controller instructions per period with a pose fix (max)": STEP_GOAL,
    "estimator worst-case stack bytes": 512,  # the deepest trackslip_est call
}
# The report's key suffix of each law ("instructions.step", "instructions.step_corrected").
SUFFIX = {law.name: "" if law.name == "derived" else f"_{law.name}" for law in LAWS}
CONTROLLER_OBJECTS = (API_BASENAME, MODEL_BASENAME)
API_ENTRIES = ("trackslip_ctl_init", "trackslip_ctl_step", "trackslip_ref_step")
EST_OBJECTS = (EST_API_BASENAME, ESTIMATOR_BASENAME)
EST_ENTRIES = tuple(f"trackslip_est_{call}" for call in closed_loop.ESTIMATOR_CALLS)
REPORT = MCU_BUILD / "report.json"


def adapted(law: str) -> tuple[str, ...]:
    """The estimates ``law`` adapts that the deviation compares with the host's: its kernel's
    rates among â, θ̂ and â_L, â_R."""
    rates = dict(ports(BY_NAME[law].kernel)[1])
    return tuple(e for e in ("a_hat", "theta_hat", "a_hat_lr") if f"{e}_dot" in rates)


@dataclass(frozen=True)
class HostSample:
    """The host run at time t: â, θ̂, the tracking error e, the plant's pose q and, under
    the skid law, its â_L, â_R."""

    t: float
    a_hat: float
    theta_hat: float
    e: tuple[float, ...]
    q: tuple[float, ...]
    a_hat_lr: tuple[float, float] | None = None


def scenario(law: str) -> Scenario:
    """SCENARIO run with one of the API's laws."""
    return load(SCENARIO, [f"controller.law={law}"])


def estimated_scenario(slip_source: str) -> Scenario:
    """ESTIMATED_SCENARIO closed through the estimator, â from `slip_source`."""
    return load(ESTIMATED_SCENARIO, ["measurement.velocity=estimated",
                                     f"controller.slip_source={slip_source}"])


def host_reference(s: Scenario, times: Sequence[float], backend: str = "c") -> list[HostSample]:
    """â, θ̂, e and q at each time from the host run of trackslip_gen.sim: by default its
    double-precision run (C backend, generated/c/: RK4 at sim.dt, the controller at every
    stage, the estimates projected in continuous time under the corrected law); with
    ``backend="c_f32"`` and a sampled scenario, the firmware's own loop in float32."""
    from trackslip_gen.sim.run import simulate

    result = simulate(s, backend)
    t, a_hat, theta_hat = result.column("t"), result.column("a_hat"), result.column("theta_hat")
    e = np.column_stack([result.column(f"e{n}") for n in range(1, 6)])
    q = np.column_stack([result.column(n) for n in ("X", "Y", "psi")])
    per_track = result.estimate("a_hat_lr") if "a_hat_lr" in result.adapted_estimates() else None
    samples = []
    for when in times:
        row = int(np.argmin(np.abs(t - when)))
        if abs(t[row] - when) > 1e-9:
            raise ValueError(f"the host run recorded no sample at t = {when} s")
        samples.append(HostSample(when, float(a_hat[row]), float(theta_hat[row]),
                                  tuple(float(v) for v in e[row]), tuple(float(v) for v in q[row]),
                                  None if per_track is None else tuple(float(v) for v in per_track[row])))
    return samples


def deviation(firmware: Sequence[closed_loop.Sample], host: Sequence[HostSample]) -> dict:
    """|firmware − host| of â, θ̂, the posture error (e1, e2, e3) and the wheel-speed error,
    and of â_L, â_R when the host run has them (the skid law)."""
    rows = []
    for fw, ref in zip(firmware, host, strict=True):
        de = np.abs(np.array(fw.e) - np.array(ref.e))
        rows.append({"t": ref.t, "a_hat": fw.a_hat, "a_hat_host": ref.a_hat,
                     "d_a_hat": abs(fw.a_hat - ref.a_hat), "theta_hat": fw.theta_hat,
                     "theta_hat_host": ref.theta_hat, "d_theta_hat": abs(fw.theta_hat - ref.theta_hat),
                     "d_posture": float(de[:3].max()),
                     "d_wheel_speed": float(de[3:].max()), "e": list(fw.e), "e_host": list(ref.e),
                     "tau": list(fw.tau)})
        if ref.a_hat_lr is not None:
            rows[-1] |= {"a_hat_lr": list(fw.a_hat_lr), "a_hat_lr_host": list(ref.a_hat_lr),
                         "d_a_hat_lr": float(np.abs(np.subtract(fw.a_hat_lr, ref.a_hat_lr)).max())}
    out = {"samples": rows, **{f"max_{key}": max(r[key] for r in rows)
                               for key in ("d_a_hat", "d_theta_hat", "d_posture", "d_a_hat_lr")
                               if key in rows[0]}}
    return out


def estimated_deviation(firmware: Sequence[closed_loop.Sample], host: Sequence[HostSample]
                        ) -> dict:
    """|firmware − host| of the plant's pose, â and the true posture error (e1, e2, e3) of
    the estimated loop."""
    rows = []
    for fw, ref in zip(firmware, host, strict=True):
        rows.append({"t": ref.t, "q": list(fw.q), "q_host": list(ref.q), "a_hat": fw.a_hat,
                     "a_hat_host": ref.a_hat,
                     "d_pose": float(np.abs(np.array(fw.q) - np.array(ref.q)).max()),
                     "d_a_hat": abs(fw.a_hat - ref.a_hat),
                     "d_posture": float(np.abs(np.array(fw.e[:3]) - np.array(ref.e[:3])).max())})
    return {"samples": rows, **{f"max_{key}": max(r[key] for r in rows)
                                for key in ("d_pose", "d_a_hat", "d_posture")}}


def measure_estimated(target: str, s: Scenario, host: Sequence[HostSample], build_root: Path
                      ) -> dict:
    """The estimated loop of scenario s on target: every region's instructions, the whole
    period's (`closed_loop.step_instructions`), the deviation from the host's c_f32 run, the
    estimator's code as linked (its API and kernels; libm's atan2f apart) and the static
    worst-case stack of each of its calls."""
    elf = closed_loop.build(target, s, build_root=build_root)
    outcome = closed_loop.run(target, elf, closed_loop.control_period(s))
    counts = {region: closed_loop.count(target, elf, region) for region in closed_loop.regions(s)}
    fix, no_fix = closed_loop.step_instructions(s, counts)
    instructions = {region: asdict(summarize(c)) for region, c in counts.items()}
    instructions["period_with_fix"] = asdict(summarize(fix))
    instructions["period_without_fix"] = asdict(summarize(no_fix))
    instructions["period_mean"] = float(np.mean(fix + no_fix))
    objects = [o for o in firmware_objects(elf) if o.stem in EST_OBJECTS]
    linked = linked_sizes(elf.with_suffix(".map"), objects)
    return {"scenario": s.name, "slip_source": s.controller.slip_source,
            "pose_rate": s.measurement.pose_rate, "instructions": instructions,
            "text": {o.name: v.text for o, v in linked.items()},
            "stack": {entry: worst_stack(elf, entry).bytes for entry in EST_ENTRIES},
            "deviation": estimated_deviation(outcome.samples, host),
            "final": {"x": list(outcome.final_x), "a_hat": outcome.final_a_hat}}


def controller_size(target: str, build_root: Path, law: Law = LAWS[0]) -> dict:
    """Flash and RAM the API with one law (TRACKSLIP_LAW_ONLY) costs an application (the
    size probe's link map), heap use."""
    generated = closed_loop.GENERATED_F32
    sources = [mcu_template("size_probe.c"), *(generated / n for n in closed_loop.API_SOURCES)]
    elf = build_firmware(target, sources, include_dirs=[generated], name=f"size_probe_{law.name}",
                         defines={"TRACKSLIP_LAW_ONLY": law.macro}, build_root=build_root)
    objects = [o for o in firmware_objects(elf) if o.stem in CONTROLLER_OBJECTS]
    linked = linked_sizes(elf.with_suffix(".map"), objects)
    defined = {name for o in objects for name in function_symbols(o)}
    undefined = sorted({s for o in objects for s in undefined_symbols(o)} - defined)
    return {
        "linked": {o.name: asdict(v) for o, v in linked.items()},
        "linked_text": sum(v.text for v in linked.values()),
        "linked_ram": sum(v.ram for v in linked.values()),
        "objects": {o.name: asdict(v) for o, v in object_sizes(objects).items()},
        "undefined_symbols": undefined,
        "heap_bytes": 0 if not HEAP_SYMBOLS & set(undefined) else None,
    }


def measure(target: str, scenarios: dict[str, Scenario], hosts: dict[str, Sequence[HostSample]],
            build_root: Path, estimated: dict[str, tuple[Scenario, Sequence[HostSample]]] | None = None
            ) -> dict:
    """Everything report.json records for one target, every law of `scenarios`: the derived
    law's entries under their plain names, the others' with their SUFFIX; and with
    `estimated` (slip source → scenario and host run) the estimated loops under "estimated",
    the first one's estimator calls and periods also in "instructions" (estimator_predict,
    …, estimated_period_with_fix, …)."""
    result: dict = {"board": get_target(target).board, "description": get_target(target).description,
                    "instructions": {}, "stack": {}}
    for law, s in scenarios.items():
        suffix = SUFFIX[law]
        elf = closed_loop.build(target, s, build_root=build_root)
        outcome = closed_loop.run(target, elf, closed_loop.control_period(s))
        for region in closed_loop.regions(s):
            counts = closed_loop.count(target, elf, region)
            result["instructions"][region + suffix] = asdict(summarize(counts))
        if "static" not in result["stack"]:  # the API's step, all laws compiled in
            stacks = {}
            for entry in API_ENTRIES:
                report = worst_stack(elf, entry)
                stacks[entry] = {"bytes": report.bytes, "path": [list(p) for p in report.path],
                                 "estimated_from_disassembly": list(report.estimated),
                                 "problems": list(report.problems)}
            result["stack"]["static"] = stacks
        result["stack"]["painted_first_step" + suffix] = outcome.stack_step
        result["deviation" + suffix] = deviation(outcome.samples, hosts[law])
        result["final" + suffix] = {"x": list(outcome.final_x), "a_hat": outcome.final_a_hat,
                                    "theta_hat": outcome.final_theta_hat}
    result["size"] = {law.name: controller_size(target, build_root, law) for law in LAWS}
    if estimated:
        result["estimated"] = {source: measure_estimated(target, s, host, build_root)
                               for source, (s, host) in estimated.items()}
        first = result["estimated"][next(iter(estimated))]["instructions"]
        result["instructions"].update(
            {k if k.startswith("estimator_") else f"estimated_{k}": v for k, v in first.items()
             if k.startswith(("estimator_", "period_"))})
    return result


def checks(results: dict[str, dict]) -> list[dict]:
    """Every pass/fail line: the deviations on every target, the budgets on one."""
    lines = []
    for target, r in results.items():
        for law, suffix in SUFFIX.items():
            d = r.get("deviation" + suffix)
            if d is None:
                continue
            for estimate in adapted(law):
                lines.append((target, f"{law}: max |{estimate} - host| at t = 29, 59, 79 s",
                              d[f"max_d_{estimate}"], TOLERANCE))
            lines.append((target, f"{law}: max |e1..e3 - host| at t = 29, 59, 79 s",
                          d["max_d_posture"], TOLERANCE))
        for source, est in r.get("estimated", {}).items():
            d = est["deviation"]
            for key, what in (("d_pose", "pose"), ("d_a_hat", "a_hat"), ("d_posture", "e1..e3")):
                lines.append((target, f"estimated, slip_source = {source}: max |{what} - host "
                              "c_f32| at t = 29, 59, 79 s", d[f"max_{key}"], ESTIMATED_TOLERANCE))
    if BUDGET_TARGET in results:
        r = results[BUDGET_TARGET]
        n = r["instructions"]
        estimated = {name: None for name in BUDGETS if name.startswith("estimator")}
        if "estimated" in r:
            estimated = {
                "estimator worst-case stack bytes":
                    max(max(est["stack"].values()) for est in r["estimated"].values()),
                "estimator + controller instructions per period without a pose fix (max)":
                    n["estimated_period_without_fix"]["max"],
                "estimator + controller instructions per period (mean)": n["estimated_period_mean"],
                "estimator + controller instructions per period with a pose fix (max)":
                    n["estimated_period_with_fix"]["max"],
            }
        values = {
            **estimated,
            "kernel instructions per call": n["kernel"]["max"],
            "API step instructions per call": n["step"]["max"],
            **{f"{law} kernel instructions per call ({stat})": n[f"kernel_{law}"][stat]
               for law, (stat, _) in OTHER_KERNEL_BUDGETS.items()},
            **{f"{law} API step instructions per call": n[f"step_{law}"]["max"]
               for law in OTHER_KERNEL_BUDGETS},
            "worst-case stack bytes": r["stack"]["static"]["trackslip_ctl_step"]["bytes"],
        }
        for name, limit in BUDGETS.items():
            if name == "controller text bytes":
                lines += [(BUDGET_TARGET, f"{law}: {name}", r["size"][law]["linked_text"], limit)
                          for law in r["size"]]
            else:
                lines.append((BUDGET_TARGET, name, values[name], limit))
        lines += [(BUDGET_TARGET, f"{law}: heap bytes", r["size"][law]["heap_bytes"], 0)
                  for law in r["size"]]
    return [{"target": t, "check": name, "value": value, "limit": limit,
             "ok": value is not None and value <= limit} for t, name, value, limit in lines]


def _adapted_deviation(law: str, d: dict) -> tuple[str, str]:
    """The table's |da| (â, or â_L, â_R under the skid law) and |dth| (θ̂) of ``law``'s
    deviation ``d``, "-" for an estimate the law does not adapt (`adapted`)."""
    estimates = adapted(law)
    slips = next((f"{d[f'max_d_{e}']:>8.1e}" for e in ("a_hat_lr", "a_hat") if e in estimates), f"{'-':>8}")
    theta = f"{d['max_d_theta_hat']:>8.1e}" if "theta_hat" in estimates else f"{'-':>8}"
    return slips, theta


def table(results: dict[str, dict]) -> str:
    """The human-readable summary: one line per target and law; |da| and |dth| of the
    estimates the law adapts (â, or â_L and â_R; θ̂)."""
    head = (f"{'target':<11} {'law':<9} {'step min/med/max':>17} {'kernel':>7}"
            f" {'CasADi float min/med/max':>25} {'text':>6} {'ram':>4} {'stack':>6} {'|da|':>8}"
            f" {'|dth|':>8} {'|de|':>8}")
    lines = [head, "-" * len(head)]
    for target, r in results.items():
        n = r["instructions"]
        for law, suffix in SUFFIX.items():
            if "step" + suffix not in n:
                continue
            step, kern, d = n["step" + suffix], n["kernel" + suffix], r["deviation" + suffix]
            cas = n.get("casadi" + suffix)
            casadi = f"{cas['min']:>7}/{cas['median']:>7g}/{cas['max']:>7}" if cas else f"{'-':>23}"
            size = r["size"][law]
            lines.append(
                f"{target:<11} {law:<9} {step['min']:>5}/{step['median']:>5g}/{step['max']:>5}"
                f" {kern['median']:>7g}  {casadi} {size['linked_text']:>6} {size['linked_ram']:>4}"
                f" {r['stack']['static']['trackslip_ctl_step']['bytes']:>6}"
                f" {' '.join(_adapted_deviation(law, d))} {d['max_d_posture']:>8.1e}")
    for target, r in results.items():
        for source, est in r.get("estimated", {}).items():
            n, d = est["instructions"], est["deviation"]
            lines.append(
                f"{target:<11} estimated {est['scenario']}, slip_source = {source}: predict "
                f"{n['estimator_predict']['median']:g}, gyro {n['estimator_update_gyro']['median']:g}, "
                f"pose fix {n['estimator_update_pose']['median']:g}, output "
                f"{n['estimator_output']['median']:g}, step {n['step']['median']:g} (medians); per "
                f"period max {n['period_without_fix']['max']} / with a fix "
                f"{n['period_with_fix']['max']}, mean {n['period_mean']:.0f} (goal {STEP_GOAL}); "
                f"|dq| {d['max_d_pose']:.1e} |da| {d['max_d_a_hat']:.1e} |de| {d['max_d_posture']:.1e}")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``python -m trackslip_gen.mcu`` (``make mcu``)."""
    parser = argparse.ArgumentParser(prog="python -m trackslip_gen.mcu",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("--targets", nargs="+", default=list(BOARD_TARGETS), choices=BOARD_TARGETS)
    parser.add_argument("--out", type=Path, default=REPORT, help="default: %(default)s")
    parser.add_argument("--optional", action="store_true",
                        help="without the toolchain, skip (exit 0) unless TRACKSLIP_REQUIRE_MCU=1")
    args = parser.parse_args(argv)
    if find_toolchain() is None:
        missing = "; ".join(missing_tools())
        if args.optional and os.environ.get("TRACKSLIP_REQUIRE_MCU") != "1":
            print(f"skipped the MCU checks: toolchain missing: {missing} "
                  "(set TRACKSLIP_REQUIRE_MCU=1 to make this an error)")
            return 0
        print(f"error: MCU toolchain missing: {missing}", file=sys.stderr)
        return 2
    try:
        outputs.json_target(args.out)  # refuse a bad --out before minutes of work
    except outputs.OutputError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    measured_on = provenance.record()
    scenarios = {law.name: scenario(law.name) for law in LAWS}
    hosts = {law: host_reference(s, closed_loop.SAMPLE_TIMES) for law, s in scenarios.items()}
    estimated = {}
    for source in SLIP_SOURCES:
        s = estimated_scenario(source)
        estimated[source] = (s, host_reference(s, closed_loop.SAMPLE_TIMES, "c_f32"))
    results = {}
    for target in args.targets:
        print(f"{target}: build, run, count, size, stack, laws {', '.join(scenarios)}"
              f"{', the estimated loop' if target == BUDGET_TARGET else ''} ...", flush=True)
        results[target] = measure(target, scenarios, hosts, MCU_BUILD,
                                  estimated if target == BUDGET_TARGET else None)
    verdicts = checks(results)
    report = {"scenario": SCENARIO, "tolerance": TOLERANCE, "sample_times": list(closed_loop.SAMPLE_TIMES),
              "estimated_scenario": ESTIMATED_SCENARIO, "estimated_tolerance": ESTIMATED_TOLERANCE,
              "step_goal": STEP_GOAL,
              "count_every": closed_loop.COUNT_EVERY, "targets": results, "checks": verdicts,
              "ok": all(c["ok"] for c in verdicts), "provenance": measured_on}
    outputs.write_json(args.out, report)
    print(table(results))
    print("instructions: QEMU TCG plugin, per call over the closed loop (kernel and CasADi every "
          f"{closed_loop.COUNT_EVERY}th step); text/ram: the API with one law as linked (size "
          "probe, TRACKSLIP_LAW_ONLY); stack: static worst case of trackslip_ctl_step (all laws); "
          "estimated: each trackslip_est call (output with certainty equivalence's set_slip) and "
          "the API step, added per control period")
    for c in verdicts:
        print(f"{'ok  ' if c['ok'] else 'FAIL'} {c['target']:<11} {c['check']}: {c['value']} "
              f"(limit {c['limit']})")
    print(f"wrote {args.out}")
    return 0 if report["ok"] else 1
