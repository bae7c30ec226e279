"""Faults and hangs end the emulator with a clear status instead of hanging the tests."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

import pytest

from trackslip_gen import mcu
from trackslip_gen.mcu import BOARD_TARGETS

BuildFn = Callable[..., Path]  # the build fixture of conftest.py


@pytest.mark.parametrize("target", BOARD_TARGETS)
def test_bad_access_exits_through_fault_handler(build: BuildFn, target: str) -> None:
    elf = build(target, "bad-access", {"TRACKSLIP_TEST_FAULT": 1})
    start = time.monotonic()
    code, stdout = mcu.run_firmware(target, elf, timeout=20)
    assert time.monotonic() - start < 20
    assert code == mcu.FAULT_EXIT, stdout
    assert "about to fault" in stdout and "trackslip: fault: HardFault" in stdout
    assert "bfar=0x30000000" in stdout


def test_undefined_instruction_faults(build: BuildFn) -> None:
    elf = build("cortex-m4f", "udf", {"TRACKSLIP_TEST_FAULT": 2})
    code, stdout = mcu.run_firmware("cortex-m4f", elf, timeout=20)
    assert code == mcu.FAULT_EXIT and "trackslip: fault: HardFault" in stdout


def test_count_on_faulting_firmware_raises(build: BuildFn) -> None:
    elf = build("cortex-m3", "bad-access", {"TRACKSLIP_TEST_FAULT": 1})
    with pytest.raises(mcu.FirmwareFaultError, match="faulted"):
        mcu.count_instructions("cortex-m3", elf)


def test_hang_raises_timeout(build: BuildFn) -> None:
    elf = build("cortex-m3", "hang", {"TRACKSLIP_TEST_HANG": None})
    start = time.monotonic()
    with pytest.raises(mcu.FirmwareTimeoutError, match="did not exit within 2 s"):
        mcu.run_firmware("cortex-m3", elf, timeout=2)
    assert time.monotonic() - start < 10
