"""Detection of the cross toolchain, newlib, QEMU and the host C compiler."""

from __future__ import annotations

import functools
import os
import re
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

from .errors import ToolchainMissingError

CROSS = "arm-none-eabi-"
QEMU = "qemu-system-arm"
HOST_CC = "host C compiler (cc/gcc)"
NEWLIB = "newlib (rdimon.specs, nano.specs)"

# Toolchain field -> programs tried in order; the first is the name used in messages.
PROGRAMS: dict[str, tuple[str, ...]] = {
    "gcc": (CROSS + "gcc",),
    "nm": (CROSS + "nm",),
    "objdump": (CROSS + "objdump",),
    "size": (CROSS + "size",),
    "qemu": (QEMU,),
    "host_cc": ("cc", "gcc"),
    "timeout": ("timeout",),
}
# Debian package providing each piece.
PACKAGES = {
    CROSS + "gcc": "gcc-arm-none-eabi",
    CROSS + "nm": "binutils-arm-none-eabi",
    CROSS + "objdump": "binutils-arm-none-eabi",
    CROSS + "size": "binutils-arm-none-eabi",
    NEWLIB: "libnewlib-arm-none-eabi",
    QEMU: "qemu-system-arm",
    HOST_CC: "gcc",
    "timeout": "coreutils",
}


@dataclass(frozen=True)
class Toolchain:
    """Absolute paths of every program the MCU tooling runs, and the QEMU version."""

    gcc: Path
    nm: Path
    objdump: Path
    size: Path
    qemu: Path
    host_cc: Path
    timeout: Path
    qemu_version: tuple[int, int, int]


def _which(names: tuple[str, ...]) -> Path | None:
    for name in names:
        if found := shutil.which(name):
            return Path(found)
    return None


def _has_newlib(gcc: Path) -> bool:
    for spec in ("rdimon.specs", "nano.specs"):
        out = subprocess.run([gcc, f"-print-file-name={spec}"], capture_output=True,
                             text=True, check=False).stdout.strip()
        if not (Path(out).is_absolute() and Path(out).is_file()):
            return False
    return True


def qemu_version(qemu: Path) -> tuple[int, int, int]:
    """Version of a qemu-system binary, e.g. (7, 2, 22)."""
    out = subprocess.run([qemu, "--version"], capture_output=True, text=True,
                         check=False).stdout
    match = re.search(r"version (\d+)\.(\d+)(?:\.(\d+))?", out)
    if not match:
        raise ToolchainMissingError(f"cannot read the version of {qemu}: {out.strip()!r}")
    major, minor, micro = match.groups()
    return int(major), int(minor), int(micro or 0)


@functools.cache
def _probe() -> tuple[Toolchain | None, tuple[str, ...]]:
    wanted_cc = os.environ.get("CC", "").strip()  # the host compiler as trackslip_gen.native
    programs = {**PROGRAMS, **({"host_cc": (wanted_cc,)} if wanted_cc else {})}
    found = {field: _which(names) for field, names in programs.items()}
    missing = [HOST_CC if field == "host_cc" else PROGRAMS[field][0]
               for field, path in found.items() if path is None]
    if found["gcc"] is not None and not _has_newlib(found["gcc"]):
        missing.append(NEWLIB)
    if missing:
        return None, tuple(missing)
    paths = {field: path for field, path in found.items() if path is not None}
    return Toolchain(**paths, qemu_version=qemu_version(paths["qemu"])), ()


def find_toolchain() -> Toolchain | None:
    """The complete toolchain, or None when a piece is missing (named by missing_tools)."""
    return _probe()[0]


def missing_tools() -> list[str]:
    """The missing pieces, each with the Debian package that provides it."""
    return [f"{tool} (Debian package {PACKAGES[tool]})" for tool in _probe()[1]]


def require_toolchain() -> Toolchain:
    """The complete toolchain; raises ToolchainMissingError naming every missing piece."""
    toolchain = find_toolchain()
    if toolchain is None:
        missing = "; ".join(missing_tools())
        raise ToolchainMissingError(f"MCU toolchain incomplete, missing: {missing}")
    return toolchain
