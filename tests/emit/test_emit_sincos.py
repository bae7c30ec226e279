"""The float32 sincos of the C emitter: its constants, its accuracy, and the kernels using it."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import mpmath
import numpy as np
import pytest
from emit_toys import ALL_OPS_ARGS, BASENAME, SOURCE, flat, functions
from hypothesis import given, settings

from trackslip_gen import emit, layout, native
from trackslip_gen.emit import c

SWEEP = Path(__file__).with_name("sincos_sweep.c")
SWEEP_N = 400_000  # arguments of each of the three kinds
ULP = 3.0  # the largest error seen over 3e7 arguments is 2.47 ulp


@pytest.fixture(scope="module")
def paired(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("sincos")
    files = emit.CConfig("float", sincos=True).render(emit.kernels(functions()), BASENAME, SOURCE,
                                                      {})
    for name, text in files.items():
        (folder / name).write_text(text)
    return folder / "toys.c"


def _bits(value: float) -> int:
    """Significant bits of a float (from its first to its last set bit)."""
    mantissa = mpmath.mpf(value).man
    return int(mantissa).bit_length() - (int(mantissa) & -int(mantissa)).bit_length() + 1


def test_constants():
    mpmath.mp.prec = 300
    for part in c.SINCOS_PI_2 + c.SINCOS_SCALE:
        assert float(np.float32(part)) == part
    assert [_bits(p) for p in c.SINCOS_PI_2[:2]] == [12, 12]
    assert abs(sum(mpmath.mpf(p) for p in c.SINCOS_PI_2) - mpmath.pi / 2) < 1e-17
    assert round(c.SINCOS_RANGE * 2 / np.pi) < 2**12  # k·P1 and k·P2 exact
    words = int(mpmath.floor(2 / mpmath.pi * mpmath.mpf(2) ** 208))
    assert c.SINCOS_TWO_OVER_PI == tuple((words >> (224 - 32 * (n + 1))) & 0xFFFFFFFF
                                         for n in range(7))
    scale = mpmath.pi / 2 * mpmath.mpf(2) ** -63
    assert abs(sum(mpmath.mpf(p) for p in c.SINCOS_SCALE) - scale) < 1e-14 * scale
    assert c.SINCOS_BIAS == 150 - 14  # x = m·2**(exponent − 150), window at E + 14


def test_only_float_pairs_sin_and_cos(paired):
    text = paired.read_text()
    bodies = "\n".join(re.findall(r"casadi_real\*\* res, .*?\n  return 0;", text, re.DOTALL))
    assert "trackslip_sincosf(" in bodies and not re.search(r"\b(sinf|cosf)\(", bodies)
    assert "tanf(" in bodies  # a lone tan still calls libm
    routine = (paired.parent / c.SINCOS_HEADER).read_text()
    assert not re.search(r"\b(sinf|cosf)\(", text + routine)  # the routine needs no libm
    assert re.findall(r"#include.*", text) == ["#include <math.h>", "#include <stddef.h>",
                                                  '#include "toys.h"', f'#include "{c.SINCOS_HEADER}"']
    with pytest.raises(ValueError, match="sincos needs precision 'float'"):
        emit.CConfig("double", sincos=True)


def test_the_routine_is_the_plain_header_and_its_constants_the_tables(paired):
    """trackslip_sincosf.h is templates/c/'s file under a comment (no template), and its
    constants header carries each SINCOS_* value as the float literal the kernels use."""
    written = (paired.parent / c.SINCOS_HEADER).read_text()
    assert written.endswith((layout.TEMPLATES / "c" / c.SINCOS_HEADER).read_text())
    constants = dict(re.findall(r"#define TRACKSLIP_SINCOS_(\w+) (.+)",
                                (paired.parent / c.SINCOS_CONSTANTS).read_text()))
    assert constants["S0"] == c.literal(c.SINCOS_SIN[0], "float") == "(-0.16666655F)"
    assert constants["PI_2_2"] == c.literal(c.SINCOS_PI_2[2], "float")
    assert constants["BIAS"] == f"{c.SINCOS_BIAS}u" and constants["TABLE_WORDS"] == "7"
    used = set(re.findall(r"TRACKSLIP_SINCOS_(\w+)", written)) - {"INLINE", "COLD"}
    assert used == set(constants)  # each constant used, none missing


@pytest.mark.parametrize("basename", [layout.MODEL_BASENAME, layout.ESTIMATOR_BASENAME])
def test_generated_float_kernels_use_it(basename):
    text = (layout.C_FLOAT.directory() / f"{basename}.c").read_text()
    # One sincos call per angle that has both a sine and a cosine (ψ, e3, the estimator's
    # midpoint heading), the routine in the header beside it; no libm sine or cosine anywhere.
    from trackslip_gen.functions import ESTIMATOR_NAMES, model_functions

    functions = [f for name, f in model_functions().items()
                 if (name in ESTIMATOR_NAMES) == (basename == layout.ESTIMATOR_BASENAME)]
    pairs = sum(len(c._sincos_pairs(k)) // 2 for k in emit.kernels(functions))
    assert pairs >= 1
    assert text.count("trackslip_sincosf(") == pairs
    assert not re.search(r"\b(sinf|cosf)\(", text)


def test_compiles_with_werror_and_agrees_with_double(paired, c_double, tmp_path):
    single = native.build(paired, build_dir=tmp_path).function("toy_all_ops")
    double = c_double.function("toy_all_ops")

    @settings(max_examples=200, deadline=None)
    @given(ALL_OPS_ARGS)
    def agree(args):
        for f32, f64 in zip(single(*args), double(*args), strict=True):
            f32, f64 = flat(f32), flat(f64)
            assert np.all(np.abs(f32 - f64) <= 1e-4 * np.maximum(np.abs(f64), 1.0))

    agree()


def test_within_3_ulp_everywhere_and_nan_for_nan_and_inf(paired, tmp_path):
    program = tmp_path / "sweep"
    subprocess.run(["gcc", "-std=c99", "-O2", f'-DKERNELS="{paired}"', "-DSINCOS=trackslip_sincosf",
                    "-DSINCOS_TYPE=trackslip_sincos", str(SWEEP), "-lm", "-o", str(program)], check=True)
    out = subprocess.run([str(program), str(SWEEP_N), "3"], capture_output=True, text=True,
                         check=True).stdout
    result = dict(item.split("=") for item in out.split())
    assert float(result["sin_ulp"]) <= ULP and float(result["cos_ulp"]) <= ULP, result
    assert result["nonfinite_ok"] == "1" and int(result["n"]) > 2.9 * SWEEP_N
