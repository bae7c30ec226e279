"""C backend: CasADi's calling convention, SSA locals, double or true single precision.

In single precision, `CConfig(sincos=True)` evaluates the sine and cosine of one argument
together with one routine (`trackslip_sincosf` of templates/c/trackslip_sincosf.h, written
beside the kernels with its constants from the tables below): one
reduction by π/2 (inlined Cody–Waite for |x| ≤ `SINCOS_RANGE`, out-of-line Payne–Hanek
beyond), the Cephes single-precision minimax polynomials on [−π/4, π/4] and a quadrant
fix-up: within 3 float ulp of the exact values for every finite x (2.47 ulp the largest
error measured, tests/emit/test_emit_sincos.py), NaN for NaN and ±Inf, no libm call.  A
sine or cosine without its partner calls libm.
"""

from __future__ import annotations

import math
import unicodedata
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from trackslip_gen.emit.ir import Kernel
from trackslip_gen.emit.render import count_text, doc_lines, operands, provenance, signature
from trackslip_gen.templating import render, written_out

PRECISIONS = ("double", "float")

# `trackslip_sincosf`: |x| <= SINCOS_RANGE is reduced as x − k·(P1 + P2 + P3), k the integer
# nearest to x·2/π.  P1 and P2 carry 12 significant bits and |k| <= 2608 < 2**12, so k·P1
# and k·P2 are exact; P1 + P2 + P3 differs from π/2 by 5.7e-18.  Larger |x| = m·2**E (m a
# 24-bit integer) are reduced with the 224 bits of floor(2/π·2**208), 32 bits a word, in
# SINCOS_TWO_OVER_PI: the 96 bits used start at bit E + 14, i.e. the biased exponent of x
# minus SINCOS_BIAS.
SINCOS_RANGE = 4096.0
SINCOS_PI_2 = (1.57080078125, -4.45358455181121826e-06, -8.70551575271605303e-10)
SINCOS_TWO_OVER_PI = (0x0000A2F9, 0x836E4E44, 0x1529FC27, 0x57D1F534, 0xDDC0DB62, 0x95993C43,
                      0x9041FE51)
SINCOS_BIAS = 136
# π/2·2**-63 as a sum of two floats (the large-argument fraction is scaled by 2**63).
SINCOS_SCALE = (1.7030608374352613e-19, -4.7391982142838694e-27)
# Cephes sinf.c / cosf.c (S. L. Moshier) minimax coefficients on [−π/4, π/4]:
# sin r = r + r·z·(S0 + z·(S1 + z·S2)), cos r = 1 − z/2 + z²·(C0 + z·(C1 + z·C2)), z = r².
SINCOS_SIN = (-1.6666654611e-1, 8.3321608736e-3, -1.9515295891e-4)
SINCOS_COS = (4.166664568298827e-2, -1.388731625493765e-3, 2.443315711809948e-5)
# The routine (plain C, templates/c/) and its constants (rendered), beside the kernels.
SINCOS_HEADER = "trackslip_sincosf.h"
SINCOS_CONSTANTS = "trackslip_sincosf_constants.h"
SINCOS_INCLUDES = (f'#include "{SINCOS_CONSTANTS}"',)

# One C expression per IR operation; {f} is the math-function suffix, {z}/{one} literals.
# MISRA C:2012 (make misra): every operand of a mixed-precedence expression parenthesised
# (12.1), a comparison or logical result turned into casadi_real by a ?: (10.3) and a real
# operand tested against zero (14.4), with the values of C's implicit conversions.
_EXPRESSIONS = {
    "add": "{0} + {1}",
    "sub": "{0} - {1}",
    "mul": "{0} * {1}",
    "div": "{0} / {1}",
    "neg": "-{0}",
    "pow": "pow{f}({0}, {1})",
    "sqrt": "sqrt{f}({0})",
    "exp": "exp{f}({0})",
    "log": "log{f}({0})",
    "sin": "sin{f}({0})",
    "cos": "cos{f}({0})",
    "tan": "tan{f}({0})",
    "atan": "atan{f}({0})",
    "atan2": "atan2{f}({0}, {1})",
    "fabs": "fabs{f}({0})",
    "floor": "floor{f}({0})",
    "sign": "({0} > {z}) ? {one} : (({0} < {z}) ? -{one} : {0})",
    "fmin": "(({0} > {1}) || ({0} != {0})) ? {1} : {0}",
    "fmax": "(({0} < {1}) || ({0} != {0})) ? {1} : {0}",
    "lt": "({0} < {1}) ? {one} : {z}",
    "le": "({0} <= {1}) ? {one} : {z}",
    "eq": "({0} == {1}) ? {one} : {z}",
    "ne": "({0} != {1}) ? {one} : {z}",
    "not": "({0} == {z}) ? {one} : {z}",
    "and": "(({0} != {z}) && ({1} != {z})) ? {one} : {z}",
    "or": "(({0} != {z}) || ({1} != {z})) ? {one} : {z}",
    "select": "({0} != {z}) ? {1} : {2}",
}


@dataclass(frozen=True)
class _Dialect:
    precision: str

    @property
    def function_suffix(self) -> str:
        return "f" if self.precision == "float" else ""

    def literal(self, value: float) -> str:
        """A C literal of the working precision that round-trips exactly."""
        single = self.precision == "float"
        if single:
            with np.errstate(over="ignore"):
                value = float(np.float32(value))
        if math.isnan(value):
            return "NAN"
        if math.isinf(value):
            return "INFINITY" if value > 0 else "(-INFINITY)"
        text = str(np.float32(value)) + "F" if single else repr(value)
        return f"({text})" if text.startswith("-") else text


def literal(value: float, precision: str) -> str:
    """A C literal of `value` in `precision` ("double" or "float") that round-trips exactly."""
    if precision not in PRECISIONS:
        raise ValueError(f"precision must be one of {PRECISIONS}, got {precision!r}")
    return _Dialect(precision).literal(value)


@dataclass(frozen=True)
class CConfig:
    """The C backend: ``basename.c`` and ``basename.h`` from `TEMPLATES`.

    ``precision`` is ``casadi_real``, "double" or "float".  With ``null_inputs`` a NULL
    ``arg[i]`` reads as zeros (CasADi's semantics, one pointer test per input); without it
    every used input pointer must be valid.  ``sincos`` (float only) pairs the sine and
    cosine of one argument (module docstring).
    """

    precision: str = "double"
    null_inputs: bool = True
    sincos: bool = False

    TEMPLATES: ClassVar[Mapping[str, str]] = {".c": "c/kernels.c.j2", ".h": "c/kernels.h.j2"}

    def __post_init__(self) -> None:
        if self.precision not in PRECISIONS:
            raise ValueError(f"precision must be one of {PRECISIONS}, got {self.precision!r}")
        if self.sincos and self.precision != "float":
            raise ValueError(f"sincos needs precision 'float', got {self.precision!r}")

    def render(self, kernels: Sequence[Kernel], basename: str, source: str,
               docs: Mapping[str, str]) -> dict[str, str]:
        """The files of optimised kernels: {filename: text}; each function's doc (`docs` by
        kernel name) in ASCII (`ascii_text`) in the comment above it."""
        if not basename.isidentifier():
            raise ValueError(f"basename must be a C identifier, got {basename!r}")
        dialect = _Dialect(self.precision)
        sparsities: dict[tuple[int, int], str] = {}
        lines = doc_lines(kernels, {name: ascii_text(text) for name, text in docs.items()},
                          ["*/", "/*"])  # the end of the comment; -Wcomment
        functions = [{**_function(k, self, dialect, basename, sparsities), "doc": doc}
                     for k, doc in zip(kernels, lines, strict=True)]
        shared = _place_sparsities(functions, sparsities)
        zeros = max((f["zeros"] for f in functions), default=0)
        what = "C kernels, precision " + ("float (IEEE 754 single)" if self.precision == "float"
                                          else "double (IEEE 754 binary64)")
        context = {
            "header": provenance(kernels, source, what),
            "basename": basename,
            "real": self.precision,
            "zero": dialect.literal(0.0),
            "functions": functions,
            "sparsities": shared,
            "zeros": zeros,
            "sincos": SINCOS_HEADER if any(f["sincos"] for f in functions) else None,
        }
        files = {basename + suffix: render(template, **context)
                 for suffix, template in self.TEMPLATES.items()}
        if context["sincos"]:
            generator = context["header"][1]  # provenance's "Generator: ..." line
            header = ["Sine and cosine for the float kernels (trackslip_gen.emit.c)", generator,
                      "DO NOT EDIT: written by trackslip_gen.emit."]
            files[SINCOS_HEADER] = written_out(f"c/{SINCOS_HEADER}", header, SINCOS_INCLUDES)
            files[SINCOS_CONSTANTS] = render(f"c/{SINCOS_CONSTANTS}.j2", header=header,
                                             constants=_sincos_constants(dialect))
        return files


# What `ascii_text` writes for the symbols that are not Greek letters, marks, sub- or
# superscripts.
_ASCII = {"–": "-", "−": "-", "·": "*", "…": "...", "≠": "!=", "≤": "<=", "≥": ">=", "±": "+-",
          "§": "section "}
_MARKS = {"\u0302": "_hat", "\u0303": "_tilde", "\u0304": "_bar", "\u0307": "_dot"}


def ascii_text(text: str) -> str:
    """``text`` in ASCII, for a C comment: `_ASCII`, Greek letters by name, parted by a space
    from a letter or digit before and a letter after (θ̂ν → theta_hat nu, γ2 → gamma2), marks
    as suffixes (â → a_hat, ξ̇ → xi_dot), subscripts as digits (e₁ → e1), superscripts after
    ^ (M̄⁻¹ → M_bar^-1, ᵀ → ^T); any other non-ASCII character is an error."""
    for symbol, plain in _ASCII.items():
        text = text.replace(symbol, plain)
    out = ""
    word = False  # out ends with a Greek name (and its marks)
    raised = False  # out ends with a superscript
    for ch in unicodedata.normalize("NFD", text):
        name = unicodedata.name(ch, "")
        if ch.isascii():
            out += (" " if word and ch.isalpha() else "") + ch
        elif ch in _MARKS:
            out += _MARKS[ch]
            continue
        elif name.startswith(("GREEK SMALL LETTER ", "GREEK CAPITAL LETTER ")):
            letter = name.split()[-1].lower()
            out += (" " if out[-1:].isalnum() else "") + (
                letter if "SMALL" in name else letter.capitalize())
        elif name.startswith("SUBSCRIPT "):
            out += unicodedata.normalize("NFKC", ch)
        elif name.startswith(("SUPERSCRIPT ", "MODIFIER LETTER CAPITAL ")):
            plain = unicodedata.normalize("NFKC", ch)
            out += ("" if raised else "^") + _ASCII.get(plain, plain)
        else:
            raise ValueError(f"no ASCII for {ch!r} ({name or 'unnamed'}) in {text!r}")
        word = name.startswith("GREEK")
        raised = name.startswith(("SUPERSCRIPT ", "MODIFIER LETTER CAPITAL "))
    return out


def _sincos_constants(dialect: _Dialect) -> list[tuple[str, str]]:
    """(name, C value) of each constant of `SINCOS_HEADER`: TRACKSLIP_SINCOS_<name>."""
    value = dialect.literal  # a negative literal comes parenthesised
    return [
        ("RANGE", value(SINCOS_RANGE)),
        ("TWO_OVER_PI", value(2.0 / math.pi)),
        ("ROUND", value(1.5 * 2.0**23)),  # x + 1.5·2²³ − 1.5·2²³ rounds x to an integer
        *((f"PI_2_{n}", value(c)) for n, c in enumerate(SINCOS_PI_2)),
        *((f"S{n}", value(c)) for n, c in enumerate(SINCOS_SIN)),
        *((f"C{n}", value(c)) for n, c in enumerate(SINCOS_COS)),
        ("ONE", value(1.0)),
        ("HALF", value(0.5)),
        ("ZERO", value(0.0)),
        ("MAX", value(float(np.finfo(np.float32).max))),
        ("TABLE_WORDS", str(len(SINCOS_TWO_OVER_PI))),
        ("TABLE", "{" + ", ".join(f"0x{w:08X}u" for w in SINCOS_TWO_OVER_PI) + "}"),
        ("BIAS", f"{SINCOS_BIAS}u"),
        *((f"SCALE{n}", value(c)) for n, c in enumerate(SINCOS_SCALE)),
    ]


def _sincos_pairs(kernel: Kernel) -> dict[int, int]:
    """Node -> pair number for each sin and cos node whose argument has both."""
    trig: dict[int, dict[str, int]] = {}
    for k, node in enumerate(kernel.nodes):
        if node.op in ("sin", "cos"):
            trig.setdefault(node.args[0], {})[node.op] = k
    pairs = [ops for ops in trig.values() if len(ops) == 2]
    return {k: n for n, ops in enumerate(pairs) for k in ops.values()}


def _place_sparsities(functions: list[dict], sparsities: dict[tuple[int, int], str]
                      ) -> list[tuple[str, tuple[int, int]]]:
    """The patterns several sparsity functions return, at file scope; each function's
    ``local_sparsities`` (by side) those it alone returns, at its block scope (MISRA C:2012
    rule 8.9: an object one function uses is defined in it)."""
    users: dict[str, set[tuple[int, str]]] = {}
    for n, f in enumerate(functions):
        for side in ("in", "out"):
            for _, name in f[f"{side}puts"]:
                users.setdefault(name, set()).add((n, side))
    shared = []
    for f in functions:
        f["local_sparsities"] = {"in": [], "out": []}
    for shape, name in sparsities.items():
        if len(users[name]) == 1:
            ((n, side),) = users[name]
            functions[n]["local_sparsities"][side].append((name, shape))
        else:
            shared.append((name, shape))
    return shared


def _function(kernel: Kernel, config: CConfig, dialect: _Dialect, basename: str,
              sparsities: dict[tuple[int, int], str]) -> dict:
    for what, name in [("function", kernel.name), *(
            (f"{kernel.name} input/output", p.name) for p in kernel.inputs + kernel.outputs)]:
        if not name.isidentifier():
            raise ValueError(f"{what} name must be a C identifier, got {name!r}")

    def sparsity(rows: int, cols: int) -> str:
        return sparsities.setdefault((rows, cols), f"{basename}_s{len(sparsities)}")

    names = operands(kernel, dialect.literal, lambda i, j: f"x{i}_{j}", "t{}")
    used = sorted({node.slot[0] for node in kernel.nodes if node.op == "input"})

    def pointer(i: int) -> str:
        return f"(arg[{i}] != NULL) ? arg[{i}] : {basename}_zeros" if config.null_inputs else f"arg[{i}]"

    # Double loads every input first; float loads each just before its first use, which
    # keeps fewer values live (fewer spills on a 32-register FPU), with the same results.
    lazy = dialect.precision == "float"
    body = [] if lazy else [f"const casadi_real* a{i} = {pointer(i)};" for i in used]
    declared: set[int] = set() if lazy else set(used)
    loaded: set[int] = set()

    def load(k: int) -> None:
        node = kernel.nodes[k]
        if node.op != "input" or k in loaded:
            return
        i, j = node.slot
        if i not in declared:
            declared.add(i)
            body.append(f"const casadi_real* a{i} = {pointer(i)};")
        loaded.add(k)
        body.append(f"const casadi_real {names[k]} = a{i}[{j}];")

    fmt = {"f": dialect.function_suffix, "z": dialect.literal(0.0), "one": dialect.literal(1.0)}
    pairs = _sincos_pairs(kernel) if config.sincos else {}
    evaluated: set[int] = set()
    for k, node in enumerate(kernel.nodes):
        if node.op == "input":
            if not lazy:
                load(k)
            continue
        for a in node.args:
            load(a)
        if k in pairs:
            n = pairs[k]
            if n not in evaluated:
                evaluated.add(n)
                body.append(f"const trackslip_sincos sc{n} = trackslip_sincosf({names[node.args[0]]});")
            body.append(f"const casadi_real {names[k]} = sc{n}.{node.op[0]};")
        elif node.op != "const":
            expression = _EXPRESSIONS[node.op].format(*(names[a] for a in node.args), **fmt)
            body.append(f"const casadi_real {names[k]} = {expression};")
    for out in kernel.results:
        for r in out:
            load(r)
    return {
        "name": kernel.name,
        "signature": signature(kernel),
        "operations": count_text(kernel.operation_count),
        "uses_arg": bool(used),
        "body": body,
        "results": [(i, [names[r] for r in out]) for i, out in enumerate(kernel.results) if out],
        "zeros": max((kernel.inputs[i].size for i in used), default=0) if config.null_inputs else 0,
        "inputs": [(p.name, sparsity(p.rows, p.cols)) for p in kernel.inputs],
        "outputs": [(p.name, sparsity(p.rows, p.cols)) for p in kernel.outputs],
        "work": [(f"{kernel.name}_SZ_{what}", n) for what, n in
                 (("ARG", len(kernel.inputs)), ("RES", len(kernel.outputs)), ("IW", 0), ("W", 0))],
        "sincos": bool(pairs),
    }
