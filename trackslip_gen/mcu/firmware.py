"""Compile and link bare-metal firmware for a target: build/mcu/<target>/<name>/<name>.elf."""

from __future__ import annotations

import shutil
import subprocess
import sys
from collections.abc import Iterable, Mapping
from pathlib import Path

from trackslip_gen import templating
from trackslip_gen.layout import MCU_BUILD, MCU_TEMPLATES, mcu_template
from trackslip_gen.templating import render

from . import cmake_build
from .errors import BuildError
from .targets import FP_CFLAGS, Target, get_target
from .toolchain import require_toolchain

RUNTIME_SOURCES = ("startup.c", "bench.c")
SOURCE_SUFFIXES = (".c", ".S", ".s")
DEFAULT_STACK_SIZE = 0x1_0000
COMMON_CFLAGS = (
    *FP_CFLAGS, "-g", "-ffunction-sections", "-fdata-sections", "-fstack-usage", "-Wall", "-Wextra",
)
LINK_FLAGS = (
    "--specs=nano.specs", "--specs=rdimon.specs", "-u", "_printf_float", "-nostartfiles",
    "-Wl,--gc-sections",
)


def run_tool(cmd: list[str | Path], what: str) -> str:
    """Run a build command; raise BuildError with the command and its output on failure."""
    proc = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, check=False)
    if proc.returncode != 0:
        shown = " ".join(str(c) for c in cmd)
        raise BuildError(f"{what} failed (exit {proc.returncode}): {shown}\n"
                         f"{proc.stderr.strip()}{proc.stdout.strip()}")
    return proc.stdout


def render_linker_script(target: Target, stack_size: int, path: Path) -> Path:
    """Write the linker script for target to path: its memory and stack
    (templates/mcu/memory.ld.j2), then the sections, the same on every target
    (templates/mcu/link.ld, as it is)."""
    path.write_text(render("mcu/memory.ld.j2", target=target, stack_size=stack_size)
                    + templating.source("mcu/link.ld"))
    return path


def define_flags(defines: Mapping[str, object] | None) -> list[str]:
    """-D flags; a value of None defines the macro without a value."""
    return [f"-D{k}" if v is None else f"-D{k}={v}" for k, v in (defines or {}).items()]


def _object_name(source: Path, seen: dict[str, Path]) -> str:
    if source.suffix not in SOURCE_SUFFIXES:
        raise BuildError(f"unsupported firmware source {source} (expected {SOURCE_SUFFIXES})")
    stem = source.stem
    if stem in seen:
        raise BuildError(f"firmware sources {seen[stem]} and {source} share the name {stem!r}")
    seen[stem] = source
    return stem + ".o"


def build_firmware(
    target: Target | str,
    sources: Iterable[Path | str],
    include_dirs: Iterable[Path | str] = (),
    defines: Mapping[str, object] | None = None,
    opt: str = "-Os",
    *,
    name: str = "firmware",
    extra_cflags: Iterable[str] = (),
    stack_size: int = DEFAULT_STACK_SIZE,
    build_root: Path | None = None,
) -> Path:
    """Build sources plus the runtime (startup, markers) into an ELF and return its path.

    Objects, their .su stack-usage files, the linker script and the map file go
    to <build_root>/<target>/<name>/ (default build/mcu/); the directory is
    wiped first. The sources must define ``int main(void)``.
    """
    tgt = get_target(target)
    tools = require_toolchain()
    out = (build_root or MCU_BUILD) / tgt.name / name
    shutil.rmtree(out, ignore_errors=True)
    (out / "obj").mkdir(parents=True)
    all_sources = [mcu_template(s) for s in RUNTIME_SOURCES] + [Path(s) for s in sources]
    seen: dict[str, Path] = {}
    for source in all_sources:
        if not source.is_file():
            raise BuildError(f"firmware source not found: {source}")
        _object_name(source, seen)
    own, libraries = cmake_build.package_targets(all_sources)
    script = render_linker_script(tgt, stack_size, out / "link.ld")
    if libraries and cmake_build.available():
        return cmake_build.build(
            tgt, own, libraries, compile_options=[opt, *COMMON_CFLAGS, *extra_cflags],
            definitions=[f[2:] for f in define_flags(defines)],
            include_dirs=[MCU_TEMPLATES, *include_dirs],
            link_options=[*_cmake_link(LINK_FLAGS), "-T", str(script.resolve()),
                          f"-Wl,-Map={(out / name).resolve()}.map"],
            out=out, name=name, run_tool=run_tool)
    if libraries:
        _say_once("cmake not found: the firmware's generated C is compiled directly, not "
                  "through generated/cmake")
    cflags = [*tgt.cflags, opt, *COMMON_CFLAGS, *extra_cflags, *define_flags(defines),
              f"-I{MCU_TEMPLATES}", *(f"-I{d}" for d in include_dirs)]
    objects: list[Path] = []
    seen = {}
    for source in all_sources:
        obj = out / "obj" / _object_name(source, seen)
        run_tool([tools.gcc, *cflags, "-c", source, "-o", obj], f"compiling {source.name}")
        objects.append(obj)
    elf = out / f"{name}.elf"
    run_tool([tools.gcc, *tgt.cflags, *LINK_FLAGS, "-T", script, f"-Wl,-Map={out / name}.map",
              *objects, "-lm", "-o", elf], f"linking {elf.name}")
    return elf


def _cmake_link(flags: Iterable[str]) -> list[str]:
    """LINK_FLAGS for target_link_options: an option and its argument as one SHELL: item
    (CMake would drop a repeated -u)."""
    out: list[str] = []
    pending = None
    for f in flags:
        if pending is not None:
            out.append(f"SHELL:{pending} {f}")
            pending = None
        elif f == "-u":
            pending = f
        else:
            out.append(f)
    return out


_SAID: set[str] = set()


def _say_once(note: str) -> None:
    if note not in _SAID:
        _SAID.add(note)
        print(f"note: {note}", file=sys.stderr)


def firmware_objects(elf: Path) -> list[Path]:
    """Object files build_firmware compiled into elf."""
    return sorted((elf.parent / "obj").glob("*.o"))
