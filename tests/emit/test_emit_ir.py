"""The SX walk and the optimisation passes."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from emit_toys import all_ops_function, casadi_outputs, small_function

from trackslip_gen.emit import Kernel, UnsupportedOperation, lower, optimize
from trackslip_gen.emit.ir import SUPPORTED_OPCODES, Node, Port


def opcodes(function: ca.Function) -> set[int]:
    return {function.instruction_id(k) for k in range(function.n_instructions())}


def test_toys_exercise_every_supported_opcode():
    used = opcodes(all_ops_function()) | opcodes(small_function())
    assert used == SUPPORTED_OPCODES


def test_unsupported_opcode_is_named():
    x = ca.SX.sym("x")
    with pytest.raises(UnsupportedOperation, match=r"f_erf: CasADi operation OP_ERF"):
        lower(ca.Function("f_erf", [x], [ca.erf(x) + 1]))


def test_mx_function_is_rejected():
    x = ca.MX.sym("x")
    with pytest.raises(ValueError, match=r"expected an SX Function.*expand"):
        lower(ca.Function("f_mx", [x], [ca.sin(x)]))


def duplicates_function(**options) -> ca.Function:
    x, y = ca.SX.sym("x"), ca.SX.sym("y")
    e = (ca.sin(x) * y + y * ca.sin(x) + ca.cos(x) * ca.sin(x) - ca.sin(x) * ca.cos(x) * 2
         + ca.sqrt(x * x + 1) / ca.sqrt(x * x + 1))
    return ca.Function("dup", [x, y], [e, ca.sin(x)], options)


def test_cse_reduces_operation_count():
    raw = lower(duplicates_function())
    ours = optimize(raw)
    assert (raw.operation_count, ours.operation_count) == (23, 13)
    assert raw.op_histogram()["sin"] == 5
    assert {op: ours.op_histogram()[op] for op in ("sin", "cos", "sqrt")} == {
        "sin": 1, "cos": 1, "sqrt": 1}


def test_passes_beat_casadi_cse_on_the_toy():
    f = all_ops_function()
    casadi_cse = ca.Function(f.name(), f.sx_in(), f.call(f.sx_in()), {"cse": True})
    ours = optimize(lower(f))
    assert ours.operation_count < lower(casadi_cse).operation_count < lower(f).operation_count


def kernel(nodes: list[Node], results: list[int]) -> Kernel:
    return Kernel("k", (Port("x", 1, 1),), tuple(Port(f"r{i}", 1, 1) for i in results),
                  tuple(nodes), tuple((r,) for r in results))


def evaluate(k: Kernel, x: float) -> list[float]:
    """Reference interpreter of the IR (numpy float64)."""
    from trackslip_gen.emit.ir import OPS

    values: list[np.float64] = []
    with np.errstate(all="ignore"):
        for node in k.nodes:
            if node.op == "const":
                values.append(np.float64(node.value))
            elif node.op == "input":
                values.append(np.float64(x))
            else:
                values.append(OPS[node.op].evaluate(*(values[a] for a in node.args)))
    return [float(values[r[0]]) for r in k.results]


def c(value: float) -> Node:
    return Node("const", value=value)


def op(name: str, *args: int) -> Node:
    return Node(name, args)


CLEANUPS = kernel(
    [
        Node("input", slot=(0, 0)),  # 0: x
        c(1.0), op("mul", 0, 1),  # 2: x*1
        c(0.0), op("add", 2, 3),  # 4: x*1 + 0
        op("neg", 0), op("neg", 5),  # 6: -(-x)
        c(2.0), op("mul", 0, 7),  # 8: x*2 -> x + x
        c(4.0), op("div", 0, 9),  # 10: x/4 -> x*0.25
        c(3.0), op("div", 0, 11),  # 12: x/3 stays a division
        op("add", 0, 5),  # 13: x + (-x) -> x - x
        op("mul", 5, 11),  # 14: (-x)*3 -> x*-3
        c(6.0), op("sqrt", 15), op("mul", 0, 16),  # 17: x*sqrt(6) folded
        op("sin", 0), op("mul", 18, 0), op("mul", 0, 18),  # 20: duplicate of 19
        op("neg", 1),  # 21: -1, folded
    ],
    [4, 6, 8, 10, 12, 13, 14, 17, 19, 20, 21],
)


def test_exact_cleanups_and_folding():
    before = CLEANUPS.operation_count
    after = optimize(CLEANUPS)
    assert after.op_histogram() == {"add": 1, "div": 1, "mul": 4, "sin": 1, "sub": 1}
    assert after.operation_count < before
    assert after.results[0] == after.results[1]  # x*1+0 and -(-x) are both x
    assert after.results[8] == after.results[9]
    for x in (0.7, -3.1, 1e-300, 2.5e300, float("inf"), float("nan")):
        expected, got = evaluate(CLEANUPS, x), evaluate(after, x)
        np.testing.assert_array_equal(got, expected)


@pytest.mark.parametrize(
    ("exponent", "ops"),
    [
        (0.0, {}),
        (1.0, {}),
        (2.0, {"mul": 1}),
        (5.0, {"mul": 3}),
        (-3.0, {"mul": 2, "div": 1}),
        (0.5, {"sqrt": 1}),
        (-1.5, {"sqrt": 1, "mul": 1, "div": 1}),
        (2.5, {"sqrt": 1, "mul": 2}),
        (0.3, {"pow": 1}),
        (100.0, {"pow": 1}),
    ],
)
def test_constant_powers_are_lowered(exponent, ops):
    k = kernel([Node("input", slot=(0, 0)), c(exponent), op("pow", 0, 1)], [2])
    lowered = optimize(k)
    assert lowered.op_histogram() == dict(sorted(ops.items()))
    for x in (0.3, 1.7, 12.0):
        np.testing.assert_allclose(evaluate(lowered, x), x**exponent, rtol=3e-15)


def test_structural_zeros_become_dense_constants():
    x = ca.SX.sym("x", 2)
    out = ca.SX(3, 1)
    out[1] = ca.sin(x[0])
    f = ca.Function("sparse_out", [x], [out])
    k = optimize(lower(f))
    assert k.outputs[0].size == 3
    values = [k.nodes[r] for r in k.results[0]]
    assert values[0] == values[2] == Node("const", value=0.0)
    assert values[1].op == "sin"
    np.testing.assert_array_equal(casadi_outputs(f, [0.5, 1.0])[0], [0.0, np.sin(0.5), 0.0])


def test_optimize_is_idempotent():
    once = optimize(lower(all_ops_function()))
    assert optimize(once) == once


def test_if_else_becomes_one_select_and_negated_conditions_swap_branches():
    x, y = ca.SX.sym("x"), ca.SX.sym("y")
    f = ca.Function("f_if", [x, y], [ca.if_else(x < y, ca.sin(x), ca.cos(y)),
                                     ca.if_else(ca.logic_not(x <= y), x, 0),
                                     ca.if_else(x < 1, y, y)])
    raw = lower(f)
    # CasADi builds if_else(c, a, b) as if_else_zero(c, a) + if_else_zero(!c, b)
    assert raw.op_histogram()["select"] == 5 and raw.op_histogram()["not"] == 3
    k = optimize(raw)
    # the first: one select on (x < y); the second: select(x <= y, 0, x), its not dropped;
    # the third: both branches equal, no select at all
    assert k.op_histogram() == {"cos": 1, "le": 1, "lt": 1, "select": 2, "sin": 1}
    first, second, third = (k.nodes[r[0]] for r in k.results)
    assert first.op == "select" and k.nodes[first.args[0]].op == "lt"
    assert second.op == "select" and k.nodes[second.args[1]] == Node("const", value=0.0)
    assert third == Node("input", slot=(1, 0))
    for point in ((0.3, 0.7), (0.7, 0.3), (0.5, 0.5), (float("nan"), 1.0)):
        expected = np.concatenate(casadi_outputs(f, *point))
        got = evaluate_inputs(k, point)
        np.testing.assert_array_equal(got, expected)


def evaluate_inputs(k: Kernel, inputs: tuple[float, ...]) -> np.ndarray:
    """The kernel's outputs by the reference semantics of each IR op (1x1 inputs)."""
    from trackslip_gen.emit.ir import OPS

    values = []
    for node in k.nodes:
        if node.op == "const":
            values.append(np.float64(node.value))
        elif node.op == "input":
            values.append(np.float64(inputs[node.slot[0]]))
        else:
            values.append(np.float64(OPS[node.op].evaluate(*(values[a] for a in node.args))))
    return np.array([values[r] for out in k.results for r in out])
