"""Wall time of the 80 s paper-linear run per backend and integrator, side by side in one run.

Each row integrates the same closed loop; the time is the integration itself (median
over repeats; compilation, integrator construction and output writing excluded). The
errors are the largest deviations of the tracking errors e and of â from CVODES at
rtol = atol = 1e-13: at the slip switches and the end (t = 30, 60, 80 s), and over all
the 10 ms samples (for the cases that record them). Goals (issue 4): the c backend
(DOPRI5 at rtol = atol = 1e-10) at least 2× faster than CVODES at 1e-10, both once per
constant-slip segment, and at least as accurate at t = 30, 60, 80 s; c with RK4 at 1 ms at
least 100× faster than RK4 calling CasADi once per stage from Python.
Prints a table and writes build/bench/sim.json. Run: ``make bench-sim``.
"""

from __future__ import annotations

import argparse
import platform
import statistics
import subprocess
from pathlib import Path

import casadi as ca
import numpy as np

from trackslip_gen import layout, native, outputs
from trackslip_gen.sim import config
from trackslip_gen.sim.loop import ROW
from trackslip_gen.sim.run import E, Result, simulate

SCENARIO = "paper-linear"
ENDS = ("sim.output_dt=1000",)  # one sample per segment: its end


def _at(integrator: str, tolerance: str) -> tuple[str, ...]:
    return (f"sim.integrator={integrator}", f"sim.rtol={tolerance}", f"sim.atol={tolerance}")


C, CVODES, RK4, STAGES = ("c, DOPRI5 1e-10, once per segment", "CVODES 1e-10, once per segment",
                          "c, RK4 1 ms", "casadi, RK4 1 ms (one call per stage)")
C_SAMPLED, CVODES_SAMPLED = "c, DOPRI5 1e-10, samples every 10 ms", "CVODES 1e-10, samples every 10 ms"
# (label, backend, overrides, slow)
CASES = (
    (RK4, "c", (), False),
    ("c_f32, RK4 1 ms", "c_f32", (), False),
    ("c, RK4 2 ms", "c", ("sim.dt=0.002",), False),
    ("c, RK4 5 ms", "c", ("sim.dt=0.005",), False),
    ("c, RK4 10 ms", "c", ("sim.dt=0.01",), False),
    (C, "c", (*_at("dopri5", "1e-10"), *ENDS), False),
    ("c, DOPRI5 1e-11, once per segment", "c", (*_at("dopri5", "1e-11"), *ENDS), False),
    ("c, DOPRI5 1e-12, once per segment", "c", (*_at("dopri5", "1e-12"), *ENDS), False),
    (C_SAMPLED, "c", _at("dopri5", "1e-10"), False),
    ("c_f32, DOPRI5 1e-7, samples every 10 ms", "c_f32", _at("dopri5", "1e-7"), False),
    (CVODES, "casadi", (*_at("cvodes", "1e-10"), *ENDS), False),
    (CVODES_SAMPLED, "casadi", _at("cvodes", "1e-10"), False),
    (STAGES, "casadi", (), True),
    ("python, RK4 1 ms", "python", (), True),
)


def _errors(result: Result, reference: Result) -> dict:
    """Largest |Δe| and |Δâ| at the segment ends and, when sampled alike, over all samples."""
    a = ROW.index("a_hat")
    ends = [r.rows[[s.stop - 1 for s in r.segment_rows]] for r in (result, reference)]
    errors = {"error_e_ends": float(np.abs(ends[0][:, E] - ends[1][:, E]).max()),
              "error_a_hat_ends": float(np.abs(ends[0][:, a] - ends[1][:, a]).max()),
              "error_e_samples": None, "error_a_hat_samples": None}
    if result.rows.shape == reference.rows.shape:
        d = np.abs(result.rows - reference.rows)
        errors.update(error_e_samples=float(d[:, E].max()), error_a_hat_samples=float(d[:, a].max()))
    return errors


def run(repeats: int, slow_repeats: int) -> dict:
    """Time every case (the C driver is compiled and CVODES built outside the timing)."""
    reference = simulate(config.load(SCENARIO, list(_at("cvodes", "1e-13"))), "casadi")
    cases = []
    for label, backend, overrides, slow in CASES:
        scenario = config.load(SCENARIO, overrides)
        results = [simulate(scenario, backend) for _ in range(slow_repeats if slow else repeats)]
        cases.append({
            "case": label, "backend": backend, "overrides": list(overrides),
            "steps": results[-1].steps, "rejected_steps": results[-1].rejected_steps,
            "wall_time_s": statistics.median(r.wall_time_s for r in results),
            "repeats": len(results),
            **_errors(results[-1], reference),
        })
    return {"scenario": SCENARIO, "cases": cases, "goals": goals({c["case"]: c for c in cases}),
            "machine": _machine()}


def goals(by: dict[str, dict]) -> dict:
    """Issue 4's goals from the cases by label (the sampled runs compared alike, for reference)."""
    return {
        "c_vs_cvodes_speedup": by[CVODES]["wall_time_s"] / by[C]["wall_time_s"],
        "c_at_least_as_accurate": _as_accurate(by[C], by[CVODES], "ends"),
        "sampled_c_vs_cvodes_speedup": by[CVODES_SAMPLED]["wall_time_s"] / by[C_SAMPLED]["wall_time_s"],
        "sampled_c_at_least_as_accurate": _as_accurate(by[C_SAMPLED], by[CVODES_SAMPLED], "samples"),
        "c_vs_casadi_stages_speedup": by[STAGES]["wall_time_s"] / by[RK4]["wall_time_s"],
    }


def _as_accurate(case: dict, other: dict, where: str) -> bool:
    return all(case[f"error_{x}_{where}"] <= other[f"error_{x}_{where}"] for x in ("e", "a_hat"))


def _machine() -> dict:
    cpu = next((line.split(":", 1)[1].strip() for line in
                Path("/proc/cpuinfo").read_text().splitlines() if line.startswith("model name")),
               platform.processor()) if Path("/proc/cpuinfo").exists() else platform.processor()
    gcc = subprocess.run([native.compiler(), "--version"], capture_output=True, text=True).stdout.splitlines()
    return {"cpu": cpu, "python": platform.python_version(), "casadi": ca.__version__,
            "numpy": np.__version__, "gcc": gcc[0] if gcc else ""}


def table(data: dict) -> str:
    """The results as a fixed-width text table, then the goals."""
    cvodes = next(x for x in data["cases"] if x["case"] == CVODES)["wall_time_s"]
    lines = [f"{'':40} {'':>7} {'':>5} {'':>10} {'':>9} {'at 30, 60, 80 s':^19} {'all samples':^19}",
             f"{'case':40} {'steps':>7} {'rej.':>5} {'wall [s]':>10} {'÷ CVODES':>9} {'max|Δe|':>9} "
             f"{'max|Δâ|':>9} {'max|Δe|':>9} {'max|Δâ|':>9}"]
    for x in data["cases"]:
        errors = [f"{x[k]:9.2g}" if x[k] is not None else f"{'—':>9}" for k in
                  ("error_e_ends", "error_a_hat_ends", "error_e_samples", "error_a_hat_samples")]
        lines.append(f"{x['case']:40} {x['steps']:7d} {x['rejected_steps']:5d} {x['wall_time_s']:10.4g} "
                     f"{x['wall_time_s'] / cvodes:9.3g} {' '.join(errors)}")
    g = data["goals"]
    lines += [
        "",
        f"{CVODES} / {C}: {g['c_vs_cvodes_speedup']:.3g}× (goal ≥ 2: "
        f"{_met(g['c_vs_cvodes_speedup'] >= 2)}); at least as accurate at 30, 60, 80 s: "
        f"{_yes(g['c_at_least_as_accurate'])}",
        f"{CVODES_SAMPLED} / {C_SAMPLED}: {g['sampled_c_vs_cvodes_speedup']:.3g}×; at least as "
        f"accurate over all samples: {_yes(g['sampled_c_at_least_as_accurate'])}",
        f"casadi per stage / {RK4}: {g['c_vs_casadi_stages_speedup']:.3g}× (goal ≥ 100: "
        f"{_met(g['c_vs_casadi_stages_speedup'] >= 100)})",
    ]
    return "\n".join(lines)


def _met(ok: bool) -> str:
    return "met" if ok else "not met"


def _yes(ok: bool) -> str:
    return "yes" if ok else "no"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=11, help="repeats of the fast cases")
    parser.add_argument("--slow-repeats", type=int, default=3,
                        help="repeats of the Python-loop cases (about 10 s each)")
    parser.add_argument("--out", type=Path, default=layout.BENCH_OUT / "sim.json")
    args = parser.parse_args()
    try:
        outputs.json_target(args.out)  # refuse a bad --out before minutes of work
    except outputs.OutputError as error:
        parser.exit(2, f"error: {error}\n")
    data = run(args.repeats, args.slow_repeats)
    print(table(data))
    print(f"wrote {outputs.write_json(args.out, data)}")


if __name__ == "__main__":
    main()
