"""What a linked ELF kept of each object file: input sections from the GNU ld map file."""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from .firmware import run_tool
from .size import Sizes
from .toolchain import require_toolchain

# " .text.name  0xADDR  0xSIZE file", the section name alone on its line when it is long.
SECTION = re.compile(r"^ (\.[^\s*]+)\s+0x([0-9a-f]+)\s+0x([0-9a-f]+) (\S+)$", re.MULTILINE)
# Section kind (the name's first component) -> Sizes field; debug and note sections are
# not loaded and count nowhere.
KINDS = {"text": 0, "rodata": 0, "ARM": 0, "data": 1, "bss": 2}
# Symbols whose presence means heap use.
HEAP_SYMBOLS = frozenset({"malloc", "calloc", "realloc", "free", "_malloc_r", "_calloc_r",
                          "_realloc_r", "_free_r", "_sbrk", "_sbrk_r"})


@dataclass(frozen=True)
class Section:
    """One input section the linker kept: name, size in bytes, object file."""

    name: str
    size: int
    obj: Path


def kept_sections(map_file: Path) -> list[Section]:
    """Input sections of the memory map (discarded sections excluded), in map order."""
    text = Path(map_file).read_text()
    marker = "Linker script and memory map"
    if marker not in text:
        raise ValueError(f"{map_file} is not a GNU ld map file (no '{marker}')")
    memory_map = re.sub(r"^ (\.[^\s*]+)\n\s+", r" \1 ", text.split(marker, 1)[1], flags=re.MULTILINE)
    return [Section(name, int(size, 16), Path(obj))
            for name, _, size, obj in SECTION.findall(memory_map) if int(size, 16)]


def linked_sizes(map_file: Path, objects: Iterable[Path]) -> dict[Path, Sizes]:
    """text (code and read-only data), data and bss each object contributes to the link."""
    totals = {Path(o): [0, 0, 0] for o in objects}
    by_stem = {o.stem: o for o in totals}  # the CMake build links copies of these, or archives
    for section in kept_sections(map_file):
        kind = section.name.split(".")[1]
        obj = section.obj if section.obj in totals else by_stem.get(Path(_member(section.obj)).stem)
        if obj is not None and kind in KINDS:
            totals[obj][KINDS[kind]] += section.size
    return {obj: Sizes(*values) for obj, values in totals.items()}


def _member(obj: Path) -> str:
    """The object's file name; for an archive member ``lib.a(name.o)``, ``name.o``."""
    match = re.fullmatch(r".*\.a\((.+)\)", obj.name)
    return match.group(1) if match else obj.name


def undefined_symbols(obj: Path) -> list[str]:
    """The symbols an object file needs from elsewhere (nm -u)."""
    out = run_tool([require_toolchain().nm, "-u", obj], f"nm -u {obj}")
    return sorted(line.split()[-1] for line in out.splitlines() if line.strip())
