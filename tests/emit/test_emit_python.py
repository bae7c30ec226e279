"""The generated Python module: agreement with CasADi, argument checking, no casadi import."""

from __future__ import annotations

import ast
import os
import subprocess
import sys

import casadi as ca
import numpy as np
import pytest
from emit_toys import ALL_OPS_ARGS, DOCS, FLOATS, all_ops_function, casadi_outputs, flat
from hypothesis import given, settings
from hypothesis import strategies as st

from trackslip_gen import emit

ALL_OPS = all_ops_function()


@settings(max_examples=200, deadline=None)
@given(ALL_OPS_ARGS)
def test_python_matches_casadi(toys_module, args):
    got = toys_module.all_ops(*args)
    for value, expected in zip(got, casadi_outputs(ALL_OPS, *args), strict=True):
        np.testing.assert_allclose(flat(value), expected, rtol=1e-12, atol=1e-300)


def test_return_types(toys_module):
    energy, v, mm = toys_module.all_ops([0.1, 0.2, 0.3], 0.5, np.eye(2))
    assert type(energy) is float
    assert v.shape == (9,) and v.dtype == np.float64
    assert mm.shape == (2, 2)
    a, b = toys_module.small(np.float32(0.25))
    assert (type(a), type(b)) == (float, float) and b == 2.5
    assert toys_module.small(np.array([0.25]))[0] == a  # a (1,) array is accepted for 1x1


def test_matrix_inputs_and_outputs_are_not_transposed(toys_module):
    m = np.array([[1.0, 2.0], [3.0, 4.0]])
    _, _, mm = toys_module.all_ops([0.0, 0.0, 0.0], 0.0, m)
    np.testing.assert_allclose(mm, np.asarray(ALL_OPS([0, 0, 0], 0, m)[2]), rtol=1e-15)


@pytest.mark.parametrize(
    ("args", "pattern"),
    [
        (([1.0, 2.0], 0.5, np.eye(2)), r"all_ops\(\): argument 'q' expects shape \(3,\), got shape \(2,\)"),
        (([1.0, 2.0, 3.0], [0.5, 1.0], np.eye(2)), r"argument 'u' expects shape \(\) .*got shape \(2,\)"),
        (([1.0, 2.0, 3.0], 0.5, np.ones(4)), r"argument 'M' expects shape \(2, 2\), got shape \(4,\)"),
        (([1.0, 2.0, 3.0], 0.5, np.ones((2, 2, 1))), r"argument 'M' expects shape \(2, 2\)"),
        (("abc", 0.5, np.eye(2)), r"argument 'q' must be real numbers"),
        (([1.0, 2.0, 3.0], None, np.eye(2)), r"argument 'u' must be real numbers"),
        (([1.0, 2.0, 1j], 0.5, np.eye(2)), r"argument 'q' must be real numbers"),
        (([[1.0], [2.0, 3.0]], 0.5, np.eye(2)), r"argument 'q' must be real numbers"),
    ],
)
def test_bad_arguments_raise_value_error_naming_them(toys_module, args, pattern):
    with pytest.raises(ValueError, match=pattern):
        toys_module.all_ops(*args)


def test_module_imports_only_math_and_numpy(generated):
    imported = set()
    for node in ast.walk(ast.parse((generated["python"] / "toys.py").read_text())):
        if isinstance(node, ast.Import):
            imported |= {alias.name.split(".")[0] for alias in node.names}
        elif isinstance(node, ast.ImportFrom):
            imported.add(node.module.split(".")[0])
    assert imported == {"math", "numpy"}


def test_module_works_without_casadi(generated):
    script = (
        "import sys; sys.modules['casadi'] = None\n"
        "import runpy\n"
        f"m = runpy.run_path({str(generated['python'] / 'toys.py')!r})\n"
        "print(m['small'](0.5)[1])\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=env)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "2.5"


def test_sparse_input_and_output_are_dense_in_python():
    lower_triangle = ca.SX.sym("L", ca.Sparsity.lower(2))
    out = ca.SX(3, 1)
    out[2] = lower_triangle[1, 0] * lower_triangle[1, 1]
    f = ca.Function("sparse", [lower_triangle], [out], ["L"], ["y"])
    namespace: dict = {}
    exec(emit.PythonConfig().render(emit.kernels([f]), "m", "test", {})["m.py"], namespace)
    m = np.array([[1.0, 7.0], [2.0, 3.0]])  # the 7 is outside the pattern: CasADi drops it
    np.testing.assert_array_equal(namespace["sparse"](m), [0.0, 0.0, 6.0])
    np.testing.assert_array_equal(casadi_outputs(f, m)[0], [0.0, 0.0, 6.0])


def test_docstrings_carry_the_docs(toys_module):
    summary, blank, *doc = toys_module.all_ops.__doc__.strip().splitlines()
    assert summary.startswith("toy_all_ops: (q[3], u, M[2x2]) -> (energy, v[9], MM[2x2]); ")
    assert blank == "" and " ".join(line.strip() for line in doc) == DOCS["toy_all_ops"]
    assert toys_module.small.__doc__.startswith("toy_small: (x) -> (a, b); ")
    assert "\n" not in toys_module.small.__doc__
    f = ca.Function("f", [ca.SX.sym("x")], [ca.SX.sym("x") * 0 + 1])
    for bad in ('say """', "a \\ b"):
        with pytest.raises(ValueError, match="the doc of f must not contain"):
            emit.PythonConfig().render(emit.kernels([f]), "m", "test", {"f": bad})


def test_bad_public_names_are_rejected():
    f = ca.Function("f", [ca.SX.sym("x")], [ca.SX.sym("x") * 0 + 1])
    for name in ("lambda", "_hidden", "np", "not valid"):
        with pytest.raises(ValueError, match="not usable in the Python module"):
            emit.PythonConfig({"f": name}).render(emit.kernels([f]), "m", "test", {})
    with pytest.raises(ValueError, match="names has no function named g"):
        emit.PythonConfig({"g": "x"}).render(emit.kernels([f]), "m", "test", {})


# Random expressions over the supported operations, domain-safe for inputs in [-2, 2]
# (so the Python math module never raises): the generated code must reproduce CasADi.
X = ca.SX.sym("x", 3)
LEAVES = st.sampled_from([X[0], X[1], X[2], ca.SX(0.5), ca.SX(-1.25), ca.SX(3.0)])
UNARY = [ca.sin, ca.cos, ca.atan, lambda a: ca.tan(ca.sin(a)), lambda a: ca.exp(ca.sin(a)),
         lambda a: ca.sqrt(a * a + 0.5), lambda a: ca.log(a * a + 0.5), ca.fabs, ca.sign,
         lambda a: -a, lambda a: a * a, lambda a: 2 * a, lambda a: a / 4]
BINARY = [lambda a, b: a + b, lambda a, b: a - b, lambda a, b: a * b,
          lambda a, b: a / (b * b + 0.5), ca.atan2, lambda a, b: ca.power(a * a + 0.5, ca.sin(b)),
          lambda a, b: ca.constpow(a * a + 0.5, 3) - b]


def expressions() -> st.SearchStrategy:
    def extend(children: st.SearchStrategy) -> st.SearchStrategy:
        unary = st.tuples(st.sampled_from(UNARY), children).map(lambda t: t[0](t[1]))
        binary = st.tuples(st.sampled_from(BINARY), children, children).map(
            lambda t: t[0](t[1], t[2]))
        return unary | binary

    return st.recursive(LEAVES, extend, max_leaves=10)


@pytest.mark.slow
@settings(max_examples=200, deadline=None)
@given(st.lists(expressions(), min_size=1, max_size=3), st.lists(FLOATS, min_size=3, max_size=3))
def test_random_expressions_match_casadi(outputs, point):
    f = ca.Function("rand", [X], [ca.vertcat(*outputs)], ["x"], ["y"])
    text = emit.PythonConfig().render(emit.kernels([f]), "rand", "random", {})["rand.py"]
    namespace: dict = {}
    exec(compile(text, "rand.py", "exec"), namespace)
    got = flat(namespace["rand"](point))
    expected = casadi_outputs(f, point)[0]
    np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-300)


def test_a_module_carries_only_the_argument_checks_its_inputs_need():
    s, x = ca.SX.sym("s"), ca.SX.sym("x", 2)
    scalar = ca.Function("halve", [s], [s * 0.5])
    array = ca.Function("twice", [x], [2 * x])
    for function, present, absent in ((scalar, "_scalar", "_array"), (array, "_array", "_scalar")):
        text = emit.PythonConfig().render(emit.kernels([function]), "m", "toy", {})["m.py"]
        defined = {node.name for node in ast.parse(text).body if isinstance(node, ast.FunctionDef)}
        assert {"_numeric", present} <= defined and absent not in defined
        namespace: dict = {}
        exec(compile(text, "m.py", "exec"), namespace)
        with pytest.raises(ValueError, match="must be real numbers"):
            namespace[function.name()]("no number")
