"""What each estimator kernel costs on the Cortex-M4F, the skid EKF's beside the slip EKF's:
does a filter of the two track slips and the ICR offset (derive/skid_estimator.py, 7 states)
fit the 1 ms control period? (issue 20, before its C API.)

Each kernel of generated/c_f32/trackslip_estimator.c is built alone into firmware
(templates/mcu/kernel_cost.c, its ports' offsets from the kernel's own layout, the
generated Python module's ``KERNELS``) and its calls are counted by the QEMU instruction
plugin of ``make mcu``: the kernel and its call, without the estimator API's checks and
commits around it. Per kernel: instructions (median of `REPEATS` calls), the IR's operation
count, and each skid kernel's count against the slip EKF's of the same name; per filter, a
period with every update (predict + gyro + pose) against the period budget of
`mcu.report.STEP_GOAL`, which the controller's step shares. The slip EKF's counts can be
held against make mcu's ``instructions.estimator_*`` (build/mcu/report.json), which add
the API around the same kernels. Run with ``python -m trackslip_gen.bench.estimator_cost``;
prints a Markdown table and writes ``build/bench/estimator_cost.json``.
"""

from __future__ import annotations

import statistics
import tempfile
from pathlib import Path

from trackslip_gen import bench, committed, layout
from trackslip_gen.emit import kernels as lowered
from trackslip_gen.functions import model_functions
from trackslip_gen.layout import mcu_template
from trackslip_gen.mcu.count import count_instructions
from trackslip_gen.mcu.firmware import build_firmware
from trackslip_gen.mcu.report import STEP_GOAL
from trackslip_gen.sim.records import Layout

TARGET = "cortex-m4f"
REPEATS = 5
FILTERS = {"slip EKF": "trackslip_estimator", "skid EKF": "trackslip_skid_estimator"}
STAGES = ("predict", "update_gyro", "update_pose")  # a period with a pose fix runs all three


def _offsets(ports: tuple[tuple[str, int], ...]) -> tuple[list[int], int]:
    """Each port's offset in one buffer holding them all (a `records.Layout`), and its size."""
    buffer = Layout("COST", tuple(ports))
    return [buffer.at(name).start for name, _ in ports], buffer.size


def kernel_instructions(name: str, inputs: tuple, outputs: tuple, build_root: Path) -> list[int]:
    """The instructions of each of `REPEATS` calls of the float kernel ``name`` on the target."""
    (input_at, n_in), (output_at, n_out) = _offsets(inputs), _offsets(outputs)
    generated = layout.C_FLOAT.directory()
    defines = {"TRACKSLIP_COST_KERNEL": name, "TRACKSLIP_COST_REPEATS": REPEATS,
               "TRACKSLIP_COST_INPUTS": "{" + ",".join(map(str, input_at)) + "}",
               "TRACKSLIP_COST_OUTPUTS": "{" + ",".join(map(str, output_at)) + "}",
               "TRACKSLIP_COST_N_IN": n_in, "TRACKSLIP_COST_N_OUT": n_out}
    elf = build_firmware(TARGET, [mcu_template("kernel_cost.c"),
                                  generated / f"{layout.ESTIMATOR_BASENAME}.c"],
                         include_dirs=[generated], defines=defines, name=f"cost_{name}",
                         build_root=build_root)
    counts = count_instructions(TARGET, elf)
    if len(counts) != REPEATS:
        raise RuntimeError(f"{name}: {len(counts)} counted calls, expected {REPEATS}")
    return counts


def study() -> dict:
    kernels = committed.python_module(layout.ESTIMATOR_BASENAME).KERNELS
    names = [f"{prefix}_{stage}" for prefix in FILTERS.values() for stage in STAGES]
    functions = model_functions()
    operations = {k.name: k.operation_count for k in lowered([functions[n] for n in names])}
    rows = []
    with tempfile.TemporaryDirectory(prefix="trackslip-cost-") as build_root:
        for filter_name, prefix in FILTERS.items():
            for stage in STAGES:
                name = f"{prefix}_{stage}"
                _, inputs, outputs = kernels[name]
                counts = kernel_instructions(name, inputs, outputs, Path(build_root))
                rows.append({"filter": filter_name, "stage": stage, "kernel": name,
                             "instructions": statistics.median(counts), "counts": counts,
                             "operations": operations[name]})
    by = {(r["filter"], r["stage"]): r for r in rows}
    slip, skid = FILTERS
    for stage in STAGES:
        by[skid, stage]["ratio_to_slip"] = (by[skid, stage]["instructions"]
                                            / by[slip, stage]["instructions"])
    periods = {f: sum(by[f, stage]["instructions"] for stage in STAGES) for f in FILTERS}
    return {"target": TARGET, "repeats": REPEATS, "period_goal": STEP_GOAL, "rows": rows,
            "period_with_every_update": periods,
            "period_ratio": periods[skid] / periods[slip]}


def table(result: dict) -> str:
    lines = ["| filter | kernel | operations (IR) | instructions | against the slip EKF's |",
             "|---|---|---|---|---|"]
    for r in result["rows"]:
        ratio = f"{r['ratio_to_slip']:.2f}×" if "ratio_to_slip" in r else "—"
        lines.append(f"| {r['filter']} | `{r['kernel']}` | {r['operations']} | "
                     f"{r['instructions']:g} | {ratio} |")
    periods = result["period_with_every_update"]
    lines.append("")
    lines.append("A period with every update (" + " + ".join(STAGES) + "): "
                 + ", ".join(f"{f} {n:g}" for f, n in periods.items())
                 + f" instructions ({result['period_ratio']:.2f}×), against the "
                 f"{result['period_goal']} of a 1 ms period on the {result['target']} that the "
                 "controller's step shares.")
    return "\n".join(lines)


if __name__ == "__main__":
    bench.main(__doc__, "estimator_cost.json", study, table)
