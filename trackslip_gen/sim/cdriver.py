"""The C backends: the whole RK4 loop in C around the generated kernels (c, c_f32).

templates/sim/driver.c.j2 is rendered with the generated header and source pasted in
(one translation unit, so the compiled library's cache key covers the kernels too),
compiled once by trackslip_gen.native and called per chunk of steps through ctypes.
"""

from __future__ import annotations

import ctypes
import os
from functools import cache

import numpy as np

from trackslip_gen import native, paths
from trackslip_gen.sim.loop import ROW, Loop
from trackslip_gen.sim.profile import Segment
from trackslip_gen.sim.rk4 import diverged
from trackslip_gen.templating import render

FOLDERS = {"c": "c", "c_f32": "c_f32"}
PRECISION = {"c": "double", "c_f32": "float"}
_D = ctypes.POINTER(ctypes.c_double)


def driver_source(backend: str) -> str:
    """The rendered driver for ``backend`` ("c" or "c_f32")."""
    folder = paths.GENERATED / FOLDERS[backend]
    return render("sim/driver.c.j2", precision=PRECISION[backend],
                  kernels=f"generated/{FOLDERS[backend]}/trackslip_model.[ch]",
                  header=(folder / "trackslip_model.h").read_text(encoding="utf-8"),
                  source=(folder / "trackslip_model.c").read_text(encoding="utf-8"))


@cache
def library(backend: str) -> ctypes.CDLL:
    """The compiled driver (built on first use, then taken from build/native/)."""
    source = driver_source(backend)
    path = paths.BUILD / "sim" / f"trackslip_sim_{backend}.c"
    path.parent.mkdir(parents=True, exist_ok=True)
    if not path.exists() or path.read_text(encoding="utf-8") != source:
        partial = path.with_name(f"{path.name}.{os.getpid()}.tmp")
        partial.write_text(source, encoding="utf-8")
        os.replace(partial, path)
    dll = ctypes.CDLL(str(native.build(path, precision=PRECISION[backend]).path))
    dll.trackslip_sim_sample.restype = ctypes.c_int
    dll.trackslip_sim_sample.argtypes = [_D, ctypes.c_int, ctypes.c_int, _D, ctypes.c_double,
                                         ctypes.c_long, _D, _D, _D]
    dll.trackslip_sim_chunk.restype = ctypes.c_long
    dll.trackslip_sim_chunk.argtypes = [_D, ctypes.c_int, ctypes.c_int, _D, ctypes.c_double,
                                        ctypes.c_long, ctypes.c_long, ctypes.c_long, ctypes.c_long,
                                        _D, _D, _D, _D]
    return dll


def _ptr(array: np.ndarray | None) -> ctypes.c_void_p | None:
    return None if array is None else array.ctypes.data_as(_D)


class CStepper:
    """The `PythonStepper` interface, run by the compiled driver."""

    def __init__(self, backend: str, loop: Loop) -> None:
        self.dll = library(backend)
        self.constants = np.ascontiguousarray(loop.constants())
        self.flags = (int(loop.paper_law), int(loop.odometry))

    def sample(self, seg: Segment, h: float, k: int, noise: np.ndarray | None,
               z: np.ndarray) -> np.ndarray:
        """The recorded row (t, z, i, e, τ) at the k-th grid point of the segment."""
        row = np.empty(len(ROW))
        coefficients = np.array(seg.coefficients())
        self.dll.trackslip_sim_sample(_ptr(self.constants), *self.flags, _ptr(coefficients), h, k,
                                      _ptr(noise), _ptr(z), _ptr(row))
        return row

    def chunk(self, seg: Segment, h: float, n: int, every: int, k_begin: int, k_end: int,
              noise: np.ndarray | None, z: np.ndarray, rows: np.ndarray) -> int:
        """Steps k_begin..k_end−1 in C; see `PythonStepper.chunk`."""
        coefficients = np.array(seg.coefficients())
        t_fail = np.zeros(1)
        count = self.dll.trackslip_sim_chunk(
            _ptr(self.constants), *self.flags, _ptr(coefficients), h, n, every, k_begin, k_end,
            _ptr(None if noise is None else np.ascontiguousarray(noise)), _ptr(z), _ptr(rows),
            _ptr(t_fail))
        if count < 0:
            raise diverged(float(t_fail[0]))
        return count

