"""Compile generated C into a shared library and call its kernels through ctypes.

`build` compiles with ``$CC`` (else ``cc`` or ``gcc``) and the warning flags the emitters
promise to satisfy (cached under the user's cache directory, `layout.cache_dir`, keyed by
the source, every header it reads, the flags and the compiler);
`Library.function` wraps one kernel in CasADi's calling convention
`int f(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem)`.
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import re
import shutil
import subprocess
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from trackslip_gen import layout

__all__ = ["WARNINGS", "CompileError", "Library", "NativeFunction", "build", "compiler"]

_STRICT = ("-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic")
WARNINGS = {
    "double": _STRICT,
    "float": (*_STRICT, "-Wdouble-promotion", "-Wconversion", "-Wfloat-conversion"),
}
_CTYPES = {"double": ctypes.c_double, "float": ctypes.c_float}
_DTYPES = {"double": np.float64, "float": np.float32}
_INT = ctypes.c_longlong  # casadi_int defaults to long long int


class CompileError(RuntimeError):
    """The C compiler is missing or rejected a generated file (the message says which)."""


def compiler() -> str:
    """The C compiler: ``$CC`` when set (a command name or path), else ``cc`` or ``gcc``."""
    wanted = os.environ.get("CC", "").strip()
    for name in ([wanted] if wanted else ["cc", "gcc"]):
        found = shutil.which(name)
        if found is not None:
            return found
    what = f"$CC = {wanted!r}" if wanted else "neither cc nor gcc"
    raise CompileError(f"no C compiler: {what} found on PATH (install gcc or set CC)")


def build(source: Path, extra_flags: Sequence[str] = (), precision: str | None = None,
          build_dir: Path | None = None) -> Library:
    """Compile `source` into a shared library (or reuse the cached one) and load it.

    `precision` ("double" or "float") is read from the file's
    `#define casadi_real ...` when not given; it selects the warning flags.
    """
    text = source.read_bytes()
    if precision is None:
        found = re.search(rb"^#define casadi_real (double|float)$", text, re.MULTILINE)
        if found is None:
            raise ValueError(f"{source}: no '#define casadi_real double|float'; pass precision")
        precision = found.group(1).decode()
    if precision not in WARNINGS:
        raise ValueError(f"precision must be one of {sorted(WARNINGS)}, got {precision!r}")
    cc = compiler()
    build_dir = build_dir if build_dir is not None else layout.cache_dir() / "native"
    flags = [*WARNINGS[precision], "-O2", "-fPIC", "-shared", *extra_flags]
    version = subprocess.run([cc, "--version"], capture_output=True, text=True).stdout
    included = b"\0".join(header.read_bytes() for header in _headers(cc, flags, source))
    key = hashlib.sha256(b"\0".join([text, included, " ".join(flags).encode(), version.encode()]))
    target = build_dir / f"{source.stem}-{key.hexdigest()[:16]}.so"
    if not target.exists():
        build_dir.mkdir(parents=True, exist_ok=True)
        partial = target.with_name(f"{target.name}.{os.getpid()}.tmp")
        command = [cc, *flags, "-o", str(partial), str(source), "-lm"]
        done = subprocess.run(command, capture_output=True, text=True)
        if done.returncode != 0:
            raise CompileError(f"{' '.join(command)}\n{done.stderr}")
        os.replace(partial, target)
    return Library(target, precision, source.stem)


def _headers(cc: str, flags: Sequence[str], source: Path) -> list[Path]:
    """Every header outside the system's that compiling ``source`` with ``flags`` reads (the
    compiler's own list, ``-MM``): the key of a cached library covers them, so a changed
    header found through ``-I`` is never compiled from a stale copy."""
    done = subprocess.run([cc, *flags, "-MM", str(source)], capture_output=True, text=True)
    if done.returncode != 0:
        raise CompileError(f"{cc} -MM {source}\n{done.stderr}")
    rule = done.stdout.replace("\\\n", " ").split()
    return [Path(name) for name in rule[2:]]  # after "target.o:" and the source


@dataclass(frozen=True)
class Library:
    """A compiled generated file; `basename` prefixes its configuration symbols."""

    path: Path
    precision: str
    basename: str

    def function(self, name: str) -> NativeFunction:
        """The kernel `name` of this library."""
        return NativeFunction(self, name)


class NativeFunction:
    """One kernel called in CasADi's convention, with the generated Python module's shapes."""

    def __init__(self, library: Library, name: str) -> None:
        self.name = name
        self._dll = ctypes.CDLL(str(library.path))
        self._real = _CTYPES[library.precision]
        self._dtype = _DTYPES[library.precision]
        real_size = getattr(self._dll, f"{library.basename}_casadi_real_size", None)
        if real_size is not None and real_size() != ctypes.sizeof(self._real):
            raise ValueError(f"{library.path}: casadi_real is {real_size()} bytes, "
                             f"not {library.precision}")
        self._kernel = self._symbol("", ctypes.c_int, [
            ctypes.POINTER(ctypes.POINTER(self._real)), ctypes.POINTER(ctypes.POINTER(self._real)),
            ctypes.POINTER(_INT), ctypes.POINTER(self._real), ctypes.c_int])
        self.n_in = self._symbol("_n_in", _INT, [])()
        self.n_out = self._symbol("_n_out", _INT, [])()
        names = self._symbol("_name_in", ctypes.c_char_p, [_INT])
        self.name_in = [names(i).decode() for i in range(self.n_in)]
        names = self._symbol("_name_out", ctypes.c_char_p, [_INT])
        self.name_out = [names(i).decode() for i in range(self.n_out)]
        sparsity = self._symbol("_sparsity_in", ctypes.POINTER(_INT), [_INT])
        self.shape_in = [_dense_shape(sparsity(i), name) for i in range(self.n_in)]
        sparsity = self._symbol("_sparsity_out", ctypes.POINTER(_INT), [_INT])
        self.shape_out = [_dense_shape(sparsity(i), name) for i in range(self.n_out)]
        sizes = [_INT() for _ in range(4)]
        work = self._symbol("_work", ctypes.c_int, [ctypes.POINTER(_INT)] * 4)
        if work(*(ctypes.byref(s) for s in sizes)) != 0:
            raise RuntimeError(f"{name}_work failed")
        self._sz_arg, self._sz_res, self._sz_iw, self._sz_w = (s.value for s in sizes)
        if self._sz_arg < self.n_in or self._sz_res < self.n_out:
            raise RuntimeError(f"{name}_work reports sz_arg={self._sz_arg}, "
                               f"sz_res={self._sz_res} for {self.n_in} inputs, {self.n_out} outputs")

    def _symbol(self, suffix: str, restype: type, argtypes: list) -> ctypes._CFuncPtr:
        function = getattr(self._dll, self.name + suffix)
        function.restype = restype
        function.argtypes = argtypes
        return function

    def evaluate(self, args: Sequence[ArrayLike | None],
                 wanted: Sequence[bool] | None = None) -> list[np.ndarray | None]:
        """Raw call: column-major inputs (None passes NULL), flat outputs (None where unwanted)."""
        if len(args) != self.n_in:
            raise ValueError(f"{self.name}: expected {self.n_in} inputs, got {len(args)}")
        arg = (ctypes.POINTER(self._real) * self._sz_arg)()
        keep = []
        for i, value in enumerate(args):
            if value is None:
                continue
            rows, cols = self.shape_in[i]
            flat = np.ascontiguousarray(np.asarray(value, dtype=self._dtype).ravel(order="F"))
            if flat.size != rows * cols:
                raise ValueError(f"{self.name}: input {self.name_in[i]!r} expects "
                                 f"{rows * cols} values, got {flat.size}")
            keep.append(flat)
            arg[i] = flat.ctypes.data_as(ctypes.POINTER(self._real))
        res = (ctypes.POINTER(self._real) * self._sz_res)()
        outputs: list[np.ndarray | None] = []
        for i, (rows, cols) in enumerate(self.shape_out):
            if wanted is not None and not wanted[i]:
                outputs.append(None)
                continue
            out = np.full(rows * cols, np.nan, dtype=self._dtype)
            outputs.append(out)
            res[i] = out.ctypes.data_as(ctypes.POINTER(self._real))
        iw = (_INT * max(self._sz_iw, 1))()
        w = (self._real * max(self._sz_w, 1))()
        if self._kernel(arg, res, iw, w, 0) != 0:
            raise RuntimeError(f"{self.name} returned an error")
        return outputs

    def __call__(self, *args: ArrayLike) -> float | np.ndarray | tuple:
        """Call like the generated Python function (shapes checked, outputs shaped)."""
        for i, value in enumerate(args[: self.n_in]):
            expected = _numpy_shape(*self.shape_in[i])
            got = np.shape(value)
            if got != expected and not (expected == () and got == (1,)):
                raise ValueError(f"{self.name}(): argument {self.name_in[i]!r} expects shape "
                                 f"{expected}, got shape {got}")
        flat = self.evaluate(args)
        values = [_shaped(out, *shape) for out, shape in zip(flat, self.shape_out, strict=True)]
        return values[0] if len(values) == 1 else tuple(values)


def _dense_shape(pattern: ctypes.Array, name: str) -> tuple[int, int]:
    """(rows, cols) of a dense pattern in CasADi's compact form {rows, cols, 1}."""
    if pattern[2] != 1:
        raise ValueError(f"{name}: only dense sparsity patterns {{rows, cols, 1}} are supported")
    return pattern[0], pattern[1]


def _numpy_shape(rows: int, cols: int) -> tuple[int, ...]:
    if rows * cols == 1:
        return ()
    return (rows * cols,) if rows == 1 or cols == 1 else (rows, cols)


def _shaped(flat: np.ndarray, rows: int, cols: int) -> float | np.ndarray:
    shape = _numpy_shape(rows, cols)
    if shape == ():
        return float(flat[0])
    return flat.reshape((rows, cols), order="F") if len(shape) == 2 else flat
