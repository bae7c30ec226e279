"""The generated functions and the C API's error codes, as tables read from the generated
code's own layout (``KERNELS`` of generated/python, with each function's docstring: the
`doc` of derive/model.py) and from trackslip_gen.api_spec."""

from __future__ import annotations

import inspect

from trackslip_gen import api_spec, committed, layout
from trackslip_gen.docs.markdown import page, table


def _signature(items: tuple[tuple[str, int], ...]) -> str:
    return ", ".join(name if size == 1 else f"{name}[{size}]" for name, size in items)


def _modules() -> list[tuple[str, object]]:
    return [(basename, committed.python_module(basename))
            for basename in (layout.MODEL_BASENAME, layout.ESTIMATOR_BASENAME)]


def functions() -> str:
    """docs/reference/functions.md: every public function, per generated module."""
    modules = _modules()
    count = sum(len(module.KERNELS) for _, module in modules)
    blocks = [f"`trackslip generate` emits {count} public functions from the derived model "
              "(derive/model.py), each in C double (`generated/c/`), C float32 (`generated/c_f32/`) "
              "and Python (`generated/python/`), with the same names, argument order and "
              "meaning; every argument is a dense column vector, scalars are 1×1. The C files "
              "use CasADi's calling convention (`f(arg, res, iw, w, mem)`, `f_work`, `f_n_in`, …)."]
    for basename, module in modules:
        rows = []
        for name, (python, inputs, outputs) in module.KERNELS.items():
            doc = inspect.cleandoc(getattr(module, python).__doc__).split("\n\n", 1)
            operations = doc[0].rsplit("; ", 1)[1].rstrip(".")
            rows.append((f"`{name}`", f"`{python}`", f"`{_signature(inputs)} → {_signature(outputs)}`",
                         operations, doc[1] if len(doc) > 1 else ""))
        blocks += [f"## `{basename}` ({len(rows)} functions)",
                   f"`generated/c/{basename}.{{c,h}}`, `generated/c_f32/{basename}.{{c,h}}`, "
                   f"`generated/python/{basename}.py` (importable as "
                   f"`trackslip_gen.generated.python.{basename}`).",
                   table(("C name", "Python name", "arguments → results", "cost", "what"), rows)]
    return page("Generated functions", "KERNELS and the docstrings of generated/python", *blocks)


def errors() -> str:
    """docs/reference/error-codes.md: the laws and the return codes of the C API."""
    laws = table(("macro", "value", "kernel", "law"),
                 [(f"`{law.macro}`", law.value, f"`{law.kernel}`", law.summary) for law in api_spec.LAWS])
    codes = table(("code", "value", "meaning"),
                  [(f"`{e.name}`", e.value, e.meaning) for e in api_spec.ERRORS])
    return page("C API: laws and error codes", "trackslip_gen/api_spec.py",
                "## Laws", "`trackslip_ctl_init` takes one of these (`TRACKSLIP_LAW_ONLY` compiles "
                "one alone).", laws, "## Error codes",
                "Each function of `trackslip_controller.h` and `trackslip_est.h` returns "
                "`TRACKSLIP_OK` or a negative code; `trackslip_strerror` gives the text. "
                "`trackslip_ctl_init` reports the first invalid value in the order of this table. "
                "A failed step leaves τ, e, â, θ̂ and the configuration untouched and records the "
                "code in `ctl.status`; a failed estimator call leaves the estimator untouched.", codes)
