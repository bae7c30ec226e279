"""Exceptions raised by trackslip_gen.mcu."""

from __future__ import annotations


class McuError(RuntimeError):
    """Base class of every error of the embedded-target tooling."""


class ToolchainMissingError(McuError):
    """A cross compiler, binutils program, newlib, QEMU or host compiler is missing."""


class BuildError(McuError):
    """Compiling or linking firmware (or the QEMU plugin) failed."""


class EmulatorError(McuError):
    """QEMU itself failed (bad option, plugin refused), as opposed to the firmware."""


class FirmwareTimeoutError(McuError):
    """The firmware did not exit within the timeout."""


class FirmwareFaultError(McuError):
    """The firmware took a fault and exited through the fault handler."""
