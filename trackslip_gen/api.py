"""The MCU-facing controller API (templates/api/), rendered beside the generated kernels.

`render_api` checks that the controller and reference kernels take and return what the
API passes them (names and sizes, in order) and renders, for one precision,
``trackslip_controller_config.h``, the build's facts that the public header
``trackslip_controller.h`` (ordinary C, templates/api/trackslip_controller.h) includes, and
``trackslip_controller_wiring.h``, what the ordinary C of ``trackslip_controller.c``
(templates/api/trackslip_controller.c) needs of the laws and kernels; both ordinary files are
written out as they are. `render_api_tree` renders both precisions.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import casadi as ca
import numpy as np

from trackslip_gen import __version__, api_spec, contract
from trackslip_gen.api_spec import ERRORS, FILTERS, GAINS, LAWS, PARAMS, Field
from trackslip_gen.emit import Kernel, kernels
from trackslip_gen.emit.c import SINCOS_RANGE, literal
from trackslip_gen.est_api import render_est_api
from trackslip_gen.est_late_api import render_est_late_api
from trackslip_gen.laws import Law
from trackslip_gen.layout import (
    API_BASENAME,
    API_CONFIG_BASENAME,
    C_DOUBLE,
    C_FLOAT,
    C_TARGETS,
    MODEL_BASENAME,
)
from trackslip_gen.tableau import RK4, increment, previous_stage_steps
from trackslip_gen.templating import render, written_out

KERNEL_CALLS = "trackslip_kernel_calls.h"  # beside the API, for test rigs (fuzzer, MCU firmware)
WIRING = f"{API_BASENAME}_wiring.h"  # the glue trackslip_controller.c includes (no API)
INCLUDES = (f'#include "{API_BASENAME}.h"', f'#include "{WIRING}"')  # of trackslip_controller.c
CONFIG = f"{API_CONFIG_BASENAME}.h"  # the build's facts, which trackslip_controller.h includes
HEADER_INCLUDES = (f'#include "{CONFIG}"',)  # of trackslip_controller.h
REFERENCE_KERNEL = "trackslip_reference_ode"
MAGIC = 0x7C5C0DE1
A_MIN_DEFAULT = 1.0
A_MAX_DEFAULT = 10.0

# What the API passes each controller input (trackslip_ctl_step, and the test rigs' kernel
# calls of KERNEL_CALLS) is the contract table's (trackslip_gen.contract); the inputs, their
# order and sizes are the kernel's. Where the torque and the tracking error go (the step's
# locals and the kernel calls' parameters), with the size the API reads; each estimate's
# rate ``<estimate>_dot`` goes to the step's ``rate``, the estimates one after another.
RESULTS = {"tau": ("torque", 2), "e": ("error", 5)}
# Inputs that change every step (a_hat, theta_hat, gains and p are validated by
# trackslip_ctl_init), with the error code of a NaN or infinity in them.
STEP_RUNTIME = (("q", "TRACKSLIP_E_Q"), ("xi", "TRACKSLIP_E_XI"), ("eta", "TRACKSLIP_E_ETA"),
                ("qr", "TRACKSLIP_E_REF"), ("eta_r", "TRACKSLIP_E_REF"),
                ("deta_r", "TRACKSLIP_E_REF"))
# IEEE operations whose result is NaN or infinite whenever the operand at these positions is.
_PROPAGATING = {"add": (0, 1), "sub": (0, 1), "mul": (0, 1), "neg": (0,), "sin": (0,),
                "cos": (0,), "div": (0,)}
REFERENCE_INPUTS = (("qr", 3, "qr"), ("eta_r", 2, "eta_r"))
REFERENCE_OUTPUTS = (("qr_dot", 3),)




def _check_ports(function: ca.Function, inputs: tuple[tuple[str, int], ...],
                 outputs: tuple[tuple[str, int], ...]) -> None:
    """Raise ValueError unless the kernel's inputs and outputs are exactly these."""
    got_in = tuple((function.name_in(i), function.numel_in(i)) for i in range(function.n_in()))
    got_out = tuple((function.name_out(i), function.numel_out(i)) for i in range(function.n_out()))
    for what, got, expected in (("inputs", got_in, inputs), ("outputs", got_out, outputs)):
        if got != expected:
            raise ValueError(f"{function.name()} {what} are {got}; the controller API "
                             f"(templates/api/) passes {expected}")


def unguarded_inputs(kernel: Kernel, inputs: Sequence[str], outputs: Sequence[str]) -> list[str]:
    """The inputs (among `inputs`) with an entry a NaN or infinity of which may leave every
    one of `outputs` finite.

    An entry is guarded when some output depends on it through IEEE operations that
    always turn a NaN or infinite operand into a NaN or infinite result (+, −, ×, negation,
    sin, cos, the numerator of /); the step then only needs to test those outputs.
    """
    ports = [p.name for p in kernel.inputs]
    reach: list[frozenset[tuple[int, int]]] = []
    for node in kernel.nodes:
        if node.op == "input":
            reach.append(frozenset({node.slot}))
        else:
            positions = _PROPAGATING.get(node.op, ())
            reach.append(frozenset().union(*(reach[node.args[j]] for j in positions)))
    out = {p.name: r for p, r in zip(kernel.outputs, kernel.results, strict=True)}
    guarded = frozenset().union(*(reach[k] for name in outputs for k in out[name]))
    return [name for name in inputs
            if any((ports.index(name), j) not in guarded
                   for j in range(kernel.inputs[ports.index(name)].size))]


def _kernel(functions: Mapping[str, ca.Function], name: str,
            inputs: tuple[tuple[str, int, str], ...], outputs: tuple[tuple[str, int], ...]) -> dict:
    if name not in functions:
        raise ValueError(f"the controller API needs the kernel {name}; got {sorted(functions)}")
    _check_ports(functions[name], tuple((n, size) for n, size, _ in inputs), outputs)
    return {"name": name, "n_in": len(inputs), "n_out": len(outputs),
            "args": [f"arg[{i}] = {expr};" for i, (_, _, expr) in enumerate(inputs)]}


def _signature(functions: Mapping[str, ca.Function], kernel: str
               ) -> tuple[tuple[tuple[str, int, str], ...], tuple[tuple[str, int], ...]]:
    """A controller kernel's inputs (name, size, what the API passes: the contract table)
    and outputs (name, size), checked against what the step reads (`RESULTS`)."""
    if kernel not in functions:
        raise ValueError(f"the controller API needs the kernel {kernel}; got {sorted(functions)}")
    f = functions[kernel]
    inputs = tuple((f.name_in(i), f.numel_in(i), contract.api_expression(kernel, f.name_in(i)))
                   for i in range(f.n_in()))
    outputs = tuple((f.name_out(i), f.numel_out(i)) for i in range(f.n_out()))
    for name, size in outputs:
        if name in RESULTS:
            known = RESULTS[name][1] == size
        else:
            estimate = name.removesuffix("_dot")
            known = estimate in api_spec.ESTIMATES and (estimate, size) in {(n, s) for n, s, _ in inputs}
        if not known:
            raise ValueError(f"{kernel} output {name}[{size}]: the controller API reads "
                             + ", ".join(f"{n}[{s}]" for n, (_, s) in RESULTS.items())
                             + " and the rate <estimate>_dot of each estimate it adapts, of "
                             f"the estimate's size ({', '.join(api_spec.ESTIMATES)})")
    missing = {"tau", "e"} - {name for name, _ in outputs}
    if missing:
        raise ValueError(f"{kernel} has no output {', '.join(sorted(missing))}")
    return inputs, outputs


def _layout(law: Law, sizes: Mapping[str, int], port: str, fields: tuple[Field, ...]
            ) -> tuple[Field, ...]:
    """The fields of trackslip_params or trackslip_gains that ``law`` reads, in its kernel's
    order (`api_spec.used`); a ValueError unless the kernel's ``port`` has that size."""
    used = api_spec.used(fields, law.name)
    size = sizes[port]
    if size != len(used):
        raise ValueError(f"{law.kernel} takes {port}[{size}]; law {law.name} reads the "
                         f"{len(used)} fields {', '.join(f.name for f in used)} (api_spec)")
    return used


def _law(functions: Mapping[str, ca.Function], law: Law) -> dict:
    """The template context of one law: its kernel's call, the step's input prechecks, its
    estimates (name, offset in ``rate``, size, the C of an entry and of its rate, bounds) and
    its parameters' and gains' layout."""
    inputs, outputs = _signature(functions, law.kernel)
    step = _kernel(functions, law.kernel, inputs, outputs)
    sizes = {name: size for name, size, _ in inputs}
    where = {name: expr for name, _, expr in inputs}
    codes = dict(STEP_RUNTIME)
    names = {name for name, _ in outputs}
    estimates, at = [], 0
    for name in (e for e in api_spec.ESTIMATES if f"{e}_dot" in names):
        size, index = sizes[name], "[j]" if sizes[name] > 1 else ""
        rate = f"rate[{at}]" if size == 1 else f"rate[{at} + j]" if at else "rate[j]"
        estimates.append({"name": name, "at": at, "size": size, "field": name + index,
                          "rate_field": f"{name}_dot{index}", "rate": rate,
                          "bounds": api_spec.ESTIMATES[name]})
        at += size
    offset = {f"{e['name']}_dot": e["at"] for e in estimates}
    (kernel,) = kernels([functions[law.kernel]])
    tested = ("tau", *offset)
    step["prechecks"] = [(where[name], sizes[name], codes[name]) for name in
                         unguarded_inputs(kernel, [n for n, _ in STEP_RUNTIME if n in sizes], tested)]
    step["results"] = [f"res[{i}] = {RESULTS[name][0] if name in RESULTS else f'&rate[{offset[name]}]'};"
                       for i, (name, _) in enumerate(outputs)]
    step["estimates"] = estimates
    step["n_rates"] = at
    terms = [f"(rate[{n}] * TRACKSLIP_ZERO)" for n in range(at)]
    step["rate_test"] = " +\n          ".join(" + ".join(terms[k:k + 3]) for k in range(0, at, 3))
    return {**step, "law": law.name, "macro": law.macro, "value": law.value,
            "summary": law.summary, "has": f"TRACKSLIP_HAS_LAW_{law.name.upper()}",
            "params": _layout(law, sizes, "p", PARAMS),
            "gains": _layout(law, sizes, "gains", GAINS)}


def _arrays(laws: Sequence[dict]) -> list[tuple[str, int]]:
    """The estimates kept as arrays in trackslip_ctl (size > 1), with their sizes."""
    sizes = {}
    for law in laws:
        for e in law["estimates"]:
            if sizes.setdefault(e["name"], e["size"]) != e["size"]:
                raise ValueError(f"the estimate {e['name']} has the sizes {sizes[e['name']]} and "
                                 f"{e['size']} in two laws' kernels")
    return [(name, size) for name, size in sizes.items() if size > 1]


def law_contexts(functions: Mapping[str, ca.Function]) -> list[dict]:
    """Every law's template context (`_law`), in the order of LAWS."""
    return [_law(functions, law) for law in LAWS]


def render_kernel_calls(functions: Mapping[str, ca.Function], model: str = MODEL_BASENAME) -> str:
    """KERNEL_CALLS: for each law, the arguments and results trackslip_ctl_step hands its
    kernel, as a function a test rig (the fuzzer, the MCU firmware) calls to evaluate or
    count the kernel alone on the step's inputs; the same lines as the step's."""
    return render("api/kernel_calls.h.j2", laws=law_contexts(functions), model=model,
                  header=f"Generator: trackslip_gen {__version__} (trackslip_gen.api)")


def _resolution(x: float, precision: str) -> float:
    """The spacing of the floating-point numbers of `precision` at x."""
    dtype = np.float32 if precision == "float" else np.float64
    return float(np.spacing(dtype(x)))


def render_api(functions: Mapping[str, ca.Function], precision: str, model: str) -> dict[str, str]:
    """``{trackslip_controller.h, trackslip_controller_config.h, trackslip_controller_wiring.h,
    trackslip_controller.c: text}`` over ``model``.[ch]."""
    laws = law_contexts(functions)
    reference = _kernel(functions, REFERENCE_KERNEL, REFERENCE_INPUTS, REFERENCE_OUTPUTS)

    def lit(value: float) -> str:
        return literal(value, precision)

    header = [
        f"MCU-facing controller API, precision {precision}",
        f"Generator: trackslip_gen {__version__} (CasADi {ca.__version__})",
        f"Source: templates/api/ over the kernels of {C_TARGETS[precision].files(model)}",
        "DO NOT EDIT: generated by trackslip_gen.api; change the source and regenerate.",
    ]
    context = {
        "header": header,
        "model": model,
        "real": precision,
        "errors": ERRORS,
        "params": PARAMS,
        "gains": GAINS,
        "n_params": len(PARAMS),
        "n_gains": len(GAINS),
        "magic": f"0x{MAGIC:08X}",
        "a_min_default": lit(A_MIN_DEFAULT),
        "a_max_default": lit(A_MAX_DEFAULT),
        "i_max_default": f"{1 - 1 / A_MAX_DEFAULT:g}",
        "sincos_range": f"{SINCOS_RANGE:g}" if precision == "float" else "",
        "step_budgets": {law.name: law.step_budget for law in LAWS},
        "resolution_40": f"{_resolution(40.0, precision):.1e}",
        "kernels": [*laws, reference],
        "laws": laws,
        "a_min_floors": [(context, lit(law.a_min_floor)) for context, law in zip(laws, LAWS, strict=True)
                         if law.brakes],
        "arrays": _arrays(laws),
        "n_rates": max(law["n_rates"] for law in laws),
        "ref_step": reference,
        "zero": lit(0.0),
        "one": lit(1.0),
        "wiring": WIRING,
        "rk": {"title": RK4.title, "stages": [lit(float(c)) for c in previous_stage_steps(RK4)],
               "result": increment(RK4.b, "dt", lambda m: f"k[{m}][j]", lambda n: lit(float(n)))},
    }
    return {f"{API_BASENAME}.h": written_out(f"api/{API_BASENAME}.h", header, HEADER_INCLUDES),
            CONFIG: render(f"api/{CONFIG}.j2", **context),
            WIRING: render(f"api/{WIRING}.j2", **context),
            f"{API_BASENAME}.c": written_out(f"api/{API_BASENAME}.c", header, INCLUDES)}


def render_api_tree(functions: Mapping[str, ca.Function], model: str) -> dict[str, dict[str, str]]:
    """The controller and estimator APIs for ``c_f32/`` (float) and ``c/`` (double): each
    filter's estimator API in its folder (`api_spec.FILTERS`: the slip filter's in the C
    folder, the skid filter's in its ``skid_est/``) and the test rigs' kernel calls
    (KERNEL_CALLS, so that a rig builds against the tree it tests): folder → file → text."""
    calls = render_kernel_calls(functions, model)
    return {t.folder: {**render_api(functions, t.precision, model),
                       **{f"{f.folder}/{name}" if f.folder else name: text for f in FILTERS
                          for name, text in {**render_est_api(functions, t.precision, f),
                                             **render_est_late_api(t.precision, f)}.items()},
                       KERNEL_CALLS: calls}
            for t in (C_FLOAT, C_DOUBLE)}
