"""Emitters that walk the SX algorithm of CasADi Functions: C double, C float32, Python.

Every backend renders the same optimised `Kernel` (see `ir`), so all of them
evaluate the same operations in the same order.  A backend is one configuration
object per target language, with its options and its templates (`CConfig`,
`PythonConfig`); a generated tree maps each folder to the configuration that
renders it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import casadi as ca

from trackslip_gen import outputs
from trackslip_gen.emit.c import CConfig
from trackslip_gen.emit.ir import Kernel, UnsupportedOperation, lower, optimize
from trackslip_gen.emit.python import PythonConfig

__all__ = [
    "Backend",
    "CConfig",
    "Kernel",
    "PythonConfig",
    "UnsupportedOperation",
    "kernels",
    "lower",
    "optimize",
    "render_all",
    "write_all",
]

Backend = CConfig | PythonConfig


def kernels(functions: Sequence[ca.Function]) -> list[Kernel]:
    """Lower and optimise each Function; names must be unique."""
    names = [f.name() for f in functions]
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise ValueError(f"duplicate function names: {', '.join(duplicates)}")
    return [optimize(lower(f)) for f in functions]


def render_all(functions: Sequence[ca.Function], targets: Mapping[str, Backend], basename: str,
               source: str, docs: Mapping[str, str]) -> dict[str, dict[str, str]]:
    """Each folder of ``targets`` rendered by its backend: folder → file → text (the
    Functions lowered once for all of them); ``docs`` holds each Function's doc, one
    paragraph by name, for the generated comments (a CasADi Function carries none)."""
    ks = kernels(functions)
    return {folder: backend.render(ks, basename, source, docs)
            for folder, backend in targets.items()}


def write_all(functions: Sequence[ca.Function], targets: Mapping[str, Backend], outdir: Path,
              basename: str, source: str, docs: Mapping[str, str]) -> list[Path]:
    """`render_all` written under `outdir` (each folder replaced whole, see
    `outputs.write_tree`); returns the written paths in a fixed order."""
    return outputs.write_tree(outdir, render_all(functions, targets, basename, source, docs))
