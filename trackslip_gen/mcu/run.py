"""Run firmware on QEMU with semihosting; main's return value is the exit status."""

from __future__ import annotations

import os
import re
import signal
import subprocess
from collections.abc import Iterable
from pathlib import Path

from .errors import EmulatorError, FirmwareTimeoutError
from .targets import Target, get_target
from .toolchain import QEMU, require_toolchain

FAULT_EXIT = 99  # TRACKSLIP_FAULT_EXIT in templates/mcu/trackslip_mcu.h
BACKSTOP_SECONDS = 5  # coreutils timeout kills QEMU this long after our own limit
METRIC = re.compile(r"^@trackslip (\S+) (-?\d+)$", re.MULTILINE)


def qemu_command(target: Target | str, elf: Path, extra_args: Iterable[str] = ()) -> list[str]:
    """The qemu-system-arm command line that runs elf on the target's board."""
    tgt = get_target(target)
    return [
        str(require_toolchain().qemu), "-M", tgt.board, "-nographic", "-monitor", "none",
        "-semihosting-config", "enable=on,target=native", *extra_args, "-kernel", str(elf),
    ]


def run_firmware(
    target: Target | str, elf: Path, timeout: float = 60.0, *, extra_args: Iterable[str] = ()
) -> tuple[int, str]:
    """Run elf on the target's board; return (exit status, semihosting stdout).

    Raises FirmwareTimeoutError when the firmware runs longer than timeout
    seconds (QEMU is killed) and EmulatorError when QEMU itself reports an
    error, e.g. an unknown option or a plugin it refuses. QEMU runs under
    coreutils `timeout` too, so it dies even if this process is killed.
    """
    if not Path(elf).is_file():
        raise FileNotFoundError(f"firmware ELF not found: {elf}")
    tools = require_toolchain()
    cmd = [str(tools.timeout), "-k", "5", f"{timeout + BACKSTOP_SECONDS:g}",
           *qemu_command(target, elf, extra_args)]
    proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        stdout, stderr = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)  # the session holds only timeout and QEMU
        stdout, _ = proc.communicate()
        board = get_target(target).board
        raise FirmwareTimeoutError(f"{elf} did not exit within {timeout:g} s on {board}; "
                                   f"output so far:\n{stdout}") from None
    errors = [line for line in stderr.splitlines()
              if line.startswith(f"{QEMU}:") and ": warning:" not in line]
    if proc.returncode != 0 and errors:
        raise EmulatorError(f"QEMU failed running {elf} (exit {proc.returncode}): "
                            + " ".join(errors))
    return proc.returncode, stdout


def parse_metrics(stdout: str) -> dict[str, list[int]]:
    """Values of the "@trackslip <name> <value>" lines (trackslip_metric), in order, by name."""
    metrics: dict[str, list[int]] = {}
    for name, value in METRIC.findall(stdout):
        metrics.setdefault(name, []).append(int(value))
    return metrics
