"""Load the committed generated code: the Python module and the compiled C libraries."""

from __future__ import annotations

import importlib
from functools import cache
from types import ModuleType

from trackslip_gen import layout, native


@cache
def python_module() -> ModuleType:
    """``generated/python/trackslip_model.py``, the shipped
    ``trackslip_gen.generated.python.trackslip_model``."""
    return importlib.import_module(
        f"{layout.GENERATED_PACKAGE}.{layout.PYTHON.folder}.{layout.MODEL_BASENAME}")


def c_library(precision: str, extra_flags: tuple[str, ...] = ()) -> native.Library:
    """``generated/c*/trackslip_model.c`` compiled (cached) for ``precision`` double|float."""
    if precision not in layout.C_TARGETS:
        raise ValueError(f"precision must be one of {sorted(layout.C_TARGETS)}, got {precision!r}")
    return native.build(layout.C_TARGETS[precision].directory() / f"{layout.MODEL_BASENAME}.c",
                        extra_flags)
