"""C backend: CasADi's calling convention, SSA locals, double or true single precision."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from trackslip_gen.emit.ir import Kernel
from trackslip_gen.emit.render import count_text, environment, operands, provenance, signature

PRECISIONS = ("double", "float")

# One C expression per IR operation; {f} is the math-function suffix, {z}/{one} literals.
_EXPRESSIONS = {
    "add": "{0} + {1}",
    "sub": "{0} - {1}",
    "mul": "{0} * {1}",
    "div": "{0} / {1}",
    "neg": "-{0}",
    "pow": "pow{f}({0}, {1})",
    "sqrt": "sqrt{f}({0})",
    "exp": "exp{f}({0})",
    "log": "log{f}({0})",
    "sin": "sin{f}({0})",
    "cos": "cos{f}({0})",
    "tan": "tan{f}({0})",
    "atan": "atan{f}({0})",
    "atan2": "atan2{f}({0}, {1})",
    "fabs": "fabs{f}({0})",
    "sign": "{0} > {z} ? {one} : ({0} < {z} ? -{one} : {0})",
}


@dataclass(frozen=True)
class _Dialect:
    precision: str

    @property
    def function_suffix(self) -> str:
        return "f" if self.precision == "float" else ""

    def literal(self, value: float) -> str:
        """A C literal of the working precision that round-trips exactly."""
        single = self.precision == "float"
        if single:
            with np.errstate(over="ignore"):
                value = float(np.float32(value))
        if math.isnan(value):
            return "NAN"
        if math.isinf(value):
            return "INFINITY" if value > 0 else "(-INFINITY)"
        text = str(np.float32(value)) + "F" if single else repr(value)
        return f"({text})" if text.startswith("-") else text


def render_c(kernels: Sequence[Kernel], precision: str, basename: str, source: str,
             null_inputs: bool = True) -> dict[str, str]:
    """Render `basename.c` and `basename.h` for optimised kernels; returns {filename: text}.

    With `null_inputs` a NULL `arg[i]` reads as zeros (CasADi's semantics, one
    pointer test per input); without it every used input pointer must be valid.
    """
    if precision not in PRECISIONS:
        raise ValueError(f"precision must be one of {PRECISIONS}, got {precision!r}")
    if not basename.isidentifier():
        raise ValueError(f"basename must be a C identifier, got {basename!r}")
    dialect = _Dialect(precision)
    sparsities: dict[tuple[int, int], str] = {}
    functions = [_function(k, dialect, basename, sparsities, null_inputs) for k in kernels]
    zeros = max((f["zeros"] for f in functions), default=0)
    what = "C kernels, precision " + ("float (IEEE 754 single)" if precision == "float"
                                      else "double (IEEE 754 binary64)")
    context = {
        "header": provenance(kernels, source, what),
        "basename": basename,
        "real": precision,
        "zero": dialect.literal(0.0),
        "functions": functions,
        "sparsities": [(name, shape) for shape, name in sparsities.items()],
        "zeros": zeros,
    }
    env = environment("c")
    return {
        f"{basename}.c": env.get_template("kernels.c.j2").render(context),
        f"{basename}.h": env.get_template("kernels.h.j2").render(context),
    }


def _function(kernel: Kernel, dialect: _Dialect, basename: str,
              sparsities: dict[tuple[int, int], str], null_inputs: bool) -> dict:
    for what, name in [("function", kernel.name), *(
            (f"{kernel.name} input/output", p.name) for p in kernel.inputs + kernel.outputs)]:
        if not name.isidentifier():
            raise ValueError(f"{what} name must be a C identifier, got {name!r}")

    def sparsity(rows: int, cols: int) -> str:
        return sparsities.setdefault((rows, cols), f"{basename}_s{len(sparsities)}")

    names = operands(kernel, dialect.literal, lambda i, j: f"x{i}_{j}", "t{}")
    used = sorted({node.slot[0] for node in kernel.nodes if node.op == "input"})
    def pointer(i: int) -> str:
        return f"arg[{i}] ? arg[{i}] : {basename}_zeros" if null_inputs else f"arg[{i}]"

    body = [f"const casadi_real* a{i} = {pointer(i)};" for i in used]
    fmt = {"f": dialect.function_suffix, "z": dialect.literal(0.0), "one": dialect.literal(1.0)}
    for k, node in enumerate(kernel.nodes):
        if node.op == "input":
            i, j = node.slot
            body.append(f"const casadi_real {names[k]} = a{i}[{j}];")
        elif node.op != "const":
            expression = _EXPRESSIONS[node.op].format(*(names[a] for a in node.args), **fmt)
            body.append(f"const casadi_real {names[k]} = {expression};")
    return {
        "name": kernel.name,
        "signature": signature(kernel),
        "operations": count_text(kernel.operation_count),
        "uses_arg": bool(used),
        "body": body,
        "results": [(i, [names[r] for r in out]) for i, out in enumerate(kernel.results) if out],
        "zeros": max((kernel.inputs[i].size for i in used), default=0) if null_inputs else 0,
        "inputs": [(p.name, sparsity(p.rows, p.cols)) for p in kernel.inputs],
        "outputs": [(p.name, sparsity(p.rows, p.cols)) for p in kernel.outputs],
    }
