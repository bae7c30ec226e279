"""Embedded targets: build, run and measure firmware on QEMU-emulated Cortex-M boards.

    from trackslip_gen import mcu
    elf = mcu.build_firmware("cortex-m4f", ["main.c", "kernel.c"])
    code, out = mcu.run_firmware("cortex-m4f", elf)
    counts = mcu.count_instructions("cortex-m4f", elf)   # per begin/end bracket
    report = mcu.worst_stack(elf, "kernel")

``python -m trackslip_gen.mcu`` (``make mcu``, `report`) runs the controller API's closed
loop (`closed_loop`) on every board and writes build/mcu/report.json.
"""

from .count import CountSummary, count_instructions, summarize
from .errors import (
    BuildError,
    EmulatorError,
    FirmwareFaultError,
    FirmwareTimeoutError,
    McuError,
    ToolchainMissingError,
)
from .firmware import build_firmware, firmware_objects
from .run import FAULT_EXIT, parse_metrics, run_firmware
from .size import Sizes, object_sizes
from .stack import StackReport, worst_stack
from .symbols import Symbol, function_symbols
from .targets import BOARD_TARGETS, TARGETS, MemoryRegion, Target, get_target
from .toolchain import Toolchain, find_toolchain, missing_tools, require_toolchain

__all__ = [
    "BOARD_TARGETS",
    "FAULT_EXIT",
    "TARGETS",
    "BuildError",
    "CountSummary",
    "EmulatorError",
    "FirmwareFaultError",
    "FirmwareTimeoutError",
    "McuError",
    "MemoryRegion",
    "Sizes",
    "StackReport",
    "Symbol",
    "Target",
    "Toolchain",
    "ToolchainMissingError",
    "build_firmware",
    "count_instructions",
    "find_toolchain",
    "firmware_objects",
    "function_symbols",
    "get_target",
    "missing_tools",
    "object_sizes",
    "parse_metrics",
    "require_toolchain",
    "run_firmware",
    "summarize",
    "worst_stack",
]
