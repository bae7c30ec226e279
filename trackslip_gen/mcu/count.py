"""Instructions executed between two marker calls, counted by a QEMU TCG plugin."""

from __future__ import annotations

import statistics
import tempfile
from dataclasses import dataclass
from pathlib import Path

from .errors import EmulatorError, FirmwareFaultError
from .plugin import PLUGIN_API_VERSION, build_plugin
from .run import FAULT_EXIT, run_firmware
from .symbols import function_symbols
from .targets import Target

BEGIN_MARKER = "trackslip_bench_begin"
END_MARKER = "trackslip_bench_end"
# The plugin counts the branch into the end marker; an empty bracket then reads 1.
MARKER_CALL_INSTRUCTIONS = 1


@dataclass(frozen=True)
class CountSummary:
    """Statistics of the per-region instruction counts of one run."""

    n: int
    min: int
    median: float
    max: int


def summarize(counts: list[int]) -> CountSummary:
    """min / median / max of counts (at least one)."""
    if not counts:
        raise ValueError("no instruction counts to summarize (no region was bracketed)")
    return CountSummary(len(counts), min(counts), statistics.median(counts), max(counts))


def count_instructions(
    target: Target | str,
    elf: Path,
    begin_symbol: str = BEGIN_MARKER,
    end_symbol: str = END_MARKER,
    timeout: float = 60.0,
) -> list[int]:
    """Run elf once; for each begin..end bracket, the instructions executed inside it.

    A bracket is counted from the return of ``begin_symbol`` to the call of
    ``end_symbol``: everything the firmware executes in between, including
    the argument setup and branch of a measured call, excluding the markers,
    so that ``begin(); end();`` reads 0. Regions are returned in execution
    order; a begin without a matching end is dropped, a second begin restarts.
    """
    symbols = function_symbols(elf)
    missing = [s for s in (begin_symbol, end_symbol) if s not in symbols]
    if missing:
        raise KeyError(f"marker function(s) {missing} not found in {elf}")
    begin, end = symbols[begin_symbol], symbols[end_symbol]
    library = build_plugin()
    with tempfile.TemporaryDirectory(prefix="trackslip-count-") as tmp:
        out = Path(tmp) / "counts.txt"
        if "," in f"{library}{out}":
            raise ValueError(f"QEMU -plugin paths cannot contain commas: {library}, {out}")
        plugin = (f"{library},begin={begin.address:#x},begin_end={begin.end:#x},"
                  f"end={end.address:#x},end_end={end.end:#x},out={out}")
        try:
            code, stdout = run_firmware(target, elf, timeout, extra_args=("-plugin", plugin))
        except EmulatorError as exc:
            raise EmulatorError(f"{exc} (the instruction-count plugin uses the TCG plugin "
                                f"API version {PLUGIN_API_VERSION} of QEMU 7.2)") from exc
        if code == FAULT_EXIT:
            raise FirmwareFaultError(f"{elf} faulted while counting instructions:\n{stdout}")
        raw = [int(line) for line in out.read_text().split()] if out.exists() else []
    return [n - MARKER_CALL_INSTRUCTIONS for n in raw]
