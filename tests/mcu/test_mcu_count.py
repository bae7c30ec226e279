"""Instruction counts between markers match hand and disassembly counts."""

from __future__ import annotations

import subprocess
from collections.abc import Callable
from pathlib import Path

import pytest

from trackslip_gen import mcu
from trackslip_gen.mcu import BOARD_TARGETS

BuildFn = Callable[..., Path]  # the build fixture of conftest.py
N_KERNEL_CALLS = 5  # N_CALLS in firmware/dummy_main.c
HAND_COUNTED = [5, 21, 0]  # tiny_region_5, tiny_region_loop, tiny_region_empty in tiny.S


def _function_insns(toolchain: mcu.Toolchain, elf, name: str) -> list[str]:
    """Mnemonic + operands of each instruction of one function, in address order."""
    disasm = subprocess.run([toolchain.objdump, "-d", "--no-show-raw-insn", elf],
                            capture_output=True, text=True, check=True).stdout
    body = disasm.split(f"<{name}>:\n", 1)[1].split("\n\n", 1)[0]
    lines = [line.split("\t", 1)[1] for line in body.splitlines() if "\t" in line]
    return [line for line in lines if not line.startswith(".")]


def _expected_tiny_c(toolchain: mcu.Toolchain, elf) -> int:
    """Instructions between the marker calls of tiny_c_region plus all of tiny_c."""
    region = _function_insns(toolchain, elf, "tiny_c_region")
    start = next(i for i, s in enumerate(region) if "<trackslip_bench_begin>" in s)
    stop = next(i for i, s in enumerate(region) if "<trackslip_bench_end>" in s)
    callee = _function_insns(toolchain, elf, "tiny_c")
    branches = [s for s in callee[:-1] if s.split("\t")[0].startswith(("b", "cb"))]
    assert not branches, f"tiny_c must be straight-line to hand-count it: {callee}"
    return (stop - start - 1) + len(callee)


@pytest.mark.parametrize("target", BOARD_TARGETS)
def test_counts_match_hand_counted_regions(
    build: BuildFn, toolchain: mcu.Toolchain, target: str
) -> None:
    elf = build(target)
    counts = mcu.count_instructions(target, elf)
    assert len(counts) == len(HAND_COUNTED) + 1 + N_KERNEL_CALLS
    assert counts[:3] == HAND_COUNTED
    assert counts[3] == _expected_tiny_c(toolchain, elf)


@pytest.mark.parametrize("target", BOARD_TARGETS)
def test_kernel_counts_are_plausible(build: BuildFn, target: str) -> None:
    kernel = mcu.count_instructions(target, build(target))[-N_KERNEL_CALLS:]
    summary = mcu.summarize(kernel)
    assert summary.n == N_KERNEL_CALLS
    assert 50 < summary.min <= summary.median <= summary.max
    if not mcu.get_target(target).has_fpu:  # software float costs far more
        assert summary.min > 1000


def test_count_unknown_marker_is_named(build: BuildFn) -> None:
    with pytest.raises(KeyError, match="no_such_marker"):
        mcu.count_instructions("cortex-m4f", build("cortex-m4f"), begin_symbol="no_such_marker")


def test_summarize_rejects_empty() -> None:
    with pytest.raises(ValueError, match="no instruction counts"):
        mcu.summarize([])
