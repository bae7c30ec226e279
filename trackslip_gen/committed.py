"""Load the committed generated code: the Python module and the compiled C libraries."""

from __future__ import annotations

import importlib
from functools import cache
from types import ModuleType

from trackslip_gen import native, paths

C_FOLDERS = {"double": "c", "float": "c_f32"}


@cache
def python_module() -> ModuleType:
    """``generated/python/trackslip_model.py``, the shipped
    ``trackslip_gen.generated.python.trackslip_model``."""
    return importlib.import_module(f"trackslip_gen.generated.python.{paths.MODEL_BASENAME}")


def c_library(precision: str, extra_flags: tuple[str, ...] = ()) -> native.Library:
    """``generated/c*/trackslip_model.c`` compiled (cached) for ``precision`` double|float."""
    if precision not in C_FOLDERS:
        raise ValueError(f"precision must be one of {sorted(C_FOLDERS)}, got {precision!r}")
    return native.build(paths.GENERATED / C_FOLDERS[precision] / f"{paths.MODEL_BASENAME}.c",
                        extra_flags)
