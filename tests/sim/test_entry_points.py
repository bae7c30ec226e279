"""What crosses between Python and the C driver is declared once: the entry points
(`entry_points`), exported with the declared ctypes signatures, and the SIL setup's fields
(`sil.setup_layout`); a signature or a length changed on one side only, in the table or in
the C, stops the driver compiling."""

from __future__ import annotations

import ctypes
import dataclasses
import re
import subprocess

import pytest

from trackslip_gen import api_spec, layout, native
from trackslip_gen.sim import cdriver, entry_points, records, runtime_c, sil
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


def test_a_setup_length_changed_on_one_side_only_breaks_the_build(monkeypatch):
    """The setup's fields are as long as the API arrays they fill (qr: the reference's)."""
    layout_ = sil.setup_layout()
    longer = records.Layout(layout_.prefix, tuple((name, n + 1 if name == "qr" else n)
                                                  for name, n in layout_.fields))
    monkeypatch.setattr(sil, "setup_layout", lambda f=None: longer)
    done = _compiles(cdriver.driver_source("c"))
    assert done.returncode != 0
    assert "sil_setup_qr_fits_qr" in done.stderr, done.stderr[-2000:]


def test_the_loops_sizes_are_the_generated_layouts():
    """sil.c.j2's sizes come from the kernels' ports: the plant's state is the pose and the
    wheel speeds, a sample the pose, wheel speeds and body velocity the API's step takes."""
    n = sil.sizes()
    # x = (X, Y, psi, omega_L, omega_R), eta = (v, omega)
    assert (n["NX"], n["NQ"], n["NXI"], n["NETA"]) == (5, 3, 2, 2)
    assert n["NEST"] == len(api_spec.EST_STATE) and n["NEST_P"] == n["NEST"] * (n["NEST"] + 1) // 2
    skid = sil.sizes(api_spec.FILTER_BY_NAME["skid"])  # (X, Y, psi, theta_L, theta_R, x_0, b_g)
    assert (skid["NEST"], skid["NEST_P"]) == (7, 28) and {**skid, "NEST": 5, "NEST_P": 15} == n


def test_the_runtime_c_is_pasted_as_it_is():
    """templates/sim/runtime/*.c are C, not templates: the driver holds each one's text."""
    sources = runtime_c.sources()
    assert {"dopri5", "sil_loop"} <= sources.keys()
    driver = cdriver.driver_source("c")
    for name, text in sources.items():
        assert text in driver, name


def test_the_recorded_state_is_checked_against_the_loops_state(monkeypatch):
    """sil.state_layout places the plant's x, the reference's qr and the two estimates where
    loop.STATE has them (the host loops write z by it): a state reordered on one side fails."""
    assert [sil.state_layout().at(name).start for name in ("x", "qr", "a_hat", "theta_hat")] == \
        [sil.STATE.index(name) for name in ("X", "X_r", "a_hat", "theta_hat")]
    swapped = (*sil.STATE[:-2], "theta_hat", "a_hat")
    monkeypatch.setattr(sil, "STATE", swapped)
    sil.state_layout.cache_clear()
    try:
        with pytest.raises(ValueError, match="is not the plant's x, the reference's qr"):
            sil.state_layout()
    finally:
        sil.state_layout.cache_clear()
