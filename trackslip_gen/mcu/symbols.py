"""Function symbols of a linked ELF (arm-none-eabi-nm)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from .firmware import run_tool
from .toolchain import require_toolchain


@dataclass(frozen=True)
class Symbol:
    """A function: first instruction address (Thumb bit cleared) and size in bytes."""

    name: str
    address: int
    size: int

    @property
    def end(self) -> int:
        return self.address + self.size


def function_symbols(elf: Path) -> dict[str, Symbol]:
    """Every sized function symbol (nm type T, t, W or w) of elf, by name."""
    out = run_tool([require_toolchain().nm, "-S", "--defined-only", elf], f"nm {elf}")
    symbols: dict[str, Symbol] = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 4 and parts[2] in "TtWw":
            address, size = int(parts[0], 16) & ~1, int(parts[1], 16)
            symbols.setdefault(parts[3], Symbol(parts[3], address, size))
    return symbols


def function_symbol(elf: Path, name: str) -> Symbol:
    """The function symbol name of elf; KeyError naming the ELF when absent."""
    try:
        return function_symbols(elf)[name]
    except KeyError:
        raise KeyError(f"function {name!r} not found in {elf} (nm -S lists no sized symbol "
                       "of that name; was it inlined or garbage-collected?)") from None
