"""Static worst-case stack against the stack-painting measurement, and the analysis itself."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest

from trackslip_gen import mcu
from trackslip_gen.mcu import BOARD_TARGETS
from trackslip_gen.mcu.stack import parse_disassembly, parse_stack_usage, stack_report

BuildFn = Callable[..., Path]  # the build fixture of conftest.py

DISASSEMBLY = """
00000100 <leaf>:
 100:\tpush\t{r4, r5, r6, lr}
 102:\tvpush\t{d8-d9}
 106:\tsub\tsp, #24
 108:\tbl\t200 <libm_fn>
 10c:\tadd\tsp, #24
 10e:\tvpop\t{d8-d9}
 112:\tpop\t{r4, r5, r6, pc}
 114:\t.word\t0x3f490fd8

00000118 <tail>:
 118:\tb.w\t100 <leaf>

0000011c <indirect>:
 11c:\tstmdb\tsp!, {r4, r5, r6, r7, r8, r9, sl, fp, lr}
 120:\tblx\tr3
 122:\tsub\tsp, r2
 124:\tldr.w\tpc, [sp], #4

00000128 <self>:
 128:\tstr.w\tlr, [sp, #-4]!
 12c:\tbl\t128 <self>
 130:\tbne.n\t12c <self+0x4>

00000200 <libm_fn>:
 200:\tpush\t{r3, lr}
 202:\tbx\tlr
"""


def test_disassembly_frames_and_edges() -> None:
    funcs = parse_disassembly(DISASSEMBLY)
    assert funcs["leaf"].frame == 16 + 16 + 24 and funcs["leaf"].callees == {"libm_fn"}
    assert funcs["tail"].callees == {"leaf"} and funcs["tail"].frame == 0
    assert funcs["indirect"].frame == 36
    assert any("indirect branch 'blx r3'" in p for p in funcs["indirect"].problems)
    assert any("dynamic stack" in p for p in funcs["indirect"].problems)
    assert funcs["libm_fn"].problems == []


def test_report_follows_deepest_chain_and_flags_problems() -> None:
    funcs = parse_disassembly(DISASSEMBLY)
    report = stack_report(funcs, "tail")
    assert report.bytes == 56 + 8 and report.bounded
    assert report.path == (("tail", 0), ("leaf", 56), ("libm_fn", 8))
    assert not stack_report(funcs, "indirect").bounded
    recursive = stack_report(funcs, "self")
    assert recursive.problems == ("recursion: self -> self",)


def test_stack_usage_overrides_estimate(tmp_path) -> None:
    su = tmp_path / "a.su"
    su.write_text("src/a.c:3:5:leaf\t40\tstatic\nsrc/a.c:9:5:tail\t8\tdynamic,bounded\n")
    usage = parse_stack_usage([su])
    assert usage == {"leaf": (40, "static"), "tail": (8, "dynamic,bounded")}
    funcs = parse_disassembly(DISASSEMBLY)
    mcu.stack.apply_stack_usage(funcs, usage)
    report = stack_report(funcs, "tail")
    assert report.bytes == 8 + 40 + 8
    assert report.estimated == ("libm_fn",)
    assert report.problems == ("tail: frame is dynamic,bounded (gcc -fstack-usage)",)


@pytest.mark.parametrize("target", BOARD_TARGETS)
def test_static_bound_covers_painted_measurement(build: BuildFn, target: str) -> None:
    elf = build(target)
    _, stdout = mcu.run_firmware(target, elf, timeout=30)
    measured = mcu.parse_metrics(stdout)["stack_dummy_kernel"][0]
    report = mcu.worst_stack(elf, "dummy_kernel")
    assert report.bounded, report.problems
    assert report.path[0] == ("dummy_kernel", 32)  # from dummy_kernel.su
    assert "dummy_kernel" not in report.estimated
    assert 0 < measured <= report.bytes


def test_worst_stack_unknown_function(build: BuildFn) -> None:
    with pytest.raises(KeyError, match="not_there"):
        mcu.worst_stack(build("cortex-m4f"), "not_there")
