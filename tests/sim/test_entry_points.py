"""The C driver's entry points are declared once (`entry_points`): the compiled library
exports each with the declared ctypes signature, and a signature changed on one side only,
in the table or in the driver's definition, stops the driver compiling."""

from __future__ import annotations

import ctypes
import dataclasses
import re
import subprocess

import pytest

from trackslip_gen import layout, native
from trackslip_gen.sim import cdriver, entry_points
from trackslip_gen.sim.entry_points import ENTRY_POINTS, Signature


def _compiles(source: str, backend: str = "c") -> subprocess.CompletedProcess:
    """gcc's syntax check of a driver source (its API headers found beside the kernels)."""
    return subprocess.run([native.compiler(), "-fsyntax-only", "-x", "c",
                           f"-I{layout.C_BACKENDS[backend].directory()}", "-"],
                          input=source, capture_output=True, text=True, check=False)


@pytest.mark.parametrize("backend", sorted(layout.C_BACKENDS))
def test_the_library_exports_every_entry_point_as_declared(backend):
    dll = cdriver.library(backend)
    for name, s in ENTRY_POINTS.items():
        function = getattr(dll, name)
        assert function.restype is entry_points.CTYPES[s.returns], name
        assert list(function.argtypes) == [entry_points.CTYPES[k] for k, _ in s.parameters], name


def test_every_declared_type_has_a_ctypes_type():
    kinds = {s.returns for s in ENTRY_POINTS.values()} | {
        k for s in ENTRY_POINTS.values() for k, _ in s.parameters}
    assert kinds <= entry_points.CTYPES.keys()


def test_the_driver_compiles_as_rendered():
    done = _compiles(cdriver.driver_source("c"))
    assert done.returncode == 0, done.stderr[-2000:]


def test_a_parameter_added_to_the_table_only_breaks_the_build(monkeypatch):
    batch = ENTRY_POINTS["trackslip_sim_batch"]
    changed = dataclasses.replace(batch, parameters=(*batch.parameters, ("long", "extra")))
    monkeypatch.setitem(ENTRY_POINTS, "trackslip_sim_batch", changed)
    done = _compiles(cdriver.driver_source("c"))
    assert done.returncode != 0
    assert re.search(r"conflicting types for .trackslip_sim_batch", done.stderr), done.stderr[-2000:]


def test_a_type_changed_in_the_driver_only_breaks_the_build():
    source = cdriver.driver_source("c")
    definition = re.compile(r"^long trackslip_sil_run\(const double\* setup, const double\* segments, "
                            r"long n_segments,$", re.MULTILINE)
    assert len(definition.findall(source)) == 1  # the definition (the declaration is one line)
    changed = definition.sub("long trackslip_sil_run(const double* setup, const double* segments, "
                             "int n_segments,", source)
    done = _compiles(changed)
    assert done.returncode != 0
    assert re.search(r"conflicting types for .trackslip_sil_run", done.stderr), done.stderr[-2000:]


def test_declarations_render_callbacks_before_the_functions_that_take_them():
    lines = entry_points.declarations({"f": Signature("void", (("sil_engine", "advance"),))})
    assert lines[-1] == "void f(sil_engine advance);"
    assert lines.index("typedef int (*sil_engine)(const double* tau, double* measured);") < len(lines) - 1
    assert ctypes.sizeof(entry_points.CTYPES["sil_engine"]) == ctypes.sizeof(ctypes.c_void_p)
