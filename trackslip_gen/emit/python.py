"""Python backend: a dependency-free module (math and numpy only) with one function per kernel."""

from __future__ import annotations

import ast
import keyword
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import ClassVar

from trackslip_gen.emit.ir import Kernel, Port
from trackslip_gen.emit.render import count_text, doc_lines, operands, provenance, signature
from trackslip_gen.templating import render, source

ARGUMENTS = "python/arguments.py"  # the argument checks, ordinary Python
_EXPRESSIONS = {
    "add": "{0} + {1}",
    "sub": "{0} - {1}",
    "mul": "{0} * {1}",
    "div": "{0} / {1}",
    "neg": "-{0}",
    "pow": "math.pow({0}, {1})",
    "sqrt": "math.sqrt({0})",
    "exp": "math.exp({0})",
    "log": "math.log({0})",
    "sin": "math.sin({0})",
    "cos": "math.cos({0})",
    "tan": "math.tan({0})",
    "atan": "math.atan({0})",
    "atan2": "math.atan2({0}, {1})",
    "fabs": "abs({0})",
    "floor": "float(np.floor({0}))",  # math.floor raises on NaN and infinities
    "sign": "1.0 if {0} > 0.0 else (-1.0 if {0} < 0.0 else {0})",
    "fmin": "{1} if {0} > {1} or {0} != {0} else {0}",
    "fmax": "{1} if {0} < {1} or {0} != {0} else {0}",
    "lt": "1.0 if {0} < {1} else 0.0",
    "le": "1.0 if {0} <= {1} else 0.0",
    "eq": "1.0 if {0} == {1} else 0.0",
    "ne": "1.0 if {0} != {1} else 0.0",
    "not": "0.0 if {0} else 1.0",
    "and": "1.0 if {0} and {1} else 0.0",
    "or": "1.0 if {0} or {1} else 0.0",
    "select": "{1} if {0} else {2}",
}

# Names the generated module defines itself; public names must not shadow them.
_RESERVED = frozenset({"math", "np", "ArrayLike", "KERNELS"})


@dataclass(frozen=True)
class PythonConfig:
    """The Python backend: ``basename.py`` from `TEMPLATES`, one function per kernel.

    ``names`` maps CasADi names to public Python names (a function missing from it keeps
    its CasADi name).
    """

    names: Mapping[str, str] = field(default_factory=dict)

    TEMPLATES: ClassVar[Mapping[str, str]] = {".py": "python/module.py.j2"}

    def render(self, kernels: Sequence[Kernel], basename: str, source: str,
               docs: Mapping[str, str]) -> dict[str, str]:
        """The module of optimised kernels: {filename: text}; each function's doc (`docs`
        by kernel name) in its docstring."""
        unknown = sorted(set(self.names) - {k.name for k in kernels})
        if unknown:
            raise ValueError(f"names has no function named {', '.join(unknown)}")
        public = [self.names.get(k.name, k.name) for k in kernels]
        for name in public:
            _check_identifier(name, "public function name")
        if len(set(public)) != len(public):
            raise ValueError(f"public Python names are not unique: {public}")
        lines = doc_lines(kernels, docs, ['"""', "\\"])
        functions = [{**_function(k, name), "doc": doc}
                     for k, name, doc in zip(kernels, public, lines, strict=True)]
        context = {
            "header": provenance(kernels, source, "Python kernels (math and numpy only)", public),
            "functions": functions,
            "exports": sorted(public),
            "helpers": helpers(any(f["needs_scalar"] for f in functions),
                               any(f["needs_array"] for f in functions)),
            "ports": [(k.name, name, _ports(k.inputs), _ports(k.outputs))
                      for k, name in zip(kernels, public, strict=True)],
        }
        return {basename + suffix: render(template, **context)
                for suffix, template in self.TEMPLATES.items()}


def helpers(scalar: bool, array: bool) -> list[str]:
    """The source of the argument checks a module needs (templates/python/arguments.py):
    ``_numeric`` for either, ``_scalar`` for 1x1 inputs, ``_array`` for the others."""
    wanted = {"_numeric": scalar or array, "_scalar": scalar, "_array": array}
    text = source(ARGUMENTS)
    definitions = {node.name: ast.get_source_segment(text, node) for node in ast.parse(text).body
                   if isinstance(node, ast.FunctionDef)}
    if set(definitions) != set(wanted):
        raise ValueError(f"templates/{ARGUMENTS} defines {sorted(definitions)}, not {sorted(wanted)}")
    return [definitions[name] for name, needed in wanted.items() if needed]


def _ports(ports: Sequence[Port]) -> str:
    """A tuple of (name, size) pairs as Python text."""
    items = "".join(f"({p.name!r}, {p.size}), " for p in ports)
    return f"({items.rstrip(', ')}{',' if len(ports) == 1 else ''})"


def _check_identifier(name: str, what: str) -> None:
    if not name.isidentifier() or keyword.iskeyword(name) or name.startswith("_") \
            or name in _RESERVED:
        raise ValueError(
            f"{what} {name!r} is not usable in the Python module: it must be an identifier, "
            f"not a keyword, not start with '_', and not be one of {sorted(_RESERVED)}"
        )


def _literal(value: float) -> str:
    if math.isnan(value):
        return "math.nan"
    text = repr(value) if math.isfinite(value) else ("math.inf" if value > 0 else "-math.inf")
    return f"({text})" if text.startswith("-") else text


def _shape(port: Port) -> tuple[int, ...]:
    """The NumPy shape of a port: () for 1x1, (n,) for vectors, (rows, cols) otherwise."""
    if port.size == 1:
        return ()
    if port.rows == 1 or port.cols == 1:
        return (port.size,)
    return (port.rows, port.cols)


def _function(kernel: Kernel, public: str) -> dict:
    for port in kernel.inputs:
        _check_identifier(port.name, f"{kernel.name} input name")
    names = operands(kernel, _literal, lambda i, j: f"_x{i}_{j}", "_t{}")
    loaded = {node.slot: names[k] for k, node in enumerate(kernel.nodes) if node.op == "input"}
    body = []
    for i, port in enumerate(kernel.inputs):
        shape = _shape(port)
        targets = [loaded.get((i, j), "_") for j in range(port.size)]
        call = (f'_scalar({port.name}, "{public}", "{port.name}")' if shape == ()
                else f'_array({port.name}, "{public}", "{port.name}", {shape})')
        if all(t == "_" for t in targets):
            body.append(call)
        else:
            body.append(f"{', '.join(targets)} = {call}")
    for k, node in enumerate(kernel.nodes):
        if node.op not in ("const", "input"):
            expression = _EXPRESSIONS[node.op].format(*(names[a] for a in node.args))
            body.append(f"{names[k]} = {expression}")
    values = [_value(port, [names[r] for r in out])
              for port, out in zip(kernel.outputs, kernel.results, strict=True)]
    kinds = ["float" if _shape(p) == () else "np.ndarray" for p in kernel.outputs]
    returns = kinds[0] if len(kinds) == 1 else f"tuple[{', '.join(kinds)}]" if kinds else "None"
    params = [f"{p.name}: {'float' if _shape(p) == () else 'ArrayLike'}" for p in kernel.inputs]
    return {
        "name": public,
        "params": params,
        "returns": returns,
        "summary": f"{signature(kernel)}; {count_text(kernel.operation_count)}.",
        "body": body,
        "result": values[0] if len(values) == 1 else ", ".join(values),
        "needs_scalar": any(_shape(p) == () for p in kernel.inputs),
        "needs_array": any(_shape(p) != () for p in kernel.inputs),
    }


def _value(port: Port, items: list[str]) -> str:
    """The Python expression of one output from its column-major entries."""
    shape = _shape(port)
    if shape == ():
        return items[0]
    if port.size == 0:
        return f"np.zeros({shape})"
    if len(shape) == 1:
        return f"np.array([{', '.join(items)}])"
    rows = [f"[{', '.join(items[c * port.rows + r] for c in range(port.cols))}]"
            for r in range(port.rows)]
    return f"np.array([{', '.join(rows)}])"
