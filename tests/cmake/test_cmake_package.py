"""generated/cmake/ as a firmware project consumes it, from a folder outside the
repository: add_subdirectory, find_package after cmake --install, and a cross build with
the toolchain file."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest

from trackslip_gen import api, cmake_package, est_api, layout
from trackslip_gen.emit import c

MAIN = Path(__file__).with_name("main.c")
EST_MAIN = Path(__file__).with_name("est_main.c")  # the estimator library's late-fix layer
SKID_EST_MAIN = Path(__file__).with_name("skid_est_main.c")  # the skid filter's library
PACKAGE = layout.GENERATED / layout.CMAKE


def _tool(name: str) -> str:
    found = shutil.which(name)
    if found is None:
        if os.environ.get("TRACKSLIP_REQUIRE_CERTIFY") == "1":
            pytest.fail(f"{name} not found (TRACKSLIP_REQUIRE_CERTIFY=1)")
        pytest.skip(f"{name} not found")
    return found


def _run(*command: str | Path, cwd: Path | None = None) -> str:
    done = subprocess.run([str(c) for c in command], capture_output=True, text=True, cwd=cwd,
                          check=False)
    assert done.returncode == 0, f"{command}\n{done.stdout[-3000:]}\n{done.stderr[-3000:]}"
    return done.stdout


def _consumer(root: Path, how: str, target: str = "trackslip::controller_f32", main: Path = MAIN) -> Path:
    """A firmware-like project in ``root``: ``main`` (as main.c) linked against ``target``."""
    root.mkdir(parents=True)
    shutil.copy(main, root / "main.c")
    use = (f'add_subdirectory("{PACKAGE.as_posix()}" trackslip)' if how == "subdirectory"
           else "find_package(trackslip 0.1 CONFIG REQUIRED)")
    (root / "CMakeLists.txt").write_text(
        "cmake_minimum_required(VERSION 3.16)\nproject(consumer C)\n"
        f"{use}\nadd_executable(app main.c)\ntarget_link_libraries(app PRIVATE {target})\n")
    return root


def _build_and_run(source: Path, build: Path, *configure: str) -> str:
    cmake = _tool("cmake")
    _run(cmake, "-S", source, "-B", build, *configure)
    _run(cmake, "--build", build)
    return _run(build / "app")


def test_add_subdirectory(tmp_path):
    out = _build_and_run(_consumer(tmp_path / "app", "subdirectory"), tmp_path / "build")
    assert out.startswith("0 ") and out.rstrip().endswith("success")


def test_find_package_after_install(tmp_path):
    cmake = _tool("cmake")
    prefix = tmp_path / "prefix"
    _run(cmake, "-S", PACKAGE, "-B", tmp_path / "pkg")
    _run(cmake, "--build", tmp_path / "pkg")
    _run(cmake, "--install", tmp_path / "pkg", "--prefix", prefix)
    headers = prefix / "include" / "trackslip" / layout.C_FLOAT.folder
    assert (headers / f"{layout.API_BASENAME}.h").is_file()
    assert not list(PACKAGE.glob("CMakeCache.txt"))  # the build stayed out of generated/
    out = _build_and_run(_consumer(tmp_path / "app", "find_package"), tmp_path / "build",
                         f"-DCMAKE_PREFIX_PATH={prefix}")
    assert out.startswith("0 ")
    double = _build_and_run(_consumer(tmp_path / "app64", "find_package",
                                      "trackslip::estimator"), tmp_path / "build64",
                            f"-DCMAKE_PREFIX_PATH={prefix}")
    assert double.startswith("0 ")
    late = _build_and_run(_consumer(tmp_path / "late", "find_package", "trackslip::estimator_f32",
                                    EST_MAIN), tmp_path / "build_late", f"-DCMAKE_PREFIX_PATH={prefix}")
    assert late.startswith("0 ")
    assert (headers / layout.SKID_EST_FOLDER / f"{layout.EST_API_BASENAME}.h").is_file()
    skid = _build_and_run(_consumer(tmp_path / "skid", "find_package", "trackslip::skid_estimator_f32",
                                    SKID_EST_MAIN), tmp_path / "build_skid", f"-DCMAKE_PREFIX_PATH={prefix}")
    assert skid.startswith("0 ") and skid.split()[-1] == "skid"


PRIVATE_HEADERS = (api.KERNEL_CALLS, api.WIRING, est_api.EST_WIRING, c.SINCOS_HEADER, c.SINCOS_CONSTANTS)


@pytest.mark.parametrize("target", [layout.C_DOUBLE, layout.C_FLOAT], ids=lambda t: t.folder)
def test_the_package_builds_and_installs_every_api_file_of_a_folder(target):
    """Every generated .c of the folder and of its filters' subfolders (skid_est/) is in a
    library, every header installed to its subfolder (but the test rigs' kernel calls, the
    APIs' wiring and the float kernels' sincos, which are not part of the API: only the .c
    files include them)."""
    (v,) = [v for v in cmake_package.render_context()["variants"] if v["folder"] == target.folder]
    folder = target.directory()

    def named(pattern: str) -> set[str]:
        return {p.relative_to(folder).as_posix() for p in folder.rglob(pattern)
                if p.name not in PRIVATE_HEADERS}

    assert {src for t in v["targets"] for src in t["sources"]} == named("*.c")
    installed = [h for files in v["headers"].values() for h in files]
    assert sorted(installed) == sorted(named("*.h"))
    assert all(Path(h).parent.as_posix().removeprefix(".") == sub for sub, files in v["headers"].items()
               for h in files)


def test_cross_build_for_the_cortex_m4f(tmp_path):
    _tool("arm-none-eabi-gcc")
    readelf = _tool("arm-none-eabi-readelf")
    cmake = _tool("cmake")
    source = _consumer(tmp_path / "app", "subdirectory", "trackslip::estimator_f32")
    build = tmp_path / "build"
    _run(cmake, "-S", source, "-B", build,
         f"-DCMAKE_TOOLCHAIN_FILE={PACKAGE / cmake_package.TOOLCHAIN}",
         "-DCMAKE_EXE_LINKER_FLAGS=--specs=nosys.specs")
    _run(cmake, "--build", build)
    header = _run(readelf, "-h", "-A", build / "app")
    assert "Machine:                           ARM" in header
    assert "Tag_CPU_name: \"Cortex-M4\"" in header or "Tag_CPU_name: \"7E-M\"" in header
    assert "Tag_ABI_VFP_args: VFP registers" in header  # -mfloat-abi=hard, as make mcu
    # no fused multiply-add in the package's code: it computes the C that make prove proves
    objdump = _tool("arm-none-eabi-objdump")
    libraries = sorted(build.rglob("libtrackslip_*_f32.a"))
    assert len(libraries) == len(layout.C_LIBRARIES)  # add_subdirectory builds every one
    code = "".join(_run(objdump, "-d", lib) for lib in libraries)
    assert "vmul.f32" in code and "vfma" not in code and "vfms" not in code


def test_zephyr_module_builds_the_package_with_the_kernels_flags(tmp_path):
    """generated/zephyr/module.yml names the package as the module's build; an application
    with a stand-in of Zephyr's zephyr_interface (its flags carry a marker) builds the
    linked library with them and -ffp-contract=off, and leaves the unlinked ones unbuilt.
    (Zephyr itself is not installed here: the module's discovery is Zephyr's.)"""
    yaml = pytest.importorskip("yaml")
    cmake = _tool("cmake")
    module = yaml.safe_load((layout.GENERATED / layout.ZEPHYR / layout.ZEPHYR_MODULE_FILE).read_text())
    assert module["name"] == "trackslip"
    package = layout.GENERATED / module["build"]["cmake"]
    assert (package / "CMakeLists.txt").is_file() and package.resolve() == PACKAGE.resolve()
    root = tmp_path / "app"
    root.mkdir()
    shutil.copy(MAIN, root / "main.c")
    (root / "CMakeLists.txt").write_text(
        "cmake_minimum_required(VERSION 3.16)\nproject(consumer C)\n"
        "add_library(zephyr_interface INTERFACE)\n"
        "target_compile_definitions(zephyr_interface INTERFACE TRACKSLIP_ZEPHYR_MARKER=1)\n"
        f'add_subdirectory("{package.as_posix()}" modules/trackslip)\n'
        "add_executable(app main.c)\ntarget_link_libraries(app PRIVATE trackslip::controller_f32)\n")
    build = tmp_path / "build"
    _run(cmake, "-S", root, "-B", build, "-DCMAKE_EXPORT_COMPILE_COMMANDS=ON")
    _run(cmake, "--build", build)
    commands = (build / "compile_commands.json").read_text()
    marked = [line for line in commands.splitlines() if "TRACKSLIP_ZEPHYR_MARKER" in line]
    assert marked and all("-ffp-contract=off" in line for line in marked)
    built = {p.name for p in build.rglob("libtrackslip_*.a")}
    assert built == {"libtrackslip_controller_f32.a", "libtrackslip_model_f32.a"}
