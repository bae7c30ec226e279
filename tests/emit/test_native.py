"""Compiling and calling generated C through trackslip_gen.native."""

from __future__ import annotations

import ctypes

import numpy as np
import pytest

from trackslip_gen import native


def test_build_is_cached_by_source_and_flags(generated, tmp_path):
    source = generated["c"] / "toys.c"
    first = native.build(source, build_dir=tmp_path)
    stamp = first.path.stat().st_mtime_ns
    assert native.build(source, build_dir=tmp_path).path == first.path
    assert first.path.stat().st_mtime_ns == stamp
    assert native.build(source, ["-DEXTRA"], build_dir=tmp_path).path != first.path
    assert first.path.parent == tmp_path and first.path.name.startswith("toys-")


def test_a_changed_header_found_through_an_include_path_is_rebuilt(tmp_path):
    """The cache key covers every header the compile reads, not only the source's own."""
    include, source = tmp_path / "include", tmp_path / "uses.c"
    include.mkdir()
    (include / "value.h").write_text("#define VALUE 1.0\n")
    source.write_text('#include "value.h"\ndouble value(void) { return VALUE; }\n')
    flags = [f"-I{include}"]
    first = native.build(source, flags, precision="double", build_dir=tmp_path)
    (include / "value.h").write_text("#define VALUE 2.0\n")
    second = native.build(source, flags, precision="double", build_dir=tmp_path)
    assert second.path != first.path
    value = ctypes.CDLL(str(second.path)).value
    value.restype = ctypes.c_double
    assert value() == 2.0


def test_compile_error_carries_the_diagnostics(tmp_path):
    source = tmp_path / "broken.c"
    source.write_text("#define casadi_real double\nint f(int unused) { return 0; }\n")
    with pytest.raises(native.CompileError, match="unused parameter"):
        native.build(source, build_dir=tmp_path)


def test_precision_is_detected_or_required(tmp_path):
    source = tmp_path / "plain.c"
    source.write_text("int f(void) { return 0; }\n")
    with pytest.raises(ValueError, match="pass precision"):
        native.build(source, build_dir=tmp_path)
    assert native.build(source, precision="float", build_dir=tmp_path).precision == "float"
    with pytest.raises(ValueError, match="precision must be one of"):
        native.build(source, precision="half", build_dir=tmp_path)


def test_wrapper_reads_the_casadi_metadata(c_double, c_float):
    kernel = c_float.function("toy_all_ops")
    assert (kernel.n_in, kernel.n_out) == (3, 3)
    assert kernel.name_in == ["q", "u", "M"] and kernel.name_out == ["energy", "v", "MM"]
    assert kernel.shape_in == [(3, 1), (1, 1), (2, 2)]
    assert kernel.shape_out == [(1, 1), (9, 1), (2, 2)]
    energy, v, mm = kernel([0.1, 0.2, 0.3], 0.5, np.eye(2))
    assert type(energy) is float and v.dtype == np.float32 and mm.shape == (2, 2)
    assert c_double.function("toy_small")(0.5)[1] == 2.5


def test_wrapper_checks_arguments(c_double):
    kernel = c_double.function("toy_all_ops")
    with pytest.raises(ValueError, match=r"argument 'q' expects shape \(3,\), got shape \(2,\)"):
        kernel([1.0, 2.0], 0.5, np.eye(2))
    with pytest.raises(ValueError, match="expected 3 inputs, got 2"):
        kernel.evaluate([[1.0, 2.0, 3.0], 0.5])
    with pytest.raises(ValueError, match="input 'M' expects 4 values, got 3"):
        kernel.evaluate([[1.0, 2.0, 3.0], 0.5, [1.0, 2.0, 3.0]])
