"""Fixtures for the MCU tests: toolchain gate and the dummy test firmware.

Tests that need the cross toolchain and QEMU skip when a piece is missing,
unless TRACKSLIP_REQUIRE_MCU=1, which turns the missing piece into a failure.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping
from pathlib import Path

import pytest

from trackslip_gen import mcu

FIRMWARE_DIR = Path(__file__).parent / "firmware"
DUMMY_SOURCES = [FIRMWARE_DIR / n for n in ("dummy_main.c", "dummy_kernel.c", "tiny.S", "tiny_c.c")]


@pytest.fixture(scope="session")
def toolchain() -> mcu.Toolchain:
    tools = mcu.find_toolchain()
    if tools is None:
        reason = "MCU toolchain missing: " + "; ".join(mcu.missing_tools())
        if os.environ.get("TRACKSLIP_REQUIRE_MCU") == "1":
            pytest.fail(f"{reason} (TRACKSLIP_REQUIRE_MCU=1)")
        pytest.skip(reason)
    return tools


@pytest.fixture(scope="session")
def build(
    toolchain: mcu.Toolchain, tmp_path_factory: pytest.TempPathFactory
) -> Callable[..., Path]:
    """build(target, name, defines) -> ELF of the dummy firmware, built once per arguments."""
    root = tmp_path_factory.mktemp("mcu-build")
    cache: dict[tuple[str, str], Path] = {}

    def _build(target: str, name: str = "dummy", defines: Mapping[str, object] | None = None
               ) -> Path:
        if (target, name) not in cache:
            cache[target, name] = mcu.build_firmware(target, DUMMY_SOURCES, defines=defines,
                                                     name=name, build_root=root)
        return cache[target, name]

    return _build
