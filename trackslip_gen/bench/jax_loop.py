"""The closed loops as JAX functions, two ways, for the diffrax side of `bench.sweep`.

Nothing is retyped. `evaluator`: each closed loop's CasADi Function (trackslip_gen.functions,
from the derived model) lowered and optimised into the `emit.ir.Kernel` that every emitter
prints (`emit.kernels`), its nodes run in their order on ``jax.numpy`` values — the Python
emitter's operation table with ``jnp`` in place of ``math`` (a comparison yields 1.0 or
0.0, an operand is true when non-zero, ``select`` is ``jnp.where``), so that ``jit`` and
``vmap`` trace it. `lambdified`: the derived SymPy function itself (derive/closed_loop.py)
printed by SymPy's JAX printer, its steps as assignments in order and its outputs as
expressions of them: what a careful JAX user writes from the equations, without CasADi and
without the IR's node-by-node form. The slip i(t) of a segment and its rate are the text
`profile.SLIP`, `profile.SLIP_RATE` evaluated on arrays (`slip`).

Needs the optional ``bench`` extra (jax, diffrax).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import jax.numpy as jnp
import sympy as sp

from trackslip_gen.derive.model import SymbolicFunction, derived_model
from trackslip_gen.emit.ir import Kernel
from trackslip_gen.sim import profile


def _truth(x):
    return x != 0.0


def _bool(x):
    return jnp.where(x, 1.0, 0.0)


OPS: dict[str, Callable] = {
    "add": lambda a, b: a + b,
    "sub": lambda a, b: a - b,
    "mul": lambda a, b: a * b,
    "div": lambda a, b: a / b,
    "neg": lambda a: -a,
    "pow": jnp.power,
    "sqrt": jnp.sqrt,
    "exp": jnp.exp,
    "log": jnp.log,
    "sin": jnp.sin,
    "cos": jnp.cos,
    "tan": jnp.tan,
    "atan": jnp.arctan,
    "atan2": jnp.arctan2,
    "fabs": jnp.abs,
    "floor": jnp.floor,
    "sign": jnp.sign,
    "fmin": jnp.fmin,
    "fmax": jnp.fmax,
    "lt": lambda a, b: _bool(a < b),
    "le": lambda a, b: _bool(a <= b),
    "eq": lambda a, b: _bool(a == b),
    "ne": lambda a, b: _bool(a != b),
    "not": lambda a: _bool(~_truth(a)),
    "and": lambda a, b: _bool(_truth(a) & _truth(b)),
    "or": lambda a, b: _bool(_truth(a) | _truth(b)),
    "select": lambda c, a, b: jnp.where(_truth(c), a, b),
}


def evaluator(kernel: Kernel) -> Callable[[Sequence], list]:
    """inputs (one array per input port, in order) → outputs (one array per output port):
    ``kernel``'s nodes evaluated with `OPS`."""
    missing = sorted({n.op for n in kernel.nodes} - set(OPS) - {"const", "input"})
    if missing:
        raise ValueError(f"{kernel.name}: no JAX operation for {', '.join(missing)}")

    def call(inputs: Sequence) -> list:
        values: list = []
        for node in kernel.nodes:
            if node.op == "const":
                values.append(jnp.asarray(node.value))
            elif node.op == "input":
                values.append(jnp.reshape(inputs[node.slot[0]], (-1,))[node.slot[1]])
            else:
                values.append(OPS[node.op](*(values[a] for a in node.args)))
        return [jnp.stack([values[n] for n in result]) for result in kernel.results]
    return call


def derived_closed_loop(name: str) -> SymbolicFunction:
    """The derived model's closed loop whose function name is ``name``."""
    model = derived_model()
    loops = (model.closed_loop, model.closed_loop_paper, model.closed_loop_corrected)
    return next(fn for fn in loops if fn.name == name)


def lambdified(fn: SymbolicFunction) -> Callable[[Sequence], list]:
    """inputs (one array per input port, in order) → outputs (one array per output port):
    ``fn``'s steps and outputs printed by SymPy's JAX printer."""
    args = [symbol for _, symbols in fn.inputs for symbol in symbols]
    sizes = [len(symbols) for _, symbols in fn.inputs]
    f = sp.lambdify(args, [list(out) for _, out in fn.outputs], modules="jax",
                    cse=lambda exprs: (list(fn.steps), exprs))

    def call(inputs: Sequence) -> list:
        flat = [jnp.reshape(x, (-1,))[k] for x, n in zip(inputs, sizes, strict=True) for k in range(n)]
        return [jnp.stack(out) for out in f(*flat)]
    return call


# profile.SLIP and SLIP_RATE, the text the C loop and `profile.Segment` are made from; the
# sine part is always added (it is exactly 0 when c2 = 0: a traced c2 cannot pick a branch)
_SLIP, _SLIP_RATE = (compile(" + ".join(f"({part})" for part in formula), "<slip formula>", "eval")
                     for formula in (profile.SLIP, profile.SLIP_RATE))


def slip(coefficients, t):
    """(i, di/dt) at t of a segment whose coefficients are `profile.COEFFICIENTS`."""
    names = {name: coefficients[n] for n, name in enumerate(profile.COEFFICIENTS)}
    names.update(u=t - names["t0"], sin=jnp.sin, cos=jnp.cos)
    return tuple(eval(code, {"__builtins__": {}}, names) for code in (_SLIP, _SLIP_RATE))
