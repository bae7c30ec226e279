"""Toy CasADi Functions covering every supported opcode, and helpers to evaluate them."""

from __future__ import annotations

import importlib.util
import types
from pathlib import Path

import casadi as ca
import numpy as np
from hypothesis import strategies as st

from trackslip_gen import emit, layout

SOURCE = "toy functions from tests/emit/emit_toys.py"
BASENAME = "toys"
PYTHON_NAMES = {"toy_all_ops": "all_ops", "toy_small": "small"}
# One doc in the paper's kind of notation (the C backend writes it in ASCII); toy_small has none.
DOCS = {"toy_all_ops": "Every operation the IR supports, on q = (q₀, q₁, q₂), u and M: the "
                       "energy, the vector v and MM = M·Mᵀ cos q₀ + M/3 − M₀₁; γ₂θ̂ν ≠ 0."}
TARGETS = {layout.C_DOUBLE.folder: emit.CConfig("double"),
           layout.C_FLOAT.folder: emit.CConfig("float"),
           layout.PYTHON.folder: emit.PythonConfig(PYTHON_NAMES)}


def all_ops_function() -> ca.Function:
    """(q[3], u, M[2x2]) -> (energy, v[9], MM[2x2]); well defined for any real input."""
    q = ca.SX.sym("q", 3)
    u = ca.SX.sym("u")
    m = ca.SX.sym("M", 2, 2)
    s, c = ca.sin(q[0]), ca.cos(q[0])  # trigonometry of one shared argument
    r2 = q[1] * q[1] + 1  # sq, >= 1
    energy = s * c * u + ca.sqrt(r2) / (2 + c) - ca.exp(-u) * ca.log(r2)
    vector = ca.vertcat(
        ca.atan2(q[2], r2) + ca.atan(q[1]),
        ca.tan(0.4 * q[2]) - (-q[0]) * 2,  # tan, neg, twice
        r2**3 + r2**-1.5 + r2**0.3,  # constpow: integer, half-integer, general
        ca.power(r2, u / 4),  # pow with a symbolic exponent
        ca.fabs(q[1]) * ca.sign(q[2]) + 1 / r2 + ca.floor(1.5 * q[0]),  # fabs, sign, inv, floor
        ca.sin(q[0]) * ca.sin(q[0]) - ca.cos(q[0]) * u,  # the same sin/cos again
        ca.fmin(q[0], u) - ca.fmax(q[1], 2 * q[2]),  # fmin, fmax
        ca.if_else(ca.logic_or(ca.logic_and(q[0] <= q[1], u < 0), ca.logic_not(q[2] == u)),
                   q[0] * u, q[1] + 1),  # le, lt, and, or, not, eq, if_else_zero
        (q[1] != u) * 3 + ca.if_else(q[2] > 0, 0, q[1]),  # ne as a number, one branch 0
    )
    matrix = ca.mtimes(m, m.T) * c + m / 3 - m[0, 1]
    return ca.Function("toy_all_ops", [q, u, m], [energy, vector, matrix],
                       ["q", "u", "M"], ["energy", "v", "MM"])


def small_function() -> ca.Function:
    """(x) -> (a, b): two 1x1 outputs, one of them constant."""
    x = ca.SX.sym("x")
    return ca.Function("toy_small", [x], [ca.sin(x) * ca.cos(x), ca.SX(2.5)], ["x"], ["a", "b"])


def functions() -> list[ca.Function]:
    return [all_ops_function(), small_function()]


# Inputs exactly representable in float32, so the float kernel sees the same point.
FLOATS = st.floats(-2.0, 2.0, width=32)
ALL_OPS_ARGS = st.tuples(
    st.lists(FLOATS, min_size=3, max_size=3).map(np.array),
    FLOATS,
    st.lists(FLOATS, min_size=4, max_size=4).map(lambda v: np.array(v).reshape(2, 2)),
)


def casadi_outputs(function: ca.Function, *args) -> list[np.ndarray]:
    """CasADi's own evaluation, each output flattened column-major."""
    return [np.asarray(v).ravel(order="F") for v in function.call(list(args))]


def flat(value) -> np.ndarray:
    return np.asarray(value, dtype=float).ravel(order="F")


def load_module(path: Path) -> types.ModuleType:
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
