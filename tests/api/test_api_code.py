"""The rendered API source: strict C, no state, no heap, checked against its kernels; the fuzzer."""

from __future__ import annotations

import os
import re
import subprocess
from pathlib import Path

import casadi as ca
import pytest
from api_host import CODES, CONTROLLER_CODES

from trackslip_gen import api, api_spec, emit, layout, native
from trackslip_gen.functions import model_functions

STRICT = (*native.WARNINGS["float"], "-Wvla", "-Wshadow", "-Wcast-qual", "-Wstrict-prototypes",
          "-Wmissing-prototypes", "-Wredundant-decls", "-Wundef")
FUZZ_ITERATIONS = 400_000  # per precision: over 10^5 inputs (init and step) per law
FUZZER = Path(__file__).with_name("fuzz_api.c")


@pytest.fixture(scope="module", params=list(layout.C_TARGETS.values()), ids=lambda t: t.folder)
def folder(request: pytest.FixtureRequest) -> Path:
    return request.param.directory()


def test_compiles_under_strict_warnings_both_precisions(folder, tmp_path):
    for flags in (STRICT, ("-std=c89", "-Wall", "-Wextra", "-Werror", "-Wno-long-long")):
        command = ["gcc", *flags, "-Os", f"-I{folder}", "-c", str(folder / "trackslip_controller.c"),
                   "-o", str(tmp_path / "api.o")]
        done = subprocess.run(command, capture_output=True, text=True, check=False)
        assert done.returncode == 0, done.stderr


def test_includes_only_stdint_and_the_kernels(folder):
    header = (folder / "trackslip_controller.h").read_text()
    config = (folder / api.CONFIG).read_text()
    source = (folder / "trackslip_controller.c").read_text()
    wiring = (folder / api.WIRING).read_text()
    assert re.findall(r"#include.*", header) == ["#include <stdint.h>", f'#include "{api.CONFIG}"']
    assert re.findall(r"#include.*", config) == []
    assert re.findall(r"#include.*", source) == ["#include <stdbool.h>", "#include <stddef.h>",
                                                 '#include "trackslip_controller.h"',
                                                 f'#include "{api.WIRING}"']
    assert re.findall(r"#include.*", wiring) == ["#include <stdbool.h>",
                                                 '#include "trackslip_controller.h"',
                                                 '#include "trackslip_model.h"']
    assert not re.search(r"\b(malloc|calloc|realloc|free|alloca|printf)\b", source + wiring)


def _symbols(folder: Path, obj: Path, *flags: str) -> str:
    subprocess.run(["gcc", "-Os", "-std=c99", *flags, f"-I{folder}", "-c",
                    str(folder / "trackslip_controller.c"), "-o", str(obj)], check=True)
    return subprocess.run(["nm", str(obj)], capture_output=True, text=True, check=True).stdout


def _undefined(symbols: str) -> set[str]:
    return {line.split()[-1] for line in symbols.splitlines() if line.split()[0] == "U"}


def test_no_writable_static_data(folder, tmp_path):
    symbols = _symbols(folder, tmp_path / "api.o")
    kinds = {line.split()[-2] for line in symbols.splitlines() if len(line.split()) == 3}
    assert not kinds & set("BbDdCcSsGg"), symbols  # only code (T/t) and read-only data (R/r)
    assert _undefined(symbols) == {*(law.kernel for law in api.LAWS), "trackslip_reference_ode"}


@pytest.mark.parametrize("law", api.LAWS, ids=lambda law: law.name)
def test_law_only_builds_call_one_kernel(folder, tmp_path, law):
    symbols = _symbols(folder, tmp_path / "api.o", f"-DTRACKSLIP_LAW_ONLY={law.macro}")
    assert _undefined(symbols) == {law.kernel, "trackslip_reference_ode"}
    done = subprocess.run(["gcc", "-std=c99", "-DTRACKSLIP_LAW_ONLY=7", f"-I{folder}", "-c",
                           str(folder / "trackslip_controller.c"), "-o", str(tmp_path / "x.o")],
                          capture_output=True, text=True, check=False)
    assert done.returncode != 0 and "TRACKSLIP_LAW_ONLY must be one of" in done.stderr


def test_law_only_build_rejects_the_other_law(tmp_path):
    folder = layout.C_DOUBLE.directory()
    program = tmp_path / "only"
    (tmp_path / "only.c").write_text(
        '#include "trackslip_controller.h"\n'
        "int main(void) {\n"
        "  trackslip_ctl ctl;\n"
        "  const trackslip_params p = {0.65, 0.35, 0.8, 0.0608};\n"
        "  const trackslip_gains g = {6, 8, 6, 10, 10, 0.1};\n"
        "  const trackslip_limits l = {1, 10, 0};\n"
        "  int derived = trackslip_ctl_init(&ctl, TRACKSLIP_LAW_DERIVED, &p, &g, &l, 1);\n"
        "  int corrected = trackslip_ctl_init(&ctl, TRACKSLIP_LAW_CORRECTED, &p, &g, &l, 1);\n"
        "  return derived == TRACKSLIP_E_LAW && corrected == TRACKSLIP_OK ? 0 : 1;\n"
        "}\n")
    subprocess.run(["gcc", "-std=c99", "-DTRACKSLIP_LAW_ONLY=TRACKSLIP_LAW_CORRECTED", f"-I{folder}",
                    str(tmp_path / "only.c"), str(folder / "trackslip_controller.c"),
                    str(folder / "trackslip_model.c"), "-lm", "-o", str(program)], check=True)
    assert subprocess.run([str(program)], check=False).returncode == 0


def test_error_codes_are_documented_once_each():
    values = [e.value for e in api.ERRORS]
    assert values == list(range(0, -len(values), -1))
    assert {e.name.removeprefix("TRACKSLIP_") for e in api.ERRORS} == set(CODES)
    header = (layout.C_FLOAT.directory() / api.CONFIG).read_text()
    for e in api.ERRORS:
        assert f"#define {e.name} ({e.value}) /* {e.meaning} */" in header


def test_work_arrays_come_from_the_kernels_sizes(folder):
    source = (folder / api.WIRING).read_text()
    for kernel in (*(law.kernel for law in api.LAWS), "trackslip_reference_ode"):
        for what in ("SZ_ARG", "SZ_RES", "SZ_IW", "SZ_W"):
            assert f"TRACKSLIP_WORK({kernel}_{what})" in source


def test_render_rejects_a_kernel_with_other_inputs():
    functions = dict(model_functions())
    x = ca.SX.sym("x", 3)
    functions["trackslip_reference_ode"] = ca.Function("trackslip_reference_ode", [x], [x],
                                                       ["qr"], ["qr_dot"])
    with pytest.raises(ValueError, match=r"trackslip_reference_ode inputs are \(\('qr', 3\),\)"):
        api.render_api(functions, "float", "trackslip_model")
    del functions["trackslip_reference_ode"]
    with pytest.raises(ValueError, match="needs the kernel trackslip_reference_ode"):
        api.render_api(functions, "float", "trackslip_model")


def _kernel(*outputs: ca.SX, x: ca.SX, y: ca.SX) -> emit.Kernel:
    (kernel,) = emit.kernels([ca.Function("k", [x, y], list(outputs), ["x", "y"],
                                          [f"o{i}" for i in range(len(outputs))])])
    return kernel


def test_unguarded_inputs_follow_ieee_propagation():
    x, y = ca.SX.sym("x"), ca.SX.sym("y", 2)
    guarded = _kernel(ca.sin(x) * y[0] - y[1] / 3, x=x, y=y)
    assert api.unguarded_inputs(guarded, ["x", "y"], ["o0"]) == []
    for expression, unguarded in [(1 / x + y[0] * y[1], ["x"]), (ca.atan(x) + y[0] + y[1], ["x"]),
                                  (x + y[0], ["y"]), (x * 0 + y[0] + y[1], ["x"])]:  # CasADi drops x*0
        kernel = _kernel(expression, x=x, y=y)
        assert api.unguarded_inputs(kernel, ["x", "y"], ["o0"]) == unguarded, expression
    two = _kernel(x + y[0], y[1] * 2, x=x, y=y)
    assert api.unguarded_inputs(two, ["x", "y"], ["o0"]) == ["y"]
    assert api.unguarded_inputs(two, ["x", "y"], ["o0", "o1"]) == []


def test_the_model_needs_no_input_prechecks():
    for target in layout.C_TARGETS.values():
        source = (target.directory() / api.WIRING).read_text()
        for law in api.LAWS:
            step = source.split(f"static int trackslip_law_{law.name}(", 1)[1].split("\n}\n", 1)[0]
            assert "trackslip_all_finite" not in step and "checks it on the kernel" in step


def test_kernel_calls_are_the_steps_own_lines():
    """The test rigs' kernel calls (KERNEL_CALLS) and the step hand each kernel the same
    arguments and results, line for line."""
    calls = api.render_kernel_calls(model_functions())
    source = (layout.C_FLOAT.directory() / api.WIRING).read_text()
    for law in api.LAWS:
        step = source.split(f"static int trackslip_law_{law.name}(", 1)[1].split("\n}\n", 1)[0]
        rig = calls.split(f"trackslip_kernel_args_{law.name}(", 1)[1].split("\n}\n", 1)[0]
        lines = [line.strip() for line in rig.splitlines() if line.strip().startswith(("arg[", "res["))]
        kernel = model_functions()[law.kernel]
        assert len(lines) == kernel.n_in() + kernel.n_out()
        assert "\n".join(lines) in "\n".join(line.strip() for line in step.splitlines())


def _sanitizer_runtimes() -> list[str]:
    return [subprocess.run(["gcc", f"-print-file-name={name}"], capture_output=True, text=True,
                           check=False).stdout.strip() for name in ("libasan.so", "libubsan.so")]


@pytest.mark.slow
@pytest.mark.skipif(not all(os.path.isabs(p) for p in _sanitizer_runtimes()),
                    reason="gcc has no sanitizer runtimes")
def test_fuzzed_api_under_address_and_undefined_sanitizers(folder, tmp_path):
    program = tmp_path / "fuzz"
    subprocess.run(["gcc", "-std=c99", "-O1", "-g", "-fsanitize=address,undefined",
                    "-fno-sanitize-recover=all", f"-I{folder}", str(FUZZER),
                    str(folder / "trackslip_controller.c"), str(folder / "trackslip_model.c"),
                    "-lm", "-o", str(program)], check=True)
    done = subprocess.run([str(program), str(FUZZ_ITERATIONS), "1"], capture_output=True,
                          text=True, check=False, env={**os.environ, "ASAN_OPTIONS": "detect_leaks=0"})
    assert done.returncode == 0 and done.stderr == "", done.stderr[-3000:]
    fields = dict(item.split("=") for item in done.stdout.split()[1:])
    assert int(fields.pop("iterations")) == FUZZ_ITERATIONS and fields.pop("mismatches") == "0"
    steps = [int(fields.pop(f"law{law.value}")) for law in api.LAWS]
    assert all(n > 50_000 for n in steps), steps  # valid steps of each law, checked value by value
    counts = {int(code): int(n) for code, n in fields.items()}
    assert set(counts) == CONTROLLER_CODES and all(n > 100 for n in counts.values()), counts
    assert sum(n for code, n in counts.items() if code < 0) > 0.3 * FUZZ_ITERATIONS


DOCS = Path(__file__).resolve().parents[2] / "docs"


def test_the_docs_document_every_error_code():
    page = (DOCS / "reference" / "error-codes.md").read_text()
    for e in api.ERRORS:
        assert f"| `{e.name}` | {e.value} |" in page, e.name


def _docs_example(marker: str) -> str:
    """The first C block of docs/mcu.md after ``marker``."""
    page = (DOCS / "mcu.md").read_text()
    return page.split(marker, 1)[1].split("```c\n", 1)[1].split("```", 1)[0]


def _compiles(example: str, header: str, stubs: str, tmp_path: Path) -> None:
    """``example`` with ``stubs`` declared after its #include of ``header`` compiles against
    generated/c_f32 without a warning."""
    include = f'#include "{header}"\n'
    source = tmp_path / "example.c"
    source.write_text(example.replace(include, include + stubs, 1))
    done = subprocess.run(["gcc", "-std=c99", "-Wall", "-Wextra", "-Werror",
                           f"-I{layout.C_FLOAT.directory()}", "-c", str(source), "-o",
                           str(tmp_path / "example.o")], capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr


def test_the_docs_control_loop_example_compiles(tmp_path):
    """The documented control loop (docs/mcu.md) uses the API as generated (the corrected law)."""
    example = _docs_example("**A control loop.**")
    assert "TRACKSLIP_LAW_CORRECTED" in example
    _compiles(example, "trackslip_controller.h",
              "void motors_set_torque(float l, float r);\nvoid log_error(const char* text);\n"
              "int controller_setup(void);\n"
              "void control_tick(const float q[3], const float xi[2], const float eta[2]);\n",
              tmp_path)


def test_the_docs_estimator_example_compiles(tmp_path):
    """The documented estimator loop (docs/mcu.md) uses the estimator API as generated."""
    _compiles(_docs_example("**Without a velocity sensor: the slip estimator.**"), "trackslip_est.h",
              "#include <stddef.h>\nint estimator_setup(const trackslip_params* p, const float q0[3]);\n"
              "int estimator_tick(const float xi[2], float gyro, const float* fix, uint32_t stamp,\n"
              "                   float q[3], float eta[2]);\n", tmp_path)


@pytest.mark.slow
@pytest.mark.skipif(not all(os.path.isabs(p) for p in _sanitizer_runtimes()),
                    reason="gcc has no sanitizer runtimes")
@pytest.mark.parametrize("filter_", api_spec.FILTERS, ids=lambda f: f.name)
def test_fuzzed_estimator_api_under_address_and_undefined_sanitizers(folder, filter_, tmp_path):
    """tests/api/fuzz_est.c: random and adversarial inputs to every trackslip_est call of
    each filter's estimator API; a failed call leaves the estimator as it was, a success a
    finite covariance with no negative variance, init refuses exactly the invalid inputs
    (P0 not positive definite among them); every error code of the estimator is reached."""
    program = tmp_path / "fuzz_est"
    est = folder / filter_.folder
    subprocess.run(["gcc", "-std=c99", "-O1", "-g", "-fsanitize=address,undefined",
                    "-fno-sanitize-recover=all", "-Wall", "-Wextra", "-Werror", f"-I{est}", f"-I{folder}",
                    str(Path(__file__).with_name("fuzz_est.c")),
                    str(est / f"{layout.EST_API_BASENAME}.c"),
                    str(folder / f"{layout.ESTIMATOR_BASENAME}.c"), "-lm", "-o", str(program)],
                   check=True)
    done = subprocess.run([str(program), "20000", "1"], capture_output=True, text=True,
                          check=False, env={**os.environ, "ASAN_OPTIONS": "detect_leaks=0"})
    assert done.returncode == 0 and done.stderr == "", (done.stdout[-2000:], done.stderr[-3000:])
    fields = dict(item.split("=") for item in done.stdout.split()[1:])
    assert int(fields.pop("iterations")) == 20000 and fields.pop("mismatches") == "0"
    assert int(fields.pop("ok")) > 50_000
    estimator_codes = {"E_EST_Q", "E_SIGMA", "E_EST_STATE", "E_EST_P", "E_GYRO", "E_FIX",
                       "E_FIX_STAMP", "E_OUTPUT", "E_DT", "E_XI", "E_NULL"}
    reached = {int(code) for code in fields}
    assert {CODES[name] for name in estimator_codes} <= reached, fields


@pytest.mark.parametrize("filter_", api_spec.FILTERS, ids=lambda f: f.name)
def test_the_estimator_api_refuses_a_kernel_whose_state_size_differs(filter_):
    """Each filter's estimator API has its arrays sized by its state (api_spec.FILTERS:
    TRACKSLIP_EST_NS, _NP); a kernel with another covariance size fails at rendering,
    naming the port."""
    from trackslip_gen import est_api

    functions = dict(model_functions())
    name = f"{filter_.kernels}_predict"
    f = functions[name]
    inputs = [ca.SX.sym(f.name_in(k), f.numel_in(k) + (f.name_in(k) == "P")) for k in range(f.n_in())]
    functions[name] = ca.Function(name, inputs, [ca.SX.zeros(f.numel_out(k)) for k in range(f.n_out())],
                                  f.name_in(), f.name_out())
    n_p = len(filter_.upper)
    message = rf"_predict P\[{n_p + 1}\]: the estimator API's est->state.P holds {n_p}"
    with pytest.raises(ValueError, match=message):
        est_api.render_est_api(functions, "float", filter_)
