"""ns per call of the controller in each backend, side by side in one run.

Backends: the CasADi Function, the generated Python, the generated C through ctypes, the
generated C in a tight C loop and, for comparison, CasADi's own generated C in the same
loop. Prints a table (median of repeats) with the operation count and writes
``build/bench/controller_calls.json``. Run: ``python -m trackslip_gen.bench.controller_calls``
(part of ``make bench``).
"""

from __future__ import annotations

import statistics
import subprocess
import tempfile
import timeit
from pathlib import Path

import casadi as ca

from trackslip_gen import committed, emit, layout, outputs
from trackslip_gen.bench import provenance
from trackslip_gen.functions import PYTHON_NAMES, model_functions
from trackslip_gen.layout import MODEL_BASENAME as BASENAME
from trackslip_gen.templating import render

NAME = "trackslip_controller"
ARGS = ([0.1, -0.9, 0.3], [1.0, 1.2], [0.4, 0.05], [0.2, 0.0, 0.1], [0.5, 0.3], [0.0, 0.0], 1.1,
        [6.0, 8.0, 6.0, 10.0, 10.0], [0.65, 0.35, 0.8, 0.0608])
REPEATS = 7


def _time_python_call(call, number: int) -> list[float]:
    """ns per call, one figure per repeat."""
    return [1e9 * t / number for t in timeit.repeat(call, number=number, repeat=REPEATS)]


def _time_c_loop(folder: Path, calls: int) -> list[float]:
    """ns per call of NAME from ``folder/BASENAME.{c,h}`` in a tight C loop at -O2."""
    inputs = [[float(x)] if isinstance(x, float) else [float(v) for v in x] for x in ARGS]
    width = max(len(v) for v in inputs)
    source = render("bench/controller_loop.c.j2", function=NAME, header=f"{BASENAME}.h",
                    inputs=[v + [0.0] * (width - len(v)) for v in inputs], n_out=3, width=width)
    with tempfile.TemporaryDirectory() as tmp:
        main, exe = Path(tmp) / "bench.c", Path(tmp) / "bench"
        main.write_text(source)
        subprocess.run(["gcc", "-O2", "-std=c99", "-I", str(folder), str(main),
                        str(folder / f"{BASENAME}.c"), "-lm", "-o", str(exe)], check=True)
        out = subprocess.run([str(exe), str(calls), str(REPEATS)], check=True,
                             capture_output=True, text=True).stdout
    return [float(line) for line in out.split()]


def _time_casadi_c_loop(function: ca.Function, calls: int) -> list[float]:
    """The same loop on CasADi's own generated C (``Function.generate``, default options)."""
    with tempfile.TemporaryDirectory() as tmp:
        generator = ca.CodeGenerator(f"{BASENAME}.c", {"with_header": True})
        generator.add(function)
        generator.generate(f"{tmp}/")
        return _time_c_loop(Path(tmp), calls)


def measure() -> dict[str, object]:
    """The figures of one run (medians in ns per call)."""
    casadi_fn = model_functions()[NAME]
    python_fn = getattr(committed.python_module(), PYTHON_NAMES[NAME])
    ctypes_fn = committed.c_library("double").function(NAME)
    samples = {
        "casadi Function": _time_python_call(lambda: casadi_fn(*ARGS), 2000),
        "generated Python": _time_python_call(lambda: python_fn(*ARGS), 5000),
        "generated C via ctypes": _time_python_call(lambda: ctypes_fn(*ARGS), 5000),
        "generated C, C loop": _time_c_loop(layout.C_DOUBLE.directory(), 1_000_000),
        "CasADi's own C, C loop": _time_casadi_c_loop(casadi_fn, 1_000_000),
    }
    (kernel,) = emit.kernels([casadi_fn])
    medians = {k: statistics.median(v) for k, v in samples.items()}
    return {"function": NAME, "operations": kernel.operation_count, "repeats": REPEATS,
            "ns_per_call_median": medians,
            "ratio_to_generated_c_loop": {k: v / medians["generated C, C loop"] for k, v in medians.items()},
            "ns_per_call_samples": samples}


def table(result: dict) -> str:
    """The medians as a Markdown table, each beside its ratio to the generated C in a C loop."""
    medians, ratios = result["ns_per_call_median"], result["ratio_to_generated_c_loop"]
    lines = [f"`{result['function']}`: {result['operations']} operations after optimisation, "
             f"medians of {result['repeats']} repeats.", "",
             "| backend | ns per call (median) | × the generated C in a C loop |", "|---|---|---|"]
    lines += [f"| {backend} | {ns:.1f} | {ratios[backend]:.1f} |" for backend, ns in medians.items()]
    return "\n".join(lines)


def main() -> None:
    measured_on = provenance.record()
    result = {**measure(), "provenance": measured_on}
    print(table(result))
    print(f"wrote {outputs.write_json(layout.BENCH_OUT / 'controller_calls.json', result)}")


if __name__ == "__main__":
    main()
