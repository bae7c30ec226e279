"""Load the committed generated code: the Python module and the compiled C libraries."""

from __future__ import annotations

import importlib.util
from functools import cache
from types import ModuleType

from trackslip_gen import native, paths
from trackslip_gen.generate import BASENAME

C_FOLDERS = {"double": "c", "float": "c_f32"}


@cache
def python_module() -> ModuleType:
    """``generated/python/trackslip_model.py``, imported from its file."""
    path = paths.GENERATED / "python" / f"{BASENAME}.py"
    spec = importlib.util.spec_from_file_location("trackslip_model", path)
    if spec is None or spec.loader is None:
        raise ImportError(f"cannot import the generated Python module {path}")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def c_library(precision: str, extra_flags: tuple[str, ...] = ()) -> native.Library:
    """``generated/c*/trackslip_model.c`` compiled (cached) for ``precision`` double|float."""
    if precision not in C_FOLDERS:
        raise ValueError(f"precision must be one of {sorted(C_FOLDERS)}, got {precision!r}")
    return native.build(paths.GENERATED / C_FOLDERS[precision] / f"{BASENAME}.c", extra_flags)
