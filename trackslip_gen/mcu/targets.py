"""Cortex-M targets emulated by QEMU's MPS2 boards, described as data."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class MemoryRegion:
    """A RAM bank of the board: name, start address and size in bytes."""

    name: str
    origin: int
    length: int


# Memory map of QEMU's mps2.c, identical for AN385, AN386 and AN500:
# ZBT SSRAM1 4 MiB at 0x00000000 (boot, vector table at 0), SSRAM2&3 4 MiB at 0x20000000.
SSRAM1 = MemoryRegion("SSRAM1", 0x0000_0000, 0x40_0000)
SSRAM23 = MemoryRegion("SSRAM23", 0x2000_0000, 0x40_0000)


@dataclass(frozen=True)
class Target:
    """One emulated MCU: QEMU board, gcc CPU/FPU flags, float ABI, memory."""

    name: str
    board: str
    cpu: str
    fpu: str | None
    float_abi: str
    description: str
    code: MemoryRegion = SSRAM1
    ram: MemoryRegion = SSRAM23

    @property
    def cflags(self) -> tuple[str, ...]:
        """Machine flags shared by compiling and linking."""
        flags = ["-mthumb", f"-mcpu={self.cpu}", f"-mfloat-abi={self.float_abi}"]
        if self.fpu is not None:
            flags.append(f"-mfpu={self.fpu}")
        return tuple(flags)

    @property
    def has_fpu(self) -> bool:
        return self.fpu is not None and self.float_abi != "soft"


TARGETS: dict[str, Target] = {
    t.name: t
    for t in (
        Target("cortex-m3", "mps2-an385", "cortex-m3", None, "soft",
               "Cortex-M3, no FPU (soft float)"),
        Target("cortex-m4f", "mps2-an386", "cortex-m4", "fpv4-sp-d16", "hard",
               "Cortex-M4F, single-precision FPU, hard-float ABI"),
        Target("cortex-m7", "mps2-an500", "cortex-m7", "fpv5-d16", "hard",
               "Cortex-M7, double-precision FPU (as QEMU models it), hard-float ABI"),
        Target("cortex-m7-sp", "mps2-an500", "cortex-m7", "fpv5-sp-d16", "hard",
               "Cortex-M7 built for a single-precision-only FPU, hard-float ABI"),
    )
}

# Floating-point code generation of every build for these targets (make mcu's firmware, the
# CMake package's toolchain file): a*b + c is not contracted into a fused multiply-add
# (gcc's default for the FPU in GNU C modes), so the MCU rounds each operation as the C is
# written, which is the program `make prove` proves (trackslip_gen.certify.prove) and what
# the host computes; on the M4F a vmla (multiply, round, add, round) instead of a vfma.
FP_CFLAGS: tuple[str, ...] = ("-ffp-contract=off",)

# One target per QEMU board: the default set to test and benchmark.
BOARD_TARGETS: tuple[str, ...] = ("cortex-m3", "cortex-m4f", "cortex-m7")


def get_target(target: Target | str) -> Target:
    """Return the Target for a name (or the Target itself); unknown names raise ValueError."""
    if isinstance(target, Target):
        return target
    try:
        return TARGETS[target]
    except KeyError:
        known = ", ".join(TARGETS)
        raise ValueError(f"unknown MCU target {target!r}; known targets: {known}") from None
