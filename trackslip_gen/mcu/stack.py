"""Worst-case stack depth of a function and its callees in a linked ELF.

Frame sizes come from gcc's -fstack-usage (.su files of the firmware's own
objects) and, for library code without .su (libm, libgcc, libc), from the
stack-pointer decrements in its disassembly (pushes, vpushes, sub sp): an
upper bound, since alternative paths are summed. Call edges come from the
ELF's disassembly, so calls into libm are followed too.
"""

from __future__ import annotations

import re
from bisect import bisect_right
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

from .firmware import run_tool
from .toolchain import require_toolchain

FUNC_HEADER = re.compile(r"^([0-9a-f]+) <(.+)>:$")
INSN = re.compile(r"^\s+([0-9a-f]+):\t(\S+)(?:\t([^@]*))?")
BRANCH_TARGET = re.compile(r"^([0-9a-f]+) <")
REG_LIST = re.compile(r"\{([^}]*)\}")
SUB_SP_IMM = re.compile(r"^sp, (?:sp, )?#(\d+)$")
PRE_DEC_SP = re.compile(r"\[sp, #-(\d+)\]!$")
INDIRECT = re.compile(r"^(?:blx|bx)(?:\.[nw])?$")


@dataclass
class Function:
    """One function of the ELF as the stack analysis sees it."""

    name: str
    address: int
    frame: int = 0
    from_su: bool = False
    callees: set[str] = field(default_factory=set)
    problems: list[str] = field(default_factory=list)  # indirect calls, dynamic frames


@dataclass(frozen=True)
class StackReport:
    """Worst-case stack of entry, its deepest call chain and caveats."""

    entry: str
    bytes: int
    path: tuple[tuple[str, int], ...]  # (function, frame bytes) from entry down
    estimated: tuple[str, ...]  # functions on the path sized from disassembly, not .su
    problems: tuple[str, ...]  # reasons the figure may be too low (empty: it is a bound)

    @property
    def bounded(self) -> bool:
        return not self.problems


def _reg_bytes(reglist: str) -> int:
    total = 0
    for item in reglist.split(","):
        item = item.strip()
        lo, _, hi = item.partition("-")
        count = int(hi[1:]) - int(lo[1:]) + 1 if hi else 1
        total += count * (8 if item.startswith("d") else 4)
    return total


def _sp_decrement(mnemonic: str, operands: str) -> int | None:
    """Bytes this instruction pushes or subtracts from sp; None if by a register."""
    base = mnemonic.split(".")[0]
    if base in ("push", "vpush") or (base in ("stmdb", "stmfd", "vstmdb") and
                                     operands.startswith("sp!")):
        match = REG_LIST.search(operands)
        return _reg_bytes(match.group(1)) if match else 0
    if base in ("sub", "subw") and operands.startswith("sp, "):
        match = SUB_SP_IMM.match(operands)
        return int(match.group(1)) if match else None
    if base.startswith("str") and (match := PRE_DEC_SP.search(operands)):
        return int(match.group(1))
    return 0


def parse_disassembly(text: str) -> dict[str, Function]:
    """Functions of objdump -d output with disassembly-based frames and call edges."""
    funcs: list[Function] = []
    insns: list[tuple[Function, str, str]] = []
    for line in text.splitlines():
        if header := FUNC_HEADER.match(line):
            funcs.append(Function(header.group(2), int(header.group(1), 16)))
        elif (insn := INSN.match(line)) and funcs and not insn.group(2).startswith("."):
            insns.append((funcs[-1], insn.group(2), (insn.group(3) or "").strip()))
    starts = [f.address for f in funcs]
    for func, mnemonic, operands in insns:
        dec = _sp_decrement(mnemonic, operands)
        if dec is None:
            func.problems.append(f"{func.name}: dynamic stack adjustment '{mnemonic} {operands}'")
        else:
            func.frame += dec
        if mnemonic.startswith(("b", "cb")) and (target := BRANCH_TARGET.match(operands)):
            callee = funcs[bisect_right(starts, int(target.group(1), 16)) - 1]
            if callee is not func or int(target.group(1), 16) == func.address:
                func.callees.add(callee.name)
        elif (INDIRECT.match(mnemonic) and operands != "lr") or (
                operands.startswith("pc, ") and mnemonic.startswith(("mov", "ldr"))
                and "[sp]" not in operands):
            func.problems.append(f"{func.name}: indirect branch '{mnemonic} {operands}'")
    return {f.name: f for f in funcs}


def parse_stack_usage(paths: Iterable[Path]) -> dict[str, tuple[int, str]]:
    """(bytes, qualifier) per function from gcc .su files; duplicate names keep the largest."""
    usage: dict[str, tuple[int, str]] = {}
    for path in paths:
        for line in Path(path).read_text().splitlines():
            location, size, qualifier = line.rsplit("\t", 2)
            name = location.rsplit(":", 1)[-1]
            if name not in usage or int(size) > usage[name][0]:
                usage[name] = (int(size), qualifier)
    return usage


def apply_stack_usage(funcs: dict[str, Function], usage: dict[str, tuple[int, str]]) -> None:
    """Replace disassembly frame estimates by gcc's exact figures where known."""
    for name, (size, qualifier) in usage.items():
        if func := funcs.get(name):
            func.frame, func.from_su = size, True
            func.problems = [p for p in func.problems if "dynamic stack" not in p]
            if qualifier != "static":
                func.problems.append(f"{name}: frame is {qualifier} (gcc -fstack-usage)")


def worst_stack(elf: Path, entry: str, su_files: Iterable[Path] | None = None) -> StackReport:
    """Worst-case stack bytes used by a call of entry, callees included.

    su_files default to the .su files build_firmware left next to the objects.
    The caller's own frame (and stack-passed arguments in it) is not included,
    matching what stack painting around the call measures.
    """
    text = run_tool([require_toolchain().objdump, "-d", "--no-show-raw-insn", elf],
                    f"objdump {elf}")
    funcs = parse_disassembly(text)
    if entry not in funcs:
        raise KeyError(f"function {entry!r} not found in the disassembly of {elf}")
    if su_files is None:
        su_files = (Path(elf).parent / "obj").glob("*.su")
    apply_stack_usage(funcs, parse_stack_usage(su_files))
    return stack_report(funcs, entry)


def stack_report(funcs: dict[str, Function], entry: str) -> StackReport:
    """Deepest call chain from entry through funcs (frames and edges already set)."""
    memo: dict[str, tuple[int, tuple[str, ...]]] = {}
    problems: list[str] = []

    def deepest(name: str, active: tuple[str, ...]) -> tuple[int, tuple[str, ...]]:
        if name in active:
            problems.append("recursion: " + " -> ".join((*active[active.index(name):], name)))
            return 0, ()
        if name not in memo:
            func = funcs[name]
            problems.extend(func.problems)
            best: tuple[int, tuple[str, ...]] = (0, ())
            for callee in sorted(func.callees):
                best = max(best, deepest(callee, (*active, name)), key=lambda b: b[0])
            memo[name] = (func.frame + best[0], (name, *best[1]))
        return memo[name]

    total, chain = deepest(entry, ())
    return StackReport(
        entry=entry, bytes=total, path=tuple((n, funcs[n].frame) for n in chain),
        estimated=tuple(n for n in chain if not funcs[n].from_su),
        problems=tuple(dict.fromkeys(problems)),
    )
