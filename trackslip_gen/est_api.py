"""The MCU-facing estimator API: trackslip_est_init, _predict, _update_gyro, _update_pose and
_output around one filter's generated EKF kernels (`api_spec.FILTERS`: derive/estimator.py's
slip filter, derive/skid_estimator.py's skid filter; both in layout.ESTIMATOR_BASENAME),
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
from trackslip_gen.api_spec import ROBOT, Filter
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


def calls(f: Filter) -> dict[str, tuple[str, dict[str, str], dict[str, str]]]:
    """kernel → (its name, what each input is given, where each output goes), by port name."""
    speed = {"sigma_xi": "&est->sigma_xi"} if f.speed_noise else {}
    return {
        "predict": (f"{f.kernels}_predict",
                    {"s": "est->state.s", "P": "est->state.P", "xi": "xi", "dt": "&dt", "q": "est->q",
                     "p": "est->p"},
                    {"s_next": "next->s", "P_next": "next->P"}),
        "gyro": (f"{f.kernels}_update_gyro",
                 {"s": "est->state.s", "P": "est->state.P", "xi": "xi", "z_gyro": "&z_gyro",
                  "sigma_gyro": "&est->sigma_gyro", **speed, "p": "est->p"},
                 {"s_next": "next->s", "P_next": "next->P"}),
        "pose": (f"{f.kernels}_update_pose",
                 {"s": "est->state.s", "P": "est->state.P", "z_pose": "z", "sigma_pose": "est->sigma_pose"},
                 {"s_next": "next->s", "P_next": "next->P"}),
        "output": (f"{f.kernels}_output", {"s": "est->state.s", "xi": "xi", "p": "est->p"},
                   {"q": "q_out", "eta": "eta_out", f.slips: "a_out"}),
    }


def state_sized(f: Filter) -> dict[str, int]:
    """The sizes of the API's arrays that are sized by the state (TRACKSLIP_EST_NS, _NP), by
    the C expression a port is wired to: a kernel whose port differs is refused at rendering."""
    ns, n_p = len(f.state), len(f.upper)
    return {"est->state.s": ns, "est->state.P": n_p, "est->q": ns, "next->s": ns, "next->P": n_p}


def _ports(function: ca.Function, side: str) -> tuple[tuple[str, int], ...]:
    n = function.n_in() if side == "in" else function.n_out()
    name = function.name_in if side == "in" else function.name_out
    size = function.numel_in if side == "in" else function.numel_out
    return tuple((name(k), size(k)) for k in range(n))


def _call(functions: Mapping[str, ca.Function], f: Filter, key: str, kernel: str,
          arguments: dict[str, str], results: dict[str, str]) -> dict:
    if kernel not in functions:
        raise ValueError(f"the estimator API needs the kernel {kernel}; got {sorted(functions)}")
    function = functions[kernel]
    wired = {**arguments, **results}
    for name, size in (*_ports(function, "in"), *_ports(function, "out")):
        expected = state_sized(f).get(wired.get(name, ""))
        if expected is not None and size != expected:
            raise ValueError(f"{kernel} {name}[{size}]: the estimator API's {wired[name]} holds "
                             f"{expected} (api_spec.FILTERS {f.name}: its state)")
    return {"key": key, "name": kernel,
            "lines": lines(kernel, _ports(function, "in"), _ports(function, "out"), arguments, results)}


def _upper_table(f: Filter) -> str:
    """The C initializer of ``upper[r][c]``: where entry (r, c) of P is among its stored
    upper entries (either triangle)."""
    n = len(f.state)
    where = {rc: k for k, rc in enumerate(f.upper)}
    rows = [", ".join(str(where[min(r, c), max(r, c)]) for c in range(n)) for r in range(n)]
    return "{" + ", ".join("{" + row + "}" for row in rows) + "}"


def committed(f: Filter) -> tuple[tuple[str, str], ...]:
    """The committed state's entries, each read into a local of trackslip_est_commit*: (C, local)."""
    return tuple((f"{array}[{j}]", f"next_{array}{j}") for array, n in
                 (("s", len(f.state)), ("P", len(f.upper))) for j in range(n))


def _commit_tests(entries: list[str]) -> dict[str, str]:
    """The commits' tests of finiteness, a few terms a line: the sum of each entry times
    zero, and (for Eva) the comparisons of each with itself and the largest finite value."""
    def lines(terms: list[str], joiner: str, indent: str, per_line: int) -> str:
        rows = [joiner.join(terms[k:k + per_line]) for k in range(0, len(terms), per_line)]
        return (joiner.rstrip() + "\n" + indent).join(rows)

    zeros = [f"({v} * TRACKSLIP_EST_ZERO)" for v in entries]
    compared = [f"({v} == {v}) && ({v} <= TRACKSLIP_EST_LARGEST) && ({v} >= -TRACKSLIP_EST_LARGEST)"
                for v in entries]
    return {"zero_test": f"(({lines(zeros, ' + ', ' ' * 7, 4)}) == TRACKSLIP_EST_ZERO)",
            "compared_test": f"({lines(compared, ' && ', ' ' * 6, 1)})"}


def _held(f: Filter) -> dict[str, list[int]]:
    """The standstill freeze's indices (trackslip_est_late.c): the held entries of s, P's
    entries among them (kept) and between one of them and the rest (zeroed)."""
    kept = set(f.index(f.held))
    return {"held": list(f.index(f.held)),
            "held_p": [k for k, (r, c) in enumerate(f.upper) if r in kept and c in kept],
            "held_cross": [k for k, (r, c) in enumerate(f.upper) if (r in kept) != (c in kept)]}


def render_est_api(functions: Mapping[str, ca.Function], precision: str, f: Filter) -> dict[str, str]:
    """``{trackslip_est.h, trackslip_est_config.h, trackslip_est_wiring.h, trackslip_est.c:
    text}`` in ``precision`` around the filter ``f``."""
    header = [
        f"MCU-facing {f.name} estimator API, precision {precision}",
        f"Generator: trackslip_gen {__version__} (CasADi {ca.__version__})",
        f"Source: templates/api/ over the kernels {f.kernels}_* of "
        f"{C_TARGETS[precision].files(ESTIMATOR_BASENAME)}",
        "DO NOT EDIT: generated by trackslip_gen.est_api; change the source and regenerate.",
    ]
    top = float(np.finfo(np.float32 if precision == "float" else np.float64).max)
    wired = {key: _call(functions, f, key, *call) for key, call in calls(f).items()}
    slips = dict(_ports(functions[calls(f)["output"][0]], "out"))[f.slips]
    entries = committed(f)
    context = {"header": header, "api": API_BASENAME, "kernels_file": ESTIMATOR_BASENAME,
               "filter": f,
               "real": precision, "params": ROBOT, "state": f.state, "n_p": len(f.upper),
               "noise_units": f.noise_units, "n_slips": slips,
               "magic": f"0x{MAGIC:08X}", "positive": list(f.index(f.positive)), **_held(f),
               "upper_table": _upper_table(f),
               "largest": literal(top, precision), "entries": entries,
               "variances": [dict(entries)[f"P[{k}]"] for k in f.diagonal],
               **_commit_tests([local for _, local in entries]),
               "zero": literal(0.0, precision), "wiring": EST_WIRING, **wired}
    return {f"{EST_API_BASENAME}.h": written_out(f"api/{EST_API_BASENAME}.h", header, HEADER_INCLUDES),
            EST_CONFIG: render(f"api/{EST_CONFIG}.j2", **context),
            EST_WIRING: render(f"api/{EST_WIRING}.j2", **context),
            f"{EST_API_BASENAME}.c": written_out(f"api/{EST_API_BASENAME}.c", header, INCLUDES)}
