"""`python -m trackslip_gen.mcu --optional` without a toolchain: skipped, or an error under
TRACKSLIP_REQUIRE_MCU=1."""

import pytest

from trackslip_gen.mcu import report


@pytest.fixture
def no_toolchain(monkeypatch):
    monkeypatch.setattr(report, "find_toolchain", lambda: None)
    monkeypatch.setattr(report, "missing_tools", lambda: ["arm-none-eabi-gcc (gcc-arm-none-eabi)"])


def test_optional_run_skips_with_the_reason(no_toolchain, monkeypatch, capsys):
    monkeypatch.delenv("TRACKSLIP_REQUIRE_MCU", raising=False)
    assert report.main(["--optional"]) == 0
    assert "skipped the MCU checks: toolchain missing: arm-none-eabi-gcc" in capsys.readouterr().out


def test_required_toolchain_turns_the_skip_into_an_error(no_toolchain, monkeypatch, capsys):
    monkeypatch.setenv("TRACKSLIP_REQUIRE_MCU", "1")
    assert report.main(["--optional"]) == 2
    assert "error: MCU toolchain missing" in capsys.readouterr().err
