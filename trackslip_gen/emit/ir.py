"""The intermediate representation shared by every emitter, and its optimisation passes.

`lower` walks the algorithm of an SX `casadi.Function` (one CasADi instruction
after another, work-vector slots renamed to SSA values) into a `Kernel`;
`optimize` rebuilds it through constant folding, exact algebraic cleanups,
power lowering and common-subexpression elimination, then drops dead code.
Emitters print the optimised nodes in order, so every backend performs the
same operations in the same order.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass

import casadi as ca
import numpy as np

__all__ = [
    "OPS",
    "SUPPORTED_OPCODES",
    "Kernel",
    "Node",
    "Port",
    "UnsupportedOperation",
    "lower",
    "optimize",
]


@dataclass(frozen=True)
class OpSpec:
    """An IR operation: arity, reference evaluation (for folding), commutativity."""

    arity: int
    evaluate: Callable[..., np.float64]
    commutative: bool = False


OPS: dict[str, OpSpec] = {
    "add": OpSpec(2, np.add, commutative=True),
    "sub": OpSpec(2, np.subtract),
    "mul": OpSpec(2, np.multiply, commutative=True),
    "div": OpSpec(2, np.divide),
    "neg": OpSpec(1, np.negative),
    "pow": OpSpec(2, np.power),
    "sqrt": OpSpec(1, np.sqrt),
    "exp": OpSpec(1, np.exp),
    "log": OpSpec(1, np.log),
    "sin": OpSpec(1, np.sin),
    "cos": OpSpec(1, np.cos),
    "tan": OpSpec(1, np.tan),
    "atan": OpSpec(1, np.arctan),
    "atan2": OpSpec(2, np.arctan2),
    "fabs": OpSpec(1, np.abs),
    "floor": OpSpec(1, np.floor),
    "sign": OpSpec(1, np.sign),
    # min/max as C99 fmin/fmax (a NaN operand yields the other one)
    "fmin": OpSpec(2, np.fmin),
    "fmax": OpSpec(2, np.fmax),
    # comparisons and logic: 1.0 for true, 0.0 for false; an operand is true when nonzero
    # (a NaN is true, as in C and Python)
    "lt": OpSpec(2, np.less),
    "le": OpSpec(2, np.less_equal),
    "eq": OpSpec(2, np.equal, commutative=True),
    "ne": OpSpec(2, np.not_equal, commutative=True),
    "not": OpSpec(1, np.logical_not),
    "and": OpSpec(2, np.logical_and, commutative=True),
    "or": OpSpec(2, np.logical_or, commutative=True),
    # select(c, a, b) = a if c is true else b
    "select": OpSpec(3, lambda c, a, b: a if c else b),
}

# CasADi opcodes that map one-to-one onto an IR operation.
_DIRECT = {
    ca.OP_ADD: "add",
    ca.OP_SUB: "sub",
    ca.OP_MUL: "mul",
    ca.OP_DIV: "div",
    ca.OP_NEG: "neg",
    ca.OP_POW: "pow",
    ca.OP_CONSTPOW: "pow",
    ca.OP_SQRT: "sqrt",
    ca.OP_EXP: "exp",
    ca.OP_LOG: "log",
    ca.OP_SIN: "sin",
    ca.OP_COS: "cos",
    ca.OP_TAN: "tan",
    ca.OP_ATAN: "atan",
    ca.OP_ATAN2: "atan2",
    ca.OP_FABS: "fabs",
    ca.OP_FLOOR: "floor",
    ca.OP_SIGN: "sign",
    ca.OP_FMIN: "fmin",
    ca.OP_FMAX: "fmax",
    ca.OP_LT: "lt",
    ca.OP_LE: "le",
    ca.OP_EQ: "eq",
    ca.OP_NE: "ne",
    ca.OP_NOT: "not",
    ca.OP_AND: "and",
    ca.OP_OR: "or",
}
# Opcodes `lower` rewrites (sq -> mul, twice -> add, inv -> div, if_else_zero(c, x) ->
# select(c, x, 0)) or handles itself.
_REWRITTEN = frozenset({ca.OP_SQ, ca.OP_TWICE, ca.OP_INV, ca.OP_IF_ELSE_ZERO})
_STRUCTURAL = frozenset({ca.OP_CONST, ca.OP_INPUT, ca.OP_OUTPUT})
SUPPORTED_OPCODES = frozenset(_DIRECT) | _REWRITTEN | _STRUCTURAL
_OPCODE_NAMES = {getattr(ca, n): n for n in sorted(dir(ca)) if n.startswith("OP_")}

# Integer exponents up to this size become multiplications (at most ~10 products).
_MAX_CHAIN_EXPONENT = 32


class UnsupportedOperation(ValueError):  # noqa: N818 (mirrors bridge.UnsupportedExpression)
    """A CasADi opcode that the emitters do not translate."""


@dataclass(frozen=True)
class Node:
    """One SSA value: a constant, an input nonzero, or an operation on earlier nodes."""

    op: str
    args: tuple[int, ...] = ()
    value: float = 0.0
    slot: tuple[int, int] = (0, 0)  # (input index, dense column-major index) for "input"


@dataclass(frozen=True)
class Port:
    """A named dense input or output of shape rows x cols."""

    name: str
    rows: int
    cols: int

    @property
    def size(self) -> int:
        return self.rows * self.cols


@dataclass(frozen=True)
class Kernel:
    """A function as topologically ordered nodes; `results[i]` lists output i's nodes."""

    name: str
    inputs: tuple[Port, ...]
    outputs: tuple[Port, ...]
    nodes: tuple[Node, ...]
    results: tuple[tuple[int, ...], ...]

    def op_histogram(self) -> dict[str, int]:
        """Operations per IR op name, sorted by name."""
        counts = Counter(n.op for n in self.nodes if n.op not in ("const", "input"))
        return dict(sorted(counts.items()))

    @property
    def operation_count(self) -> int:
        """Number of arithmetic and math operations (constants and input loads excluded)."""
        return sum(self.op_histogram().values())


def lower(function: ca.Function) -> Kernel:
    """Walk the algorithm of an SX Function into an unoptimised `Kernel`.

    Inputs and outputs are treated as dense (column-major); structural zeros of
    an output become the constant 0.  Raises `UnsupportedOperation` naming the
    opcode for anything outside `OPS`.
    """
    if not function.is_a("SXFunction"):
        raise ValueError(
            f"{function.name()}: expected an SX Function, got {function.class_name()}; "
            "call .expand() on it first"
        )
    nodes: list[Node] = []

    def add(node: Node) -> int:
        nodes.append(node)
        return len(nodes) - 1

    in_index = [_dense_indices(function.sparsity_in(i)) for i in range(function.n_in())]
    out_index = [_dense_indices(function.sparsity_out(i)) for i in range(function.n_out())]
    zero = add(Node("const", value=0.0))
    results = [[zero] * function.sparsity_out(i).numel() for i in range(function.n_out())]
    work: dict[int, int] = {}
    for k in range(function.n_instructions()):
        opcode = function.instruction_id(k)
        args = function.instruction_input(k)
        out = function.instruction_output(k)
        if opcode == ca.OP_CONST:
            work[out[0]] = add(Node("const", value=float(function.instruction_constant(k))))
        elif opcode == ca.OP_INPUT:
            work[out[0]] = add(Node("input", slot=(args[0], in_index[args[0]][args[1]])))
        elif opcode == ca.OP_OUTPUT:
            results[out[0]][out_index[out[0]][out[1]]] = work[args[0]]
        elif opcode == ca.OP_SQ:
            work[out[0]] = add(Node("mul", (work[args[0]], work[args[0]])))
        elif opcode == ca.OP_TWICE:
            work[out[0]] = add(Node("add", (work[args[0]], work[args[0]])))
        elif opcode == ca.OP_INV:
            one = add(Node("const", value=1.0))
            work[out[0]] = add(Node("div", (one, work[args[0]])))
        elif opcode == ca.OP_IF_ELSE_ZERO:
            zero_k = add(Node("const", value=0.0))
            work[out[0]] = add(Node("select", (work[args[0]], work[args[1]], zero_k)))
        elif opcode in _DIRECT:
            op = _DIRECT[opcode]
            work[out[0]] = add(Node(op, tuple(work[a] for a in args[: OPS[op].arity])))
        else:
            name = _OPCODE_NAMES.get(opcode, f"opcode {opcode}")
            supported = ", ".join(sorted(_OPCODE_NAMES[o] for o in SUPPORTED_OPCODES))
            raise UnsupportedOperation(
                f"{function.name()}: CasADi operation {name} (instruction {k}) is not "
                f"supported by the emitters; supported: {supported}"
            )
    return Kernel(
        name=function.name(),
        inputs=tuple(_port(function.name_in(i), function.sparsity_in(i))
                     for i in range(function.n_in())),
        outputs=tuple(_port(function.name_out(i), function.sparsity_out(i))
                      for i in range(function.n_out())),
        nodes=tuple(nodes),
        results=tuple(tuple(r) for r in results),
    )


def optimize(kernel: Kernel) -> Kernel:
    """Fold constants, apply exact cleanups and CSE, lower constant powers, drop dead code."""
    builder = _Builder()
    remap: list[int] = []
    for node in kernel.nodes:
        if node.op == "const":
            remap.append(builder.const(node.value))
        elif node.op == "input":
            remap.append(builder.input(node.slot))
        else:
            remap.append(builder.op(node.op, *(remap[a] for a in node.args)))
    results = tuple(tuple(remap[r] for r in out) for out in kernel.results)
    return _prune(kernel, builder.nodes, results)


def _port(name: str, sparsity: ca.Sparsity) -> Port:
    return Port(name, sparsity.size1(), sparsity.size2())


def _dense_indices(sparsity: ca.Sparsity) -> list[int]:
    """Column-major dense position of each structural nonzero."""
    rows = sparsity.row()
    return [col * sparsity.size1() + row for row, col in zip(rows, sparsity.get_col(), strict=True)]


def _prune(kernel: Kernel, nodes: list[Node], results: tuple[tuple[int, ...], ...]) -> Kernel:
    """Keep the nodes the results need: input loads first (by slot), then in order."""
    live = set()
    stack = [r for out in results for r in out]
    while stack:
        k = stack.pop()
        if k not in live:
            live.add(k)
            stack.extend(nodes[k].args)
    order = sorted((k for k in live if nodes[k].op == "input"), key=lambda k: nodes[k].slot)
    order += [k for k in range(len(nodes)) if k in live and nodes[k].op != "input"]
    new_id = {old: new for new, old in enumerate(order)}
    kept = tuple(
        Node(nodes[k].op, tuple(new_id[a] for a in nodes[k].args), nodes[k].value, nodes[k].slot)
        for k in order
    )
    return Kernel(kernel.name, kernel.inputs, kernel.outputs, kept,
                  tuple(tuple(new_id[r] for r in out) for out in results))


def _power_of_two_exponent(value: float) -> int | None:
    """k if value == ±2**k with 2**-k a normal float32 and float64 (so x/value == x*2**-k)."""
    mantissa, exponent = math.frexp(abs(value))
    if mantissa == 0.5 and -125 <= exponent - 1 <= 126:
        return exponent - 1
    return None


class _Builder:
    """Hash-consing node builder that simplifies each operation as it is added."""

    def __init__(self) -> None:
        self.nodes: list[Node] = []
        self._index: dict[tuple, int] = {}

    def _intern(self, key: tuple, node: Node) -> int:
        if key not in self._index:
            self.nodes.append(node)
            self._index[key] = len(self.nodes) - 1
        return self._index[key]

    def const(self, value: float) -> int:
        return self._intern(("const", float(value).hex()), Node("const", value=float(value)))

    def input(self, slot: tuple[int, int]) -> int:
        return self._intern(("input", slot), Node("input", slot=slot))

    def _value(self, k: int) -> float | None:
        node = self.nodes[k]
        return node.value if node.op == "const" else None

    def _negated(self, k: int) -> int | None:
        node = self.nodes[k]
        return node.args[0] if node.op == "neg" else None

    def op(self, op: str, *args: int) -> int:
        values = [self._value(a) for a in args]
        if all(v is not None for v in values):
            with np.errstate(all="ignore"):
                return self.const(float(OPS[op].evaluate(*(np.float64(v) for v in values))))
        rewritten = getattr(self, f"_rewrite_{op}", lambda *_: None)(*args)
        if rewritten is not None:
            return rewritten
        key = tuple(sorted(args)) if OPS[op].commutative else args
        return self._intern((op, *key), Node(op, args))

    # Exact rewrites (bit-for-bit identical results, except for the sign of a zero sum).

    def _rewrite_add(self, a: int, b: int) -> int | None:
        if self._value(b) == 0.0:
            return a
        if self._value(a) == 0.0:
            return b
        if (merged := self._merged_selects(a, b)) is not None:
            return merged
        if (y := self._negated(b)) is not None:
            return self.op("sub", a, y)
        if (x := self._negated(a)) is not None:
            return self.op("sub", b, x)
        return None

    def _rewrite_sub(self, a: int, b: int) -> int | None:
        if self._value(b) == 0.0:
            return a
        if (y := self._negated(b)) is not None:
            return self.op("add", a, y)
        return None

    def _rewrite_mul(self, a: int, b: int) -> int | None:
        if self._value(a) is not None:
            a, b = b, a
        c = self._value(b)
        x = self._negated(a)
        if c is not None:
            if c == 1.0:
                return a
            if c == -1.0:
                return self.op("neg", a)
            if c == 2.0:
                return self.op("add", a, a)
            if x is not None:
                return self.op("mul", x, self.const(-c))
        elif x is not None and (y := self._negated(b)) is not None:
            return self.op("mul", x, y)
        return None

    def _rewrite_div(self, a: int, b: int) -> int | None:
        c = self._value(b)
        x = self._negated(a)
        if c is not None:
            if c == 1.0:
                return a
            if c == -1.0:
                return self.op("neg", a)
            k = _power_of_two_exponent(c)
            if k is not None:
                return self.op("mul", a, self.const(math.copysign(2.0**-k, c)))
            if x is not None:
                return self.op("div", x, self.const(-c))
        elif x is not None and (y := self._negated(b)) is not None:
            return self.op("div", x, y)
        return None

    def _merged_selects(self, a: int, b: int) -> int | None:
        """select(c, x, 0) + select(c, 0, y) -> select(c, x, y): CasADi's if_else(c, x, y),
        which it builds as if_else_zero(c, x) + if_else_zero(!c, y)."""
        first, second = self.nodes[a], self.nodes[b]
        if first.op != "select" or second.op != "select" or first.args[0] != second.args[0]:
            return None
        (c, x1, y1), (_, x2, y2) = first.args, second.args
        if 0.0 not in (self._value(x1), self._value(x2)) or \
                0.0 not in (self._value(y1), self._value(y2)):
            return None
        return self.op("select", c, self.op("add", x1, x2), self.op("add", y1, y2))

    def _rewrite_select(self, c: int, a: int, b: int) -> int | None:
        condition = self._value(c)
        if condition is not None:
            return a if condition else b
        if a == b:
            return a
        if self.nodes[c].op == "not":
            return self.op("select", self.nodes[c].args[0], b, a)
        return None

    def _rewrite_neg(self, a: int) -> int | None:
        return self._negated(a)

    def _rewrite_fabs(self, a: int) -> int | None:
        if (x := self._negated(a)) is not None:
            return self.op("fabs", x)
        return a if self.nodes[a].op == "fabs" else None

    # Power lowering: rounding-level (not bit-exact) rewrites of pow with a constant exponent.

    def _rewrite_pow(self, a: int, b: int) -> int | None:
        e = self._value(b)
        if e is None:
            return None
        if e == 0.0:
            return self.const(1.0)
        doubled = 2.0 * abs(e)
        if doubled != int(doubled) or doubled > 2 * _MAX_CHAIN_EXPONENT + 1:
            return None
        whole = int(abs(e))
        result = self._chain(a, whole) if whole else None
        if doubled % 2:
            root = self.op("sqrt", a)
            result = root if result is None else self.op("mul", result, root)
        return result if e > 0 else self.op("div", self.const(1.0), result)

    def _chain(self, base: int, n: int) -> int:
        """base**n (n >= 1) by repeated squaring; squares are shared through CSE."""
        result = None
        square = base
        while True:
            if n & 1:
                result = square if result is None else self.op("mul", result, square)
            n >>= 1
            if not n:
                return result
            square = self.op("mul", square, square)
