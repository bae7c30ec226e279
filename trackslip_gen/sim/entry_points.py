"""The C driver's entry points, declared once as data: their C prototypes and their ctypes
bindings are both rendered from `ENTRY_POINTS` (and `CALLBACKS`).

The driver (templates/sim/driver.c.j2) is rendered with `declarations` before any of its
definitions, so a definition that differs from its declared signature (a parameter more or
less, another type) does not compile, and `bind` gives ctypes the same signature: the
Python and C sides cannot drift apart without one of them failing.
"""

from __future__ import annotations

import ctypes
from dataclasses import dataclass

import numpy as np

_D = ctypes.POINTER(ctypes.c_double)


@dataclass(frozen=True)
class Signature:
    """A C function type: its return type and its (C type, name) parameters."""

    returns: str
    parameters: tuple[tuple[str, str], ...]

    def arguments(self) -> str:
        return ", ".join(f"{kind} {name}" for kind, name in self.parameters)


# Function-pointer types the entry points take (name → signature); rendered as typedefs.
CALLBACKS = {
    # advance(tau, m): hold tau (N m) over one control period (tau NULL: the state at t = 0,
    # no step) and write the sample m[SIL_NENGINE]; nonzero when the plant lost the robot
    "sil_engine": Signature("int", (("const double*", "tau"), ("double*", "measured"))),
}

# C type → ctypes type (None: void)
_SCALARS: dict[str, type | None] = {
    "void": None, "int": ctypes.c_int, "long": ctypes.c_long, "double": ctypes.c_double,
    "double*": _D, "const double*": _D, "long*": ctypes.POINTER(ctypes.c_long),
    "int*": ctypes.POINTER(ctypes.c_int),
}
CTYPES: dict[str, type | None] = {
    **_SCALARS,
    **{name: ctypes.CFUNCTYPE(_SCALARS[s.returns], *(_SCALARS[k] for k, _ in s.parameters))
       for name, s in CALLBACKS.items()},
}

_LOOP = (("const double*", "constants"), ("int", "law"), ("const double*", "segment"))
ENTRY_POINTS = {
    "trackslip_sim_sample": Signature("int", (
        *_LOOP, ("double", "h"), ("long", "k"), ("const double*", "noise"), ("const double*", "z"),
        ("double*", "row"))),
    "trackslip_sim_chunk": Signature("long", (
        *_LOOP, ("double", "h"), ("long", "n"), ("long", "every"), ("long", "k_begin"),
        ("long", "k_end"), ("const double*", "noise"), ("double", "bound"), ("double*", "z"),
        ("double*", "rows"), ("double*", "t_fail"))),
    "trackslip_sim_dopri5": Signature("long", (
        *_LOOP, ("const double*", "times"), ("long", "n_times"), ("const double*", "rtol"),
        ("const double*", "atol"), ("const double*", "limits"), ("double*", "z"),
        ("double*", "rows"), ("long*", "steps"), ("double*", "t_fail"))),
    "trackslip_sim_batch": Signature("void", (
        ("long", "n_runs"), ("long", "max_segments"), ("const double*", "runs"),
        ("const double*", "segments"), ("const double*", "times"), ("double*", "results"))),
    "trackslip_sil_run": Signature("long", (
        ("const double*", "setup"), ("const double*", "segments"), ("long", "n_segments"),
        ("long", "n_periods"), ("long", "every"), ("const double*", "noise"),
        ("double", "bound"), ("double*", "x"), ("double*", "rows"), ("double*", "estimates"),
        ("double*", "t_fail"), ("int*", "code"))),
    "trackslip_sil_run_engine": Signature("long", (
        ("const double*", "setup"), ("long", "n_periods"), ("long", "every"),
        ("const double*", "noise"), ("double", "bound"), ("sil_engine", "advance"),
        ("double*", "rows"), ("double*", "estimates"), ("double*", "t_fail"), ("int*", "code"))),
}


def declarations(entry_points: dict[str, Signature] = ENTRY_POINTS) -> list[str]:
    """The C typedefs of `CALLBACKS` and the prototypes of ``entry_points``."""
    return ([f"typedef {s.returns} (*{name})({s.arguments()});" for name, s in CALLBACKS.items()]
            + [f"{s.returns} {name}({s.arguments()});" for name, s in entry_points.items()])


def doubles(array: np.ndarray | None) -> ctypes.c_void_p | None:
    """A contiguous float64 array as the ``double*`` argument of an entry point (None: NULL)."""
    return None if array is None else array.ctypes.data_as(_D)


def bind(dll: ctypes.CDLL) -> ctypes.CDLL:
    """``dll`` with every entry point's ctypes restype and argtypes set from its signature."""
    for name, s in ENTRY_POINTS.items():
        function = getattr(dll, name)
        function.restype = CTYPES[s.returns]
        function.argtypes = [CTYPES[kind] for kind, _ in s.parameters]
    return dll
