"""The firmware through the generated CMake package (generated/cmake/), so that it cannot rot.

`build_firmware` hands a build here when its sources include generated C and cmake is on
PATH: the generated sources are replaced by the package's targets that hold them
(trackslip::model_f32, ::controller_f32, ::estimator_f32), the firmware's own sources stay
sources of the executable, and the project is configured with the package's toolchain
file for the target's CPU flags (TRACKSLIP_MCU_FLAGS).  Every source is compiled with the
direct build's flags, so the code (and the instruction counts) are the same; the objects
and their .su files are then copied to obj/, where the size, stack and symbol tools read
them.
"""

from __future__ import annotations

import shutil
from collections.abc import Sequence
from pathlib import Path

from trackslip_gen import cmake_package, layout
from trackslip_gen.templating import render

from .targets import FP_CFLAGS, Target

PACKAGE = layout.GENERATED / layout.CMAKE


def available() -> bool:
    """Whether cmake is on PATH (CI installs it; without it the generated C is compiled
    directly, and make mcu says so)."""
    return shutil.which("cmake") is not None


def package_targets(sources: Sequence[Path]) -> tuple[list[Path], list[str]]:
    """The sources that are not the package's, and the package targets (trackslip::...)
    that hold the others; every generated source must belong to one target (the first that
    holds it: the estimators' kernels file is in both estimators, the slip filter's first)."""
    owners: dict[Path, str] = {}
    for t in (layout.C_DOUBLE, layout.C_FLOAT):
        for target in cmake_package.variant(t.folder, t.precision)["targets"]:
            for s in target["sources"]:
                owners.setdefault((t.directory() / s).resolve(), f"trackslip::{target['export']}")
    own, libraries = [], []
    for source in sources:
        owner = owners.get(Path(source).resolve())
        if owner is None:
            own.append(Path(source))
        elif owner not in libraries:
            libraries.append(owner)
    return own, libraries


def build(target: Target, sources: Sequence[Path], libraries: Sequence[str], *,
          compile_options: Sequence[str], definitions: Sequence[str],
          include_dirs: Sequence[Path], link_options: Sequence[str], out: Path, name: str,
          run_tool) -> Path:
    """Configure and build the firmware project in out/cmake/; its ELF at out/<name>.elf,
    its objects and .su files copied to out/obj/."""
    project = out / "cmake"
    project.mkdir(parents=True)
    (project / "CMakeLists.txt").write_text(render(
        "mcu/firmware.cmake.j2", firmware=name, target=target, package=PACKAGE.resolve().as_posix(),
        compile_options=compile_options, definitions=definitions,
        include_dirs=[Path(d).resolve().as_posix() for d in include_dirs],
        sources=[Path(s).resolve().as_posix() for s in sources], libraries=libraries,
        link_options=link_options, out=out.resolve().as_posix()), encoding="utf-8")
    binary = project / "build"
    flags = " ".join((*target.cflags, *FP_CFLAGS))
    run_tool(["cmake", "-S", project, "-B", binary, "-G", "Unix Makefiles",
              f"-DCMAKE_TOOLCHAIN_FILE={(PACKAGE / cmake_package.TOOLCHAIN).resolve()}",
              f"-DTRACKSLIP_MCU_FLAGS={flags}", "-DCMAKE_BUILD_TYPE=",
              "-DCMAKE_C_OUTPUT_EXTENSION_REPLACE=ON"], f"configuring {name} (cmake)")
    run_tool(["cmake", "--build", binary, "--target", name], f"building {name} (cmake)")
    for folder in (binary / "CMakeFiles" / f"{name}.dir", binary / "trackslip"):
        for made in sorted(folder.rglob("*.o*")):  # .o or .obj, as CMake's platform names it
            if made.suffix in (".o", ".obj"):
                shutil.copy2(made, out / "obj" / f"{made.stem}.o")
        for made in sorted(folder.rglob("*.su")):
            shutil.copy2(made, out / "obj" / made.name)
    return out / f"{name}.elf"
