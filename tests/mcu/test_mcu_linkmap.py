"""Link-map parsing, without the cross toolchain."""

from __future__ import annotations

from pathlib import Path

import pytest

from trackslip_gen.mcu.linkmap import kept_sections, linked_sizes
from trackslip_gen.mcu.size import Sizes

MAP = """Archive member included to satisfy reference by file (symbol)

Discarded input sections

 .text.unused   0x00000000       0x40 obj/api.o

Memory Configuration

Linker script and memory map

 .text.trackslip_ctl_step
                0x00000974      0x1fc obj/api.o
                0x00000974                trackslip_ctl_step
 .text          0x00000b70       0x10 obj/api.o
 .rodata.stage.0
                0x00008cd0       0x10 obj/api.o
 .text.kernel   0x00000c00      0x100 obj/model.o
 .bss.counter   0x20000000        0x4 obj/model.o
 .data.table    0x20000004        0x8 obj/other.o
 .debug_info    0x00000000      0x999 obj/api.o
 *(.text .text.*)
"""


def test_kept_sections_skip_discarded_and_join_long_names(tmp_path):
    path = tmp_path / "f.map"
    path.write_text(MAP)
    names = [(s.name, s.size, s.obj.name) for s in kept_sections(path)]
    assert names[:3] == [(".text.trackslip_ctl_step", 0x1FC, "api.o"), (".text", 0x10, "api.o"),
                         (".rodata.stage.0", 0x10, "api.o")]
    assert (".text.unused", 0x40, "api.o") not in names


def test_linked_sizes_count_loaded_sections_only(tmp_path):
    path = tmp_path / "f.map"
    path.write_text(MAP)
    sizes = linked_sizes(path, [Path("obj/api.o"), Path("obj/model.o")])
    assert sizes == {Path("obj/api.o"): Sizes(0x1FC + 0x10 + 0x10, 0, 0),
                     Path("obj/model.o"): Sizes(0x100, 0, 4)}


def test_not_a_map_file(tmp_path):
    path = tmp_path / "f.map"
    path.write_text("hello")
    with pytest.raises(ValueError, match="not a GNU ld map file"):
        kept_sections(path)
