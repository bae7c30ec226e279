"""Load the committed generated code: the Python module and the compiled C libraries."""

from __future__ import annotations

import importlib.util
from functools import cache
from types import ModuleType

from trackslip_gen import layout, native


@cache
def python_module() -> ModuleType:
    """``generated/python/trackslip_model.py`` of `layout.GENERATED` (the shipped
    ``trackslip_gen.generated.python.trackslip_model`` unless $TRACKSLIP_GENERATED)."""
    path = layout.PYTHON.directory() / f"{layout.MODEL_BASENAME}.py"
    spec = importlib.util.spec_from_file_location(
        f"{layout.GENERATED_PACKAGE}.{layout.PYTHON.folder}.{layout.MODEL_BASENAME}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def c_library(precision: str, extra_flags: tuple[str, ...] = ()) -> native.Library:
    """``generated/c*/trackslip_model.c`` compiled (cached) for ``precision`` double|float."""
    if precision not in layout.C_TARGETS:
        raise ValueError(f"precision must be one of {sorted(layout.C_TARGETS)}, got {precision!r}")
    return native.build(layout.C_TARGETS[precision].directory() / f"{layout.MODEL_BASENAME}.c",
                        extra_flags)
