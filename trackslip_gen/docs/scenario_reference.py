"""The scenario-key reference, read from the schema (trackslip_gen.sim.config's dataclass
tree, as trackslip_gen.sim.binder reads it): every table with its docstring, every key
with its TOML type and default, and the shipped scenarios with their descriptions."""

from __future__ import annotations

import dataclasses
import typing
from typing import Literal

from trackslip_gen.docs.markdown import docstring, page, table
from trackslip_gen.sim import config


def type_name(hint: object) -> str:
    """The TOML form a key of type ``hint`` takes."""
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin is Literal:
        return " | ".join(f'`"{a}"`' for a in args)
    if origin is tuple and len(args) == 2 and args[1] is Ellipsis:
        return "array of tables (its keys below)"
    if origin is tuple:
        return f"list of {len(args)} {type_name(args[0])}s"
    return {float: "number", int: "integer", str: "string"}[hint]


def _default(cls: type, f: dataclasses.Field) -> str:
    if f.default is not dataclasses.MISSING:
        value = f.default
        if isinstance(value, tuple):
            return "`[" + ", ".join(f"{v!r}" for v in value) + "]`" if value else "`[]`"
        return f'`"{value}"`' if isinstance(value, str) else f"`{value!r}`"
    if cls is config.Plant and f.name in {r.name for r in dataclasses.fields(config.Robot)}:
        return f"`robot.{f.name}`"
    return "required"


def _section(prefix: str, cls: type, title: str = "") -> list[str]:
    """The table ``prefix`` (``[robot]``, …) and, after it, its sub-tables; the keys of an
    array of tables are ``NAME[N].key`` (as ``--set terrain.patch[0].mu=0.1`` writes them)."""
    hints = typing.get_type_hints(cls)
    rows, subtables = [], []
    for f in dataclasses.fields(cls):
        hint = hints[f.name]
        key = f"{prefix}.{f.name}" if prefix else f.name
        if dataclasses.is_dataclass(hint):
            subtables.append((key, hint, f"## `[{key}]`"))
            continue
        if typing.get_origin(hint) is tuple and typing.get_args(hint)[1:] == (Ellipsis,):
            subtables.append((f"{key}[N]", typing.get_args(hint)[0], f"## `[[{key}]]`"))
        rows.append((f"`{key}`", type_name(hint), _default(cls, f)))
    blocks = [title or "## Top level", docstring(cls), table(("key", "type", "default"), rows)]
    for name, sub, sub_title in subtables:
        blocks += _section(name, sub, sub_title)
    return blocks


def _shipped() -> str:
    return table(("scenario", "description"),
                 [(f"`{name}`", config.read_table(name).get("description", ""))
                  for name in config.scenario_names()])


def render() -> str:
    """docs/reference/scenario-keys.md."""
    intro = ("A scenario is a TOML file; every key below can also be given on the command line "
             "as `--set KEY=VALUE` (read as the key's type) and sampled by a campaign's `[axes]`. "
             "`trackslip simulate --scenario NAME --show` prints a scenario with every key resolved.")
    return page("Scenario keys", "the schema dataclasses of trackslip_gen/sim/config.py",
                intro, "## Shipped scenarios", _shipped(), *_section("", config.Scenario))
