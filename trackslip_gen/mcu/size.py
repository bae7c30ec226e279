"""Code and data size of objects and ELF files (arm-none-eabi-size, Berkeley format)."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from .firmware import run_tool
from .toolchain import require_toolchain


@dataclass(frozen=True)
class Sizes:
    """Bytes of text (code + read-only data), initialised data and zeroed bss."""

    text: int
    data: int
    bss: int

    @property
    def flash(self) -> int:
        """Bytes stored in non-volatile memory: text plus the .data initialisers."""
        return self.text + self.data

    @property
    def ram(self) -> int:
        """Bytes of static RAM: data plus bss (stack and heap excluded)."""
        return self.data + self.bss


def object_sizes(paths: Iterable[Path]) -> dict[Path, Sizes]:
    """Sizes of each object or ELF file, keyed by the path given."""
    files = [Path(p) for p in paths]
    if not files:
        return {}
    out = run_tool([require_toolchain().size, "-B", "-d", *files], "arm-none-eabi-size")
    rows = out.splitlines()[1:]  # one row per file, in argument order
    return {path: Sizes(*map(int, row.split()[:3])) for path, row in zip(files, rows, strict=True)}
