"""Parts of trackslip_gen.mcu that need no cross toolchain."""

from __future__ import annotations

import pytest

from trackslip_gen import mcu
from trackslip_gen.mcu import toolchain
from trackslip_gen.mcu.firmware import define_flags, render_linker_script


def test_targets_cover_three_boards() -> None:
    boards = {t.board for t in mcu.TARGETS.values()}
    assert {"mps2-an385", "mps2-an386", "mps2-an500"} <= boards
    m4f = mcu.get_target("cortex-m4f")
    assert m4f.cflags == ("-mthumb", "-mcpu=cortex-m4", "-mfloat-abi=hard", "-mfpu=fpv4-sp-d16")
    assert not mcu.get_target("cortex-m3").has_fpu
    assert mcu.get_target(m4f) is m4f


def test_unknown_target_is_named() -> None:
    with pytest.raises(ValueError, match=r"'cortex-m9'.*cortex-m4f"):
        mcu.get_target("cortex-m9")


def test_linker_script_uses_board_memory(tmp_path) -> None:
    text = render_linker_script(mcu.get_target("cortex-m7"), 0x2000, tmp_path / "l.ld").read_text()
    assert "ORIGIN = 0x00000000, LENGTH = 0x400000" in text
    assert "ORIGIN = 0x20000000, LENGTH = 0x400000" in text
    assert "__stack_size = 0x2000;" in text


def test_define_flags() -> None:
    assert define_flags({"A": 1, "B": None, "C": "x"}) == ["-DA=1", "-DB", "-DC=x"]
    assert define_flags(None) == []


def test_parse_metrics() -> None:
    out = "hello\n@trackslip stack 64\n@trackslip n -3\n@trackslip stack 80\nbye @trackslip x 1\n"
    assert mcu.parse_metrics(out) == {"stack": [64, 80], "n": [-3]}


def test_missing_toolchain_is_named(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("PATH", "/nonexistent")
    toolchain._probe.cache_clear()
    try:
        assert mcu.find_toolchain() is None
        missing = mcu.missing_tools()
        assert "arm-none-eabi-gcc (Debian package gcc-arm-none-eabi)" in missing
        assert "qemu-system-arm (Debian package qemu-system-arm)" in missing
        with pytest.raises(mcu.ToolchainMissingError, match="arm-none-eabi-gcc"):
            mcu.require_toolchain()
    finally:
        monkeypatch.undo()
        toolchain._probe.cache_clear()


def test_the_host_compiler_is_cc_when_set(monkeypatch: pytest.MonkeyPatch, tmp_path) -> None:
    """As for the simulation's native builds (trackslip_gen.native.compiler)."""
    import shutil

    found = shutil.which("cc") or shutil.which("gcc")
    if found is None:
        pytest.skip("no host C compiler")
    wrapper = tmp_path / "my-cc"
    wrapper.write_text(f'#!/bin/sh\nexec {found} "$@"\n')
    wrapper.chmod(0o755)
    try:
        for cc, expected in ((str(wrapper), wrapper), (str(tmp_path / "absent-cc"), None)):
            monkeypatch.setenv("CC", cc)
            toolchain._probe.cache_clear()
            chain = mcu.find_toolchain()
            if expected is None:
                assert chain is None and "host C compiler (cc/gcc)" in " ".join(mcu.missing_tools())
            elif chain is not None:  # the rest of the toolchain is installed
                assert chain.host_cc == expected
    finally:
        monkeypatch.undo()
        toolchain._probe.cache_clear()
