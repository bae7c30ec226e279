"""The MCU-facing estimator API: trackslip_est_init, _predict, _update_gyro, _update_pose and
_output around the generated EKF kernels of derive/estimator.py (layout.ESTIMATOR_BASENAME),
with the input checks and error codes of the controller API (trackslip_gen.api_spec) and its
state untouched on error. The functions are ordinary C (templates/api/trackslip_est.c); what
they need of the kernels and of the state's layout is rendered into trackslip_est_wiring.h
(templates/api/trackslip_est_wiring.h.j2); the public header is ordinary C too
(templates/api/trackslip_est.h), over the state's layout and sizes that
trackslip_est_config.h (templates/api/trackslip_est_config.h.j2) renders.

What each call passes a kernel is named here by the kernel's input and output names; the
lines themselves are rendered in the kernel's own order (`wiring.lines`), so a changed
kernel signature fails here, naming the port, instead of in the C compiler or at run time.
"""

from __future__ import annotations

from collections.abc import Mapping

import casadi as ca
import numpy as np

from trackslip_gen import __version__
from trackslip_gen.api_spec import EST_DIAGONAL, EST_STATE, EST_THETA, EST_UPPER, ROBOT
from trackslip_gen.emit.c import literal
from trackslip_gen.layout import (
    API_BASENAME,
    C_TARGETS,
    EST_API_BASENAME,
    EST_CONFIG_BASENAME,
    ESTIMATOR_BASENAME,
)
from trackslip_gen.templating import render, written_out
from trackslip_gen.wiring import lines

MAGIC = 0x7C5C0E57
EST_WIRING = f"{EST_API_BASENAME}_wiring.h"  # the glue trackslip_est.c includes (no API)
INCLUDES = (f'#include "{EST_API_BASENAME}.h"', f'#include "{EST_WIRING}"')  # of trackslip_est.c
EST_CONFIG = f"{EST_CONFIG_BASENAME}.h"  # the build's facts, which trackslip_est.h includes
HEADER_INCLUDES = (f'#include "{API_BASENAME}.h"', f'#include "{EST_CONFIG}"')  # of trackslip_est.h
# kernel → (what each input is given, where each output goes), by port name
CALLS = {
    "predict": (f"{ESTIMATOR_BASENAME}_predict",
                {"s": "est->state.s", "P": "est->state.P", "xi": "xi", "dt": "&dt", "q": "est->q",
                 "p": "est->p"},
                {"s_next": "next->s", "P_next": "next->P"}),
    "gyro": (f"{ESTIMATOR_BASENAME}_update_gyro",
             {"s": "est->state.s", "P": "est->state.P", "xi": "xi", "z_gyro": "&z_gyro",
              "sigma_gyro": "&est->sigma_gyro", "p": "est->p"},
             {"s_next": "next->s", "P_next": "next->P"}),
    "pose": (f"{ESTIMATOR_BASENAME}_update_pose",
             {"s": "est->state.s", "P": "est->state.P", "z_pose": "z", "sigma_pose": "est->sigma_pose"},
             {"s_next": "next->s", "P_next": "next->P"}),
    "output": (f"{ESTIMATOR_BASENAME}_output", {"s": "est->state.s", "xi": "xi", "p": "est->p"},
               {"q": "q_out", "eta": "eta_out", "a_hat": "a_out"}),
}

# The sizes of the API's arrays that are sized by the state (TRACKSLIP_EST_NS, _NP), by the
# C expression a port is wired to: a kernel whose port differs is refused at rendering.
HELD = {"est->state.s": len(EST_STATE), "est->state.P": len(EST_UPPER), "est->q": len(EST_STATE),
        "next->s": len(EST_STATE), "next->P": len(EST_UPPER)}


def _ports(function: ca.Function, side: str) -> tuple[tuple[str, int], ...]:
    n = function.n_in() if side == "in" else function.n_out()
    name = function.name_in if side == "in" else function.name_out
    size = function.numel_in if side == "in" else function.numel_out
    return tuple((name(k), size(k)) for k in range(n))


def _call(functions: Mapping[str, ca.Function], key: str, kernel: str, arguments: dict[str, str],
          results: dict[str, str]) -> dict:
    if kernel not in functions:
        raise ValueError(f"the estimator API needs the kernel {kernel}; got {sorted(functions)}")
    f = functions[kernel]
    wired = {**arguments, **results}
    for name, size in (*_ports(f, "in"), *_ports(f, "out")):
        held = HELD.get(wired.get(name, ""))
        if held is not None and size != held:
            raise ValueError(f"{kernel} {name}[{size}]: the estimator API's {wired[name]} holds "
                             f"{held} (api_spec.EST_STATE, EST_UPPER)")
    return {"key": key, "name": kernel,
            "lines": lines(kernel, _ports(f, "in"), _ports(f, "out"), arguments, results)}


def _upper_table() -> str:
    """The C initializer of ``upper[r][c]``: where entry (r, c) of P is among its stored
    upper entries (either triangle)."""
    n = len(EST_STATE)
    where = {rc: k for k, rc in enumerate(EST_UPPER)}
    rows = [", ".join(str(where[min(r, c), max(r, c)]) for c in range(n)) for r in range(n)]
    return "{" + ", ".join("{" + row + "}" for row in rows) + "}"


# The committed state's entries, each read into a local of trackslip_est_commit*: (C, local).
COMMITTED = tuple((f"{array}[{j}]", f"next_{array}{j}") for array, n in
                  (("s", len(EST_STATE)), ("P", len(EST_UPPER))) for j in range(n))


def _commit_tests() -> dict[str, str]:
    """The commits' tests of finiteness, a few terms a line: the sum of each entry times
    zero, and (for Eva) the comparisons of each with itself and the largest finite value."""
    def lines(terms: list[str], joiner: str, indent: str, per_line: int) -> str:
        rows = [joiner.join(terms[k:k + per_line]) for k in range(0, len(terms), per_line)]
        return (joiner.rstrip() + "\n" + indent).join(rows)

    entries = [local for _, local in COMMITTED]
    zeros = [f"({v} * TRACKSLIP_EST_ZERO)" for v in entries]
    compared = [f"({v} == {v}) && ({v} <= TRACKSLIP_EST_LARGEST) && ({v} >= -TRACKSLIP_EST_LARGEST)"
                for v in entries]
    return {"zero_test": f"(({lines(zeros, ' + ', ' ' * 7, 4)}) == TRACKSLIP_EST_ZERO)",
            "compared_test": f"({lines(compared, ' && ', ' ' * 6, 1)})"}


def render_est_api(functions: Mapping[str, ca.Function], precision: str) -> dict[str, str]:
    """``{trackslip_est.h, trackslip_est_config.h, trackslip_est_wiring.h, trackslip_est.c:
    text}`` in ``precision``."""
    header = [
        f"MCU-facing slip estimator API, precision {precision}",
        f"Generator: trackslip_gen {__version__} (CasADi {ca.__version__})",
        f"Source: templates/api/ over the kernels of {C_TARGETS[precision].files(ESTIMATOR_BASENAME)}",
        "DO NOT EDIT: generated by trackslip_gen.est_api; change the source and regenerate.",
    ]
    top = float(np.finfo(np.float32 if precision == "float" else np.float64).max)
    context = {"header": header, "api": API_BASENAME, "kernels_file": ESTIMATOR_BASENAME,
               "real": precision, "params": ROBOT, "state": EST_STATE, "n_p": len(EST_UPPER),
               "magic": f"0x{MAGIC:08X}", "theta": EST_THETA,
               "theta_variance": EST_UPPER.index((EST_THETA, EST_THETA)),
               "theta_cross": [k for k, (r, c) in enumerate(EST_UPPER)
                               if (r == EST_THETA) != (c == EST_THETA)],
               "upper_table": _upper_table(),
               "largest": literal(top, precision), "entries": COMMITTED,
               "variances": [dict(COMMITTED)[f"P[{k}]"] for k in EST_DIAGONAL], **_commit_tests(),
               "zero": literal(0.0, precision), "wiring": EST_WIRING,
               **{key: _call(functions, key, *call) for key, call in CALLS.items()}}
    return {f"{EST_API_BASENAME}.h": written_out(f"api/{EST_API_BASENAME}.h", header, HEADER_INCLUDES),
            EST_CONFIG: render(f"api/{EST_CONFIG}.j2", **context),
            EST_WIRING: render(f"api/{EST_WIRING}.j2", **context),
            f"{EST_API_BASENAME}.c": written_out(f"api/{EST_API_BASENAME}.c", header, INCLUDES)}
