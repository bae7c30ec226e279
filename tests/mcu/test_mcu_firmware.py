"""Dummy float firmware builds, runs and reports on every QEMU board."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest

from trackslip_gen import mcu
from trackslip_gen.mcu import BOARD_TARGETS

BuildFn = Callable[..., Path]  # the build fixture of conftest.py

EXPECTED_RESULT = "result 1.866116 1.489287"  # sin(1)cos(-1.25)+|(1,-1.25)|, cos(1)-sin(-1.25)


@pytest.mark.parametrize("target", [*BOARD_TARGETS, "cortex-m7-sp"])
def test_dummy_prints_float_and_exits_with_main_status(build: BuildFn, target: str) -> None:
    code, stdout = mcu.run_firmware(target, build(target), timeout=30)
    assert code == 3, stdout
    assert EXPECTED_RESULT in stdout


def test_build_outputs_land_in_target_dir(build: BuildFn) -> None:
    elf = build("cortex-m4f")
    assert elf.parent.name == "dummy" and elf.parent.parent.name == "cortex-m4f"
    assert (elf.parent / "link.ld").is_file() and (elf.parent / "dummy.map").is_file()
    names = {p.name for p in mcu.firmware_objects(elf)}
    assert {"startup.o", "bench.o", "dummy_kernel.o", "dummy_main.o"} <= names


@pytest.mark.parametrize("target", BOARD_TARGETS)
def test_float_abi_matches_target(build: BuildFn, target: str, toolchain: mcu.Toolchain) -> None:
    """Hard-float targets use FPU instructions in the kernel, soft float calls libgcc."""
    import subprocess

    disasm = subprocess.run([toolchain.objdump, "-d", build(target)], capture_output=True,
                            text=True, check=True).stdout
    kernel = disasm.split("<dummy_kernel>:", 1)[1].split("\n\n", 1)[0]
    if mcu.get_target(target).has_fpu:
        assert "vmul.f32" in kernel
    else:
        assert "__aeabi_fmul" in kernel and "vmul" not in kernel


def test_object_sizes(build: BuildFn) -> None:
    elf = build("cortex-m4f")
    sizes = mcu.object_sizes([*mcu.firmware_objects(elf), elf])
    kernel = sizes[elf.parent / "obj" / "dummy_kernel.o"]
    assert 40 < kernel.text < 400 and kernel.data == 0 and kernel.bss == 0
    assert sizes[elf].text > kernel.text and sizes[elf].flash == sizes[elf].text + sizes[elf].data


def test_build_error_names_the_source(toolchain: mcu.Toolchain, tmp_path) -> None:
    bad = tmp_path / "bad.c"
    bad.write_text("int main(void) { return undeclared; }\n")
    with pytest.raises(mcu.BuildError, match=r"compiling bad\.c"):
        mcu.build_firmware("cortex-m3", [bad], build_root=tmp_path / "build")
