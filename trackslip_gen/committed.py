"""Load the committed generated code: the Python module and the compiled C libraries."""

from __future__ import annotations

import importlib.util
from functools import cache
from types import ModuleType

from trackslip_gen import layout, native


@cache
def python_module(basename: str = layout.MODEL_BASENAME) -> ModuleType:
    """``generated/python/<basename>.py`` of `layout.GENERATED` (the shipped
    ``trackslip_gen.generated.python.<basename>`` unless $TRACKSLIP_GENERATED): the
    kernels, or the estimator (`layout.ESTIMATOR_BASENAME`)."""
    path = layout.PYTHON.directory() / f"{basename}.py"
    spec = importlib.util.spec_from_file_location(
        f"{layout.GENERATED_PACKAGE}.{layout.PYTHON.folder}.{basename}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def c_library(precision: str, extra_flags: tuple[str, ...] = (),
              basename: str = layout.MODEL_BASENAME) -> native.Library:
    """``generated/c*/<basename>.c`` compiled (cached) for ``precision`` double|float."""
    if precision not in layout.C_TARGETS:
        raise ValueError(f"precision must be one of {sorted(layout.C_TARGETS)}, got {precision!r}")
    return native.build(layout.C_TARGETS[precision].directory() / f"{basename}.c", extra_flags)
