"""Emitters that walk the SX algorithm of CasADi Functions: C double, C float32, Python.

Every backend renders the same optimised `Kernel` (see `ir`), so all of them
evaluate the same operations in the same order.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import casadi as ca

from trackslip_gen import outputs
from trackslip_gen.emit import c, python
from trackslip_gen.emit.ir import Kernel, UnsupportedOperation, lower, optimize
from trackslip_gen.layout import C_DOUBLE, C_FLOAT, PYTHON

__all__ = [
    "Kernel",
    "UnsupportedOperation",
    "kernels",
    "lower",
    "optimize",
    "render_all",
    "render_c",
    "render_python",
    "write_all",
]

# trackslip_gen.api's names of the C folders; to go when it imports trackslip_gen.layout.


def kernels(functions: Sequence[ca.Function]) -> list[Kernel]:
    """Lower and optimise each Function; names must be unique."""
    names = [f.name() for f in functions]
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise ValueError(f"duplicate function names: {', '.join(duplicates)}")
    return [optimize(lower(f)) for f in functions]


def render_c(functions: Sequence[ca.Function], precision: str, basename: str, source: str,
             null_inputs: bool = True, sincos: bool = False) -> dict[str, str]:
    """`{basename.c: text, basename.h: text}`; precision is "double" or "float".

    `null_inputs=False` drops the NULL-input test, `sincos=True` (float) pairs the sine
    and cosine of one argument (see `c.render_c`).
    """
    return c.render_c(kernels(functions), precision, basename, source, null_inputs, sincos)


def render_python(functions: Sequence[ca.Function], python_names: Mapping[str, str],
                  basename: str, source: str) -> dict[str, str]:
    """`{basename.py: text}`; `python_names` maps CasADi names to public Python names
    (a function missing from it keeps its CasADi name)."""
    return python.render_python(kernels(functions), python_names, basename, source)


def render_all(functions: Sequence[ca.Function], python_names: Mapping[str, str],
               source: str, basename: str, null_inputs: bool = True,
               float_sincos: bool = False) -> dict[str, dict[str, str]]:
    """C double, C float and Python, under their folders of `layout.CODE_TARGETS` (`c/`,
    `c_f32/`, `python/`): folder → file → text.

    `float_sincos` is `render_c`'s `sincos` for the float file.
    """
    ks = kernels(functions)
    return {
        C_DOUBLE.folder: c.render_c(ks, C_DOUBLE.precision, basename, source, null_inputs),
        C_FLOAT.folder: c.render_c(ks, C_FLOAT.precision, basename, source, null_inputs,
                                   float_sincos),
        PYTHON.folder: python.render_python(ks, python_names, basename, source),
    }


def write_all(functions: Sequence[ca.Function], python_names: Mapping[str, str],
              outdir: Path, source: str, basename: str, null_inputs: bool = True,
              float_sincos: bool = False) -> list[Path]:
    """`render_all` written under `outdir` (each folder replaced whole, see
    `outputs.write_tree`); returns the written paths in a fixed order."""
    return outputs.write_tree(outdir, render_all(functions, python_names, source, basename,
                                                 null_inputs, float_sincos))
